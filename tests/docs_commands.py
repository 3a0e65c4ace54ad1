"""The commands, repository paths and generated numbers that README.md, docs/ and examples/ show, read from
the Markdown (tests/test_docs.py checks them against the CLI, the workflow and the files).

A command is a line of a fenced shell block (```` ```bash ````, ```` ```sh ````, ```` ```console ```` or no
language; in a block with ``$`` prompts only the prompted lines) or an inline code span, that starts with
``swarmkit`` or ``snakemake`` once the shell's wrappers are taken off (``$ ``, ``.venv/bin/``, environment
assignments, ``/usr/bin/time -v``, ``nice -n N``), cut at the first pipe, redirect or ``&&``, its ``#``
comment kept apart. A command with ``...``, ``<placeholder>``, ``[--option]`` or ``-j N`` is an outline
and is not checked; a line that starts ``swarmkit step:`` is a command's output. An inline span is a reference
(```swarmkit optimize --method ga```): its step and options must exist, its arguments may be left out.
"""

from __future__ import annotations

import re
import shlex
from dataclasses import dataclass, field
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

#: The files whose commands, paths and numbers are checked.
DOC_GLOBS = ("README.md", "docs/*.md", "examples/**/*.md")
_SHELL_LANGS = {"", "bash", "sh", "shell", "console", "text"}
_WRAPPERS = (("/usr/bin/time", "-v"), ("time",), ("nice", "-n", None), ("nice",), ("env",))
_STOP = {"|", "||", "&&", ";", ">", ">>", "2>", "2>&1", "&", "<"}
_OUTLINE = re.compile(r"\.\.\.|…|<[a-zA-Z_-]+>|\[--")
_INLINE = re.compile(r"`([^`\n]+)`")
_ENV = re.compile(r"^[A-Z_][A-Z0-9_]*=")


@dataclass
class Command:
    """One command as shown: where, the words (program first), its env assignments, its comment."""

    doc: str
    line: int
    text: str
    words: list[str]
    env: dict[str, str] = field(default_factory=dict)
    comment: str = ""
    block: int | None = None  # the fenced block it is in (None: inline)

    @property
    def where(self) -> str:
        return f"{self.doc}:{self.line}: {self.text}"


def doc_files() -> list[Path]:
    out: list[Path] = []
    for pattern in DOC_GLOBS:
        out += sorted(ROOT.glob(pattern))
    return out


def _split(text: str) -> tuple[list[str], str] | None:
    """The words of a shell line and its comment; None when it is no shell (unbalanced quotes)."""
    body, comment = text, ""
    lex = shlex.shlex(text, posix=True, punctuation_chars="|&;<>")
    lex.whitespace_split = True
    lex.commenters = ""
    try:
        tokens = list(lex)
    except ValueError:
        return None
    words: list[str] = []
    for tok in tokens:
        if tok.startswith("#"):
            comment = body[body.find(" #") + 2 :].strip() if " #" in body else tok
            break
        words.append(tok)
    return words, comment


def parse_command(doc: str, line: int, text: str, block: int | None) -> Command | None:
    """A ``swarmkit``/``snakemake`` command from one shell line (see the module docstring), else None."""
    text = text.strip()
    if text.startswith("$ "):
        text = text[2:]
    split = _split(text)
    if split is None:
        return None
    words, comment = split
    env: dict[str, str] = {}
    while words and _ENV.match(words[0]):
        key, _, value = words.pop(0).partition("=")
        env[key] = value
    changed = True
    while changed and words:
        changed = False
        for wrapper in _WRAPPERS:
            n = len(wrapper)
            head = words[:n]
            if len(head) == n and all(w is None or h == w for h, w in zip(head, wrapper, strict=True)):
                words = words[n:]
                changed = True
                break
    if not words:
        return None
    program = words[0].rsplit("/", 1)[-1]
    if program not in ("swarmkit", "snakemake") or (
        "/" in words[0] and not words[0].endswith("bin/" + program)
    ):
        return None
    words = [program, *words[1:]]
    if len(words) > 1 and words[1].endswith(":"):
        return None  # a program's output ("swarmkit import: error: ..."), not a command
    for i, w in enumerate(words):
        if w in _STOP:
            words = words[:i]
            break
    return Command(doc, line, text, words, env, comment, block)


def commands() -> list[Command]:
    """Every ``swarmkit``/``snakemake`` command of the docs, in order."""
    out: list[Command] = []
    for path in doc_files():
        doc = path.relative_to(ROOT).as_posix()
        lines = path.read_text(encoding="utf-8").splitlines()
        fence: str | None = None
        block_lines: list[tuple[int, str]] = []
        blocks = 0
        for i, raw in enumerate(lines, start=1):
            stripped = raw.strip()
            if stripped.startswith("```"):
                if fence is None:
                    fence = stripped[3:].strip().lower()
                    block_lines = []
                    continue
                if fence in _SHELL_LANGS:
                    blocks += 1
                    out += _block_commands(doc, block_lines, blocks)
                fence = None
                continue
            if fence is not None:
                block_lines.append((i, raw))
                continue
            for span in _INLINE.findall(raw):
                cmd = parse_command(doc, i, span, None)
                if cmd is not None:
                    out.append(cmd)
    return out


def _block_commands(doc: str, block: list[tuple[int, str]], index: int) -> list[Command]:
    prompted = any(raw.lstrip().startswith("$ ") for _, raw in block)
    out: list[Command] = []
    pending, start = "", 0
    for i, raw in block:
        if prompted and not pending and not raw.lstrip().startswith("$ "):
            continue  # output shown after a prompt
        if not pending:
            start = i
        if raw.rstrip().endswith("\\"):
            pending += raw.rstrip()[:-1] + " "
            continue
        text, pending = pending + raw, ""
        cmd = parse_command(doc, start, text, index)
        if cmd is not None:
            out.append(cmd)
    return out


#: Words that stand for a value in a synopsis (``snakemake -j N reproduce-paper``).
_METAVARS = {"N", "FILE", "DIR", "TARGET"}


def is_outline(cmd: Command) -> bool:
    """A command shown with ``...``, a ``<placeholder>``, ``[--option]`` or a metavariable (``-j N``): an
    outline, not a runnable command."""
    return bool(_OUTLINE.search(cmd.text.split(" #")[0])) or bool(_METAVARS & set(cmd.words))


def created_files(doc: str) -> dict[str, str]:
    """``{name: text}`` of the files a doc's shell blocks write with ``echo "TEXT" > NAME`` (a config a
    later command of the same page layers on)."""
    text = (ROOT / doc).read_text(encoding="utf-8")
    found = re.findall(r"""^\s*echo\s+(["'])(.*?)\1\s*>\s*(\S+)\s*$""", text, flags=re.M)
    return {name: body + "\n" for _, body, name in found}


#: The folders and files at the repository's top level that a path in the docs may start with.
REPO_TOPS = (
    "src/", "docs/", "workflow/", "config/", "examples/", "tests/", "benchmarks/", "scripts/", "profiles/",
)  # fmt: skip
_PATH = re.compile(r"(?<![\w./-])((?:" + "|".join(map(re.escape, REPO_TOPS)) + r")[\w./+-]*\w)")
_LINK = re.compile(r"\]\(([^)\s]+)\)")


def named_paths() -> list[tuple[str, int, str]]:
    """``(doc, line, path)`` of every repository path the docs name: a word that starts with a top-level
    folder (``docs/design.md``, ``src/swarmkit/eta/calibrate.py:74`` without its line), and every relative
    Markdown link (resolved from the doc's folder, its anchor dropped). Paths with a placeholder (``<``,
    ``{``, ``*``) are patterns, not paths."""
    out = []
    for path in doc_files():
        out += paths_in(path, path.read_text(encoding="utf-8"))
    return out


def paths_in(path: Path, text: str) -> list[tuple[str, int, str]]:
    """``(doc, line, path)`` of the repository paths that ``text``, the page at ``path``, names."""
    doc = path.relative_to(ROOT).as_posix()
    out = []
    for i, raw in enumerate(text.splitlines(), start=1):
        for m in _PATH.finditer(raw):
            after = raw[m.end() : m.end() + 1]
            if after and after in "<{*":
                continue
            out.append((doc, i, m.group(1).rstrip(".")))
        for m in _LINK.finditer(raw):
            target = m.group(1).split("#", 1)[0]
            if not target or re.match(r"^[a-z]+:", target) or any(c in target for c in "<{*"):
                continue
            resolved = (path.parent / target).resolve()
            try:
                out.append((doc, i, resolved.relative_to(ROOT).as_posix()))
            except ValueError:
                out.append((doc, i, target))
    return out
