"""The docs are checked: every ``swarmkit …`` and ``snakemake …`` command that README.md, docs/ and examples/
show parses, every repository path they name exists, and every number that has a generated source matches
it (issue 34: 6 of 15 claims checked by hand were stale).

How, and why this way: a ``swarmkit`` command is parsed by the CLI's own parser (``build_parser``), which
loads only that command's arguments, so the ~130 commands cost a second and nothing runs. A ``snakemake``
command is parsed by Snakemake's own argument parser, and its targets and config files are dry-run
(``snakemake -n``), one dry run per config layering with the targets of all its commands together, from a
scratch folder holding a copy of config/ (so that ``--configfile`` layers on config/config.yaml as it does
from the repository root). The numbers: the job counts that a page states for a dry run (a command's
``# N jobs`` comment, and the sentences of :data:`JOB_COUNT_CLAIMS`), and the verdict counts of the
committed reproduction report (docs/reproduction.md) wherever a page quotes them. The reading of the
Markdown: tests/docs_commands.py.
"""

from __future__ import annotations

import contextlib
import io
import os
import re
import shutil
import sys
from collections import defaultdict
from pathlib import Path

import pytest
import yaml
from docs_commands import (
    ROOT,
    Command,
    commands,
    created_files,
    doc_files,
    is_outline,
    named_paths,
    paths_in,
)

SNAKEMAKE = shutil.which("snakemake", path=str(Path(sys.executable).parent)) or shutil.which("snakemake")

#: Example cases a page installs (``pip install -e examples/dispersion``) before its commands: for the check
#: the module is named in SWARMKIT_CASE_MODULES instead, which registers the same case.
EXAMPLE_CASE_MODULES = {"examples/dispersion/config.yaml": "examples/dispersion/swarmkit_dispersion.py"}

#: Sentences that state a dry run's job count: (page, pattern with the count as its one group, target,
#: config files layered on config/config.yaml). A page reworded so that its pattern no longer matches fails
#: the test too: the claim must be found to be checked.
JOB_COUNT_CLAIMS = [
    (
        "docs/performance.md",
        r"`snakemake -j2 reproduce-paper` at paper scale\s+\(`config/config\.yaml`\) runs (\d+) jobs",
        "reproduce-paper",
        (),
    ),
    (
        "README.md",
        r"`make tiny` sets up `\.venv` and runs the tiny configuration \((\d+) jobs\)",
        "reproduce-paper",
        ("config/test.yaml",),
    ),
]

#: The report's verdict counts as pages quote them: "docs/reproduction.md` (53 reproduced, 6 partly, 1 not
#: reproduced of 60 claims)" (and the report's own "Verdicts:" line).
_VERDICTS = re.compile(
    r"(\d+)\*{0,2} reproduced, \*{0,2}(\d+)\*{0,2} partly, \*{0,2}(\d+)\*{0,2} not reproduced \(?of (\d+)"
)


def _runnable() -> list[Command]:
    return [c for c in commands() if not is_outline(c)]


# ------------------------------------------------------------------------------------ swarmkit commands
def _options(parser) -> set[str]:
    return {o for action in parser._actions for o in action.option_strings}


def swarmkit_problem(cmd: Command) -> str | None:
    """Why the CLI's parser refuses a shown ``swarmkit`` command (its one-line usage error), else None. An
    inline reference (no fenced block) needs only its step and its options to exist."""
    from swarmkit.cli import _chosen, build_parser

    argv = cmd.words[1:]
    chosen = _chosen(argv)
    steps = [w for w in argv if not w.startswith("-")]
    if chosen is None and steps:
        return f"no step {steps[0]!r}"
    if chosen is None and cmd.block is not None and "--help" not in argv and "--version" not in argv:
        return "no step"
    if cmd.block is None:
        parser = build_parser([] if chosen is None else [chosen])
        known = _options(parser)
        if chosen is not None:
            sub = next(a for a in parser._actions if a.dest == "command").choices[chosen]
            known |= _options(sub)
        unknown = [w for w in argv if w.startswith("-") and w.split("=")[0] not in known]
        return f"no option {unknown[0]} of swarmkit {chosen or ''}".rstrip() if unknown else None
    err = io.StringIO()
    try:
        with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
            build_parser([] if chosen is None else [chosen]).parse_args(argv)
    except SystemExit as exc:
        if exc.code not in (0, None):
            return err.getvalue().strip().splitlines()[-1] if err.getvalue().strip() else f"exit {exc.code}"
    return None


def test_every_swarmkit_command_shown_parses() -> None:
    shown = [c for c in _runnable() if c.words[0] == "swarmkit"]
    assert len(shown) > 100  # the reading finds the docs' commands
    bad = [f"{c.where}\n    {p}" for c in shown if (p := swarmkit_problem(c)) is not None]
    assert not bad, "commands the CLI refuses:\n" + "\n".join(bad)


# ------------------------------------------------------------------------------------ snakemake commands
def snakemake_args(cmd: Command):
    """Snakemake's own parse of a shown command (SystemExit on an unknown option)."""
    from snakemake.cli import get_argument_parser

    with contextlib.redirect_stderr(io.StringIO()), contextlib.redirect_stdout(io.StringIO()):
        return get_argument_parser().parse_args(cmd.words[1:])


def _dry_run_groups(shown: list[Command], scratch: Path) -> dict[tuple, dict]:
    """``{(config files, case modules): {"targets": [...], "where": [...]}}``: what to dry-run together.
    A config file a page writes with ``echo`` is written to ``scratch``; a command with ``-s``,
    ``--directory`` or ``--profile`` is parsed only (it names another folder or a cluster)."""
    groups: dict[tuple, dict] = defaultdict(lambda: {"targets": [], "where": []})
    for cmd in shown:
        args = snakemake_args(cmd)
        if args.directory or args.snakefile or args.profile or args.lint or args.unlock:
            continue
        files = []
        made = created_files(cmd.doc)
        for f in map(str, args.configfile or []):
            if f == "config/config.yaml":
                continue
            if f in made:
                (scratch / f).write_text(made[f], encoding="utf-8")
                files.append(str(scratch / f))
            else:
                files.append(str(ROOT / f))
        modules = [cmd.env["SWARMKIT_CASE_MODULES"]] if "SWARMKIT_CASE_MODULES" in cmd.env else []
        modules += [
            EXAMPLE_CASE_MODULES[f] for f in map(str, args.configfile or []) if f in EXAMPLE_CASE_MODULES
        ]
        key = (tuple(files), tuple(str(ROOT / m) for m in modules))
        groups[key]["targets"] += [t for t in args.targets if t not in groups[key]["targets"]]
        groups[key]["where"].append(cmd.where)
    return groups


def _scratch(tmp_path: Path) -> Path:
    """A working folder as the repository root looks to a run: config/, examples/ (the case modules that
    config/suite.yaml names by their paths), and stand-ins (empty files) for the tables a config imports
    (the user's own runs, which a page makes before its commands)."""
    work = tmp_path / "work"
    shutil.copytree(ROOT / "config", work / "config")
    shutil.copytree(
        ROOT / "examples", work / "examples", ignore=shutil.ignore_patterns("__pycache__", "*.egg-info")
    )
    return work


def _stand_ins(config_files: tuple, work: Path) -> None:
    for f in config_files:
        doc = yaml.safe_load(Path(f).read_text(encoding="utf-8")) or {}
        for tables in (doc.get("imports") or {}).values():
            for entry in tables.values():
                paths = [entry] if isinstance(entry, str) else list(entry.values())
                for p in paths:
                    (work / p).parent.mkdir(parents=True, exist_ok=True)
                    (work / p).touch()


def dry_run(work: Path, targets: list[str], config_files: tuple, modules: tuple = ()):
    from conftest import run_watched

    env = {**os.environ, "PATH": f"{Path(sys.executable).parent}:{os.environ.get('PATH', '')}"}
    if modules:
        env["SWARMKIT_CASE_MODULES"] = os.pathsep.join(modules)
    argv = [SNAKEMAKE, "-s", str(ROOT / "Snakefile"), "--directory", str(work), "-n", *targets]
    if config_files:
        argv += ["--configfile", *config_files]
    return run_watched(argv, budget_s=300, what=f"snakemake -n {' '.join(targets)[:60]}", env=env)


def _total(out: str) -> int:
    m = re.search(r"^total\s+(\d+)$", out, flags=re.M)
    assert m, out[-2000:]
    return int(m.group(1))


@pytest.mark.skipif(SNAKEMAKE is None, reason="snakemake is not installed")
def test_every_snakemake_command_shown_parses_and_dry_runs(tmp_path: Path) -> None:
    shown = [c for c in _runnable() if c.words[0] == "snakemake"]
    assert len(shown) > 20
    refused = []
    for cmd in shown:
        try:
            snakemake_args(cmd)
        except (SystemExit, Exception) as exc:  # argparse exits; snakemake's own checks raise CliException
            refused.append(f"{cmd.where}\n    {type(exc).__name__}: {exc}")
    assert not refused, "commands snakemake's parser refuses:\n" + "\n".join(refused)
    work = _scratch(tmp_path)
    failed = []
    for (files, modules), group in _dry_run_groups(shown, tmp_path).items():
        _stand_ins(files, work)
        res = dry_run(work, group["targets"], files, modules)
        if res.returncode != 0:
            tail = "\n".join((res.stdout + res.stderr).strip().splitlines()[-4:])
            failed.append("\n".join(group["where"]) + "\n  -> " + tail)
    assert not failed, "dry runs that fail:\n" + "\n\n".join(failed)


@pytest.mark.skipif(SNAKEMAKE is None, reason="snakemake is not installed")
def test_the_job_counts_the_docs_state_are_the_dry_runs(tmp_path: Path) -> None:
    work = _scratch(tmp_path)
    claims = []
    for doc, pattern, target, files in JOB_COUNT_CLAIMS:
        found = re.findall(pattern, (ROOT / doc).read_text(encoding="utf-8"))
        assert len(found) == 1, f"{doc}: the job-count sentence /{pattern}/ is not found once"
        claims.append((doc, int(found[0]), target, tuple(str(ROOT / f) for f in files)))
    for cmd in _runnable():  # "snakemake -j2 case_A --configfile config/test.yaml   # 41 jobs; ..."
        m = re.match(r"(\d+) jobs\b", cmd.comment)
        if cmd.words[0] == "snakemake" and m:
            args = snakemake_args(cmd)
            files = tuple(str(ROOT / f) for f in map(str, args.configfile or []) if f != "config/config.yaml")
            claims.append((cmd.where, int(m.group(1)), " ".join(args.targets), files))
    assert len(claims) >= 2
    wrong = []
    for where, count, target, files in claims:
        res = dry_run(work, target.split(), files)
        assert res.returncode == 0, res.stderr[-2000:]
        if _total(res.stdout + res.stderr) != count:
            wrong.append(f"{where}: says {count} jobs, the dry run has {_total(res.stdout + res.stderr)}")
    assert not wrong, "\n".join(wrong)


# ------------------------------------------------------------------------------------ paths and numbers
def test_every_repository_path_the_docs_name_exists() -> None:
    named = named_paths()
    assert len(named) > 100
    missing = [
        f"{doc}:{line}: {path}" for doc, line, path in named if not (ROOT / path.split(":")[0]).exists()
    ]
    assert not missing, "paths that do not exist:\n" + "\n".join(missing)


def report_verdicts() -> tuple[int, int, int, int]:
    """(reproduced, partly, not reproduced, claims) of the committed report, counted from its rows."""
    text = (ROOT / "docs/reproduction.md").read_text(encoding="utf-8")
    cells = re.findall(r"\| \*\*(reproduced|partly|not reproduced)\*\* \|", text)
    counts = [cells.count(v) for v in ("reproduced", "partly", "not reproduced")]
    return (*counts, len(cells))  # type: ignore[return-value]


def test_the_verdict_counts_quoted_are_the_reports() -> None:
    """Every line that names the committed report and counts verdicts (and the report's own "Verdicts:"
    line) gives the counts of the report's rows, in a form this test reads."""
    want = report_verdicts()
    assert want[3] > 0
    quoted, unreadable = [], []
    for path in doc_files():
        for i, line in enumerate(path.read_text(encoding="utf-8").splitlines(), start=1):
            where = f"{path.relative_to(ROOT)}:{i}"
            if line.startswith("Verdicts:") or ("docs/reproduction.md" in line and " reproduced" in line):
                found = _VERDICTS.findall(line)
                quoted += [(where, tuple(map(int, m))) for m in found]
                if not found:
                    unreadable.append(f"{where}: {line.strip()}")
    assert not unreadable, (
        "verdict counts not in the form 'N reproduced, N partly, N not reproduced of N':\n"
        + "\n".join(unreadable)
    )
    assert any(where.startswith("docs/reproduction.md") for where, _ in quoted)  # its own summary line
    wrong = [f"{where}: {got}, the report's rows: {want}" for where, got in quoted if got != want]
    assert not wrong, "\n".join(wrong)


def test_the_check_fails_on_a_stale_command() -> None:
    """The checks can fail: a planted command with an option the CLI does not have (in a block, and inline)
    and a path that does not exist are each refused; the wrappers a page shows are taken off."""
    from docs_commands import parse_command

    stale = parse_command("planted.md", 1, "swarmkit simulate A --out x --runs-per-shard 4", 1)
    assert stale is not None and swarmkit_problem(stale) is not None
    good = parse_command("planted.md", 1, "swarmkit simulate A --out x  # a comment", 1)
    assert good is not None and good.comment == "a comment" and swarmkit_problem(good) is None
    inline = parse_command("planted.md", 1, "swarmkit optimize --methd ga", None)
    assert inline is not None and swarmkit_problem(inline) == "no option --methd of swarmkit optimize"
    page = ROOT / "docs" / "planted.md"
    named = paths_in(
        page, "See `docs/no-such-page.md` and [the design](design.md#rules), `src/swarmkit/cli.py:12`."
    )
    assert [p for _, _, p in named] == ["docs/no-such-page.md", "src/swarmkit/cli.py", "docs/design.md"]
    assert [p for _, _, p in named if not (ROOT / p.split(":")[0]).exists()] == ["docs/no-such-page.md"]
    wrapped = parse_command("planted.md", 1, "SWARMKIT_CASE_MODULES=m.py /usr/bin/time -v snakemake -n x", 1)
    assert wrapped is not None and wrapped.words == ["snakemake", "-n", "x"]
    assert wrapped.env == {"SWARMKIT_CASE_MODULES": "m.py"}
