"""The summary page of a results folder (``results/index.md``): every figure and Table 2, per case study.

Why Markdown with relative links: it renders on GitHub, in editors and in ``grip``/``mkdocs`` without a
server, and the folder can be moved or zipped as a whole. The page says what is missing (a figure the paper
has, a verification report, a whole case study) instead of failing, so it can be written after any subset of
the pipeline has run and shows how far it got.

A figure is recognised by its file name: ``fig4.png``/``figure-04.png`` (paper figure 4) or a name that
starts with a figure's command name (``learning-curve.png``, ``pagerank_change_B1.png``).
"""

from __future__ import annotations

import os
import re
from dataclasses import dataclass
from pathlib import Path

from swarmkit.atomic import atomic_path
from swarmkit.cases import CASES
from swarmkit.plots.registry import BY_NUMBER, FIGURES, FigureSpec, expected_for

_FIG_NUMBER = re.compile(r"^fig(?:ure)?[ _-]?0*(\d+)(?![0-9])", re.IGNORECASE)
_HEADING = re.compile(r"^(#{1,6})(\s)")
_FENCE = re.compile(r"^\s*(```|~~~)")


@dataclass(frozen=True)
class FoundFigure:
    path: Path  # the PNG
    spec: FigureSpec | None


def identify(path: Path) -> FigureSpec | None:
    """The figure family a PNG file belongs to, from its name; None when the name says nothing."""
    stem = path.stem
    m = _FIG_NUMBER.match(stem)
    if m:
        return BY_NUMBER.get(int(m.group(1)))
    norm = stem.lower().replace("_", "-")
    for name in sorted(FIGURES, key=len, reverse=True):  # longest first: "pagerank-change" before "pagerank"
        if norm.startswith(name):
            return FIGURES[name]
    return None


def _caption(fig: FoundFigure) -> str:
    if fig.spec is None:
        words = fig.path.stem.replace("_", " ").replace("-", " ").strip()
        return words[:1].upper() + words[1:]
    return f"Fig. {fig.spec.paper_figure} — {fig.spec.caption}"


def _link(target: Path, base: Path) -> str:
    """A relative link from the folder ``base`` to ``target``, with forward slashes, spaces escaped."""
    rel = Path(os.path.relpath(target, base)).as_posix()
    return rel.replace(" ", "%20")


def _demote(markdown: str, levels: int) -> str:
    """Push every heading ``levels`` deeper (capped at 6), leaving fenced code alone, so an included report
    nests under the case's heading."""
    out, fenced = [], False
    for line in markdown.splitlines():
        if _FENCE.match(line):
            fenced = not fenced
        elif not fenced and (m := _HEADING.match(line)):
            depth = min(6, len(m.group(1)) + levels)
            line = "#" * depth + line[len(m.group(1)) :]
        out.append(line)
    return "\n".join(out).strip() + "\n"


def _case_dirs(results: Path) -> list[Path]:
    """Registered case folders first (in registry order), then any other folder that has results."""
    if not results.is_dir():
        return []
    found = {
        p.name: p
        for p in results.iterdir()
        if p.is_dir()
        and not p.name.startswith(".")
        and (p.name in CASES or (p / "figures").is_dir() or (p / "verification.md").is_file())
    }
    order = [n for n in CASES if n in found] + sorted(n for n in found if n not in CASES)
    return [found[n] for n in order]


def _figures(case_dir: Path) -> list[FoundFigure]:
    fig_dir = case_dir / "figures"
    if not fig_dir.is_dir():
        return []
    found = [FoundFigure(p, identify(p)) for p in fig_dir.rglob("*.png") if not p.name.startswith(".")]
    return sorted(found, key=lambda f: (f.spec.paper_figure if f.spec else 99, f.path.as_posix()))


#: The pictures of ``swarmkit inspect`` (results/<case>/inspect/), with a caption that says how to read each.
INSPECT_PICTURES: tuple[tuple[str, str, str], ...] = (
    (
        "policy_heatmap",
        "Policy heat map",
        "One row per local state, one column per action (a single column for one-action cases): the "
        "probability of the action in that state, dark = 0, yellow = 1. The labels on the right mark "
        "desired, static, blind-spot and no-information states.",
    ),
    (
        "transition_graph",
        "Transition graph of G under the policy",
        "Nodes are local states, area ∝ PageRank of G = αH + (1−α)E; green desired, blue transitional, grey "
        "no information, octagon = static, purple ring = blind spot; ↺p by a label: the state is kept "
        "with probability p. Solid blue edges: transitions the "
        "robot's own actions cause (α·H); dashed orange: those the environment causes ((1−α)·E); width ∝ "
        "probability, only those above the threshold.",
    ),
    (
        "counterexamples",
        "Table 2's counterexamples on the graph",
        "Vermilion (orange-red) rings: states from which a condition of Table 2 fails (no path to the states "
        "ringed black, or no environment exit); dotted vermilion arrows: the missing paths; the outcome of "
        "each condition is written beside the graph.",
    ),
)


def _inspect_section(case_dir: Path, base: Path) -> list[str]:
    """The "Reading the policy" subsection: the inspect pictures with captions, the DOT file and Fig. 10."""
    folder = case_dir / "inspect"
    found = [(n, t, cap) for n, t, cap in INSPECT_PICTURES if (folder / f"{n}.png").is_file()]
    if not found:
        return []
    sec = ["### Reading the policy (`swarmkit inspect`)", ""]
    for name, title, caption in found:
        png = folder / f"{name}.png"
        sec += [f"#### {title}", "", f"![{title}]({_link(png, base)})", "", caption, ""]
        files = f"File: [`inspect/{name}.png`]({_link(png, base)})"
        if png.with_suffix(".pdf").is_file():
            files += f", [PDF]({_link(png.with_suffix('.pdf'), base)})"
        if name == "transition_graph" and (folder / "transition_graph.dot").is_file():
            files += f", [DOT (Graphviz)]({_link(folder / 'transition_graph.dot', base)})"
        sec += [files, ""]
    fig10 = sorted(p for p in (case_dir / "figures").glob("*.png") if identify(p) is BY_NUMBER.get(10))
    if fig10:
        sec += [
            f"How the optimised policy moved PageRank away from the random policy, state by state: "
            f"[Fig. 10]({_link(fig10[0], base)}).",
            "",
        ]
    return sec


def render_index(results_dir: str | os.PathLike[str], out_md: str | os.PathLike[str]) -> str:
    """The Markdown text of the summary page (links relative to ``out_md``'s folder)."""
    results = Path(results_dir)
    base = Path(out_md).parent
    lines = ["# swarmkit results", ""]
    where = _link(results, base)
    lines += [
        "Figures 4–12 and Table 2 of Coppola et al. (2020), reproduced by swarmkit, per case study"
        + (f" (from `{where}/`)." if where != "." else "."),
        "",
    ]
    dirs = _case_dirs(results)
    if not dirs:
        lines += [f"**No results yet**: `{results}` holds no case-study folder.", ""]
    summary, sections = [], []
    for d in dirs:
        case = d.name
        figs = _figures(d)
        verification = d / "verification.md"
        have = {f.spec.name for f in figs if f.spec}
        missing = [f for f in expected_for(case) if f.name not in have]
        title = f"Case {case}" + (f" — {CASES[case].title}" if case in CASES else "")
        summary.append(
            f"- **{title}**: {len(figs)} figure{'s' if len(figs) != 1 else ''}"
            + (", verification report" if verification.is_file() else ", no verification report")
            + (f"; missing {len(missing)} of the paper's figures" if missing else "")
        )
        sec = [f"## {title}", ""]
        if figs:
            sec += ["### Figures", ""]
        for f in figs:
            cap = _caption(f)
            sec += [f"#### {cap}", "", f"![{cap}]({_link(f.path, base)})", ""]
            pdf = f.path.with_suffix(".pdf")
            files = f"File: [`{f.path.relative_to(d).as_posix()}`]({_link(f.path, base)})"
            files += f", [PDF]({_link(pdf, base)})" if pdf.is_file() else ""
            files += f" — `swarmkit figure {f.spec.name}`" if f.spec else ""
            sec += [files, ""]
        sec += _inspect_section(d, base)
        sec += ["### Verification (Table 2)", ""]
        if verification.is_file():
            sec += [_demote(verification.read_text(encoding="utf-8"), 3)]
        else:
            sec += [f"Not found: `{_link(verification, base)}`.", ""]
        if missing or not verification.is_file():
            sec += ["### Missing", ""]
            for m in missing:
                sec.append(
                    f"- Fig. {m.paper_figure} ({m.name}): no PNG under `{_link(d / 'figures', base)}/`"
                )
            if not verification.is_file():
                sec.append(f"- Table 2: `{_link(verification, base)}`")
            sec.append("")
        sections += sec
    absent = [n for n in CASES if n not in {d.name for d in dirs}]
    if absent:
        summary.append(
            f"- **Not run yet**: {', '.join(f'Case {n}' for n in absent)} (no folder under `{results.name}/`)"
        )
    suite = results / "suite.md"
    if suite.is_file():  # the task suite's table (swarmkit suite-report; docs/task-suite.md)
        summary.append(f"- **Task suite**: [the table of every task]({_link(suite, base)})")
    if summary:
        lines += ["## Contents", "", *summary, ""]
    lines += sections
    return "\n".join(lines).rstrip() + "\n"


def refresh_index(results_dir: str | os.PathLike[str], out_md: str | os.PathLike[str]) -> bool:
    """Write the summary page of ``results_dir`` to ``out_md`` (atomically) unless it already says the same;
    whether it wrote. Nothing when ``results_dir`` does not exist.

    What the workflow calls when any run ends well (``onsuccess``, workflow/rules/figures.smk), so that a
    partial run (``case_A``) ends with the index a full one does; an unchanged page keeps its file (and its
    time stamp, which Snakemake compares with the ``summary`` rule's inputs)."""
    results, out = Path(results_dir), Path(out_md)
    if not results.is_dir():
        return False
    text = render_index(results, out)
    try:
        if out.read_text(encoding="utf-8") == text:
            return False
    except OSError:
        pass
    with atomic_path(out) as tmp:
        tmp.write_text(text, encoding="utf-8")
    return True


def write_index(results_dir: str | os.PathLike[str], out_md: str | os.PathLike[str]) -> Path:
    """Write the summary page of ``results_dir`` to ``out_md`` (atomically) and return its path."""
    out = Path(out_md)
    text = render_index(results_dir, out)
    with atomic_path(out) as tmp:
        tmp.write_text(text, encoding="utf-8")
    return out
