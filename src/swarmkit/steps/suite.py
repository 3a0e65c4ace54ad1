"""The ``suite-report`` step: the task suite's table (results/suite.md; docs/task-suite.md).

For every task of the suite it reads what the other steps wrote under ``results/<case>/`` and puts it side
by side: the final fitness F_g(T) of each benchmarked series (mean ± std, n, Welch's t against the random
policies), the PR-based policy against the paper's method and the evolved policy, the PR-based policy with
the blind-spot rule on and off, S_des under several seeds of its Model 1 networks, and Table 2's verdicts.
Then it judges the suite's targets (issue 33): PR-based ≥ the paper's method − 5 %, PR-based above random with
Welch's t > 5, and S_des the same for at least 4 of 5 seeds. Nothing is computed here but statistics of
those files; a file that is absent is said to be, and its target is "not run".

Where each file comes from (workflow/rules/suite.smk): ``benchmark/{random,pr,pr_paper,evolved}.parquet``
(benchmark.smk; ``pr.parquet`` is the config's own blind-spot setting), ``suite/benchmark_{pinned,unpinned}
.parquet`` (the PR-based policy optimised with the blind-spot rule the other way than the config's: one of
the two), ``suite/desired_seed<k>.json`` (S_des of seed k's ensemble of ``desired.members`` networks,
seed 0 the workflow's own), ``verification.json`` (Table 2 of the PR-based policy).
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from swarmkit.cli_steps import Arg, Call, StepCommand
from swarmkit.settings import setting
from swarmkit.steps.desired import Settings as DesiredSettings

Path_ = str | os.PathLike[str]

#: The benchmarked series of a task: (key, file under results/<case>/, what the table calls it).
SERIES: tuple[tuple[str, str, str], ...] = (
    ("pr", "benchmark/pr.parquet", "PR-based (the config's defaults)"),
    # the blind-spot rule the other way than the config's (the workflow makes one of these two)
    ("pinned", "suite/benchmark_pinned.parquet", "PR-based, blind spots pinned (`pin: true`)"),
    ("unpinned", "suite/benchmark_unpinned.parquet", "PR-based, nothing pinned (`pin: false`)"),
    ("paper", "benchmark/pr_paper.parquet", "PR-based, the paper's method (GA optimiser, nothing pinned)"),
    ("evolved", "benchmark/evolved.parquet", "simulation-based (the standard GA evolution)"),
    ("random", "benchmark/random.parquet", "random policies (one run each)"),
)

#: The series of the blind-spot rule set the other way than the config's: one of them is benchmarked.
BLIND_OTHER = ("pinned", "unpinned")

#: The targets (issue 33): within this fraction of the paper's method, above random by this Welch t, and
#: S_des the same for this many of the seeds.
WITHIN, T_MIN, SEEDS_AGREE = 0.05, 5.0, 4


@dataclass(frozen=True)
class Settings:
    cases: tuple[str, ...] = setting((), "the suite's tasks (case studies), in the table's order")


@dataclass
class Series:
    """One benchmarked series: its final fitness values."""

    label: str
    values: list[float]

    @property
    def mean(self) -> float:
        return sum(self.values) / len(self.values)

    @property
    def std(self) -> float:
        import numpy as np

        return float(np.std(self.values, ddof=1)) if len(self.values) > 1 else 0.0


@dataclass
class Task:
    """Everything the table says about one task."""

    case: str
    title: str
    series: dict[str, Series] = field(default_factory=dict)
    desired: tuple[int, ...] | None = None
    seeds: list[tuple[int, ...]] = field(default_factory=list)
    state_labels: tuple[str, ...] = ()
    table2: dict[str, bool] = field(default_factory=dict)
    static: tuple[int, ...] = ()
    blind_spots: tuple[int, ...] = ()
    #: The PR-based policy's ``blind_spot_check`` (swarmkit.steps.blind_spot_check; None: not recorded).
    check: dict | None = None
    duration: float | None = None

    def t_against_random(self, key: str) -> float | None:
        """Welch's t of series ``key`` against the random policies (None: either is absent or too small)."""
        from swarmkit.evaluate.stats import welch_t

        a, b = self.series.get(key), self.series.get("random")
        if a is None or b is None or len(a.values) < 2 or len(b.values) < 2:
            return None
        return welch_t(a.values, b.values).statistic

    def seeds_agreeing(self) -> tuple[tuple[int, ...] | None, int]:
        """The S_des most seeds found and how many found it (ties: the first seed's set first)."""
        if not self.seeds:
            return None, 0
        counts = {s: self.seeds.count(s) for s in self.seeds}
        best = max(counts.values())
        modal = next(s for s in self.seeds if counts[s] == best)
        return modal, best

    def targets(self) -> dict[str, bool | None]:
        """Each target of issue 33: True (met), False (not met) or None (its results are absent)."""
        pr = self.series.get("pr")
        out: dict[str, bool | None] = {}
        for key, name in (
            ("paper", "PR-based ≥ paper's method − 5 %"),
            ("evolved", "PR-based ≥ evolved − 5 %"),
        ):
            other = self.series.get(key)
            out[name] = (
                None if pr is None or other is None else pr.mean >= other.mean - WITHIN * abs(other.mean)
            )
        t = self.t_against_random("pr")
        out[f"PR-based > random, Welch t > {T_MIN:g}"] = (
            None if t is None else bool(pr.mean > self.series["random"].mean and t > T_MIN)
        )  # type: ignore[union-attr]
        _, agree = self.seeds_agreeing()
        out[f"S_des equal for ≥ {SEEDS_AGREE} of {len(self.seeds) or 5} seeds"] = (
            None if not self.seeds else agree >= min(SEEDS_AGREE, len(self.seeds))
        )
        return out


def _read_json(path: Path) -> Any:
    import json

    from swarmkit.errors import SwarmkitError

    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise SwarmkitError(f"{path} is not readable JSON ({exc})") from None


def collect_task(results: Path, case: str) -> Task:
    """The numbers of one task from ``results/<case>/`` (whatever exists)."""
    from swarmkit.cases import get_case
    from swarmkit.evaluate.benchmark import final_fitness, read_benchmark

    study = get_case(case)
    d = results / case
    task = Task(case=case, title=study.title, state_labels=tuple(study.state_labels))
    for key, rel, label in SERIES:
        if (d / rel).is_file():
            table = read_benchmark(d / rel)
            if not table.empty:
                task.duration = float(table["time"].max())
                task.series[key] = Series(label, [float(v) for v in final_fitness(table)["fitness"]])
    if (d / "desired.json").is_file():
        task.desired = tuple(int(s) for s in _read_json(d / "desired.json")["desired"])
    seed_files = sorted(
        (d / "suite").glob("desired_seed*.json"), key=lambda p: int(p.stem.removeprefix("desired_seed"))
    )
    task.seeds = [tuple(int(s) for s in _read_json(p)["desired"]) for p in seed_files]
    if (d / "verification.json").is_file():
        v = _read_json(d / "verification.json")
        task.table2 = {c["name"]: bool(c["outcome"]) for c in v["conditions"]}
        task.static = tuple(v.get("static", ()))
        task.blind_spots = tuple(v.get("blind_spots", ()))
    if (d / "policy_pr.yaml").is_file():
        import yaml

        task.check = (
            (yaml.safe_load((d / "policy_pr.yaml").read_text(encoding="utf-8")) or {})
            .get("metadata", {})
            .get("blind_spot_check")
        )
    return task


def _check_line(task: Task) -> str | None:
    """The blind-spot check's verdict in words (None: the policy file records no check)."""
    from swarmkit.steps.blind_spot_check import describe

    c = task.check
    if not c:
        return None
    if "paired_t" not in c:
        return f"- Blind-spot check: {describe(c)}."
    spots = _states(task, c["one_step_blind_spots"])
    return f"- Blind-spot check (one-step blind spots {spots}): {describe(c)}."


def _states(task: Task, states: Sequence[int] | None) -> str:
    if states is None:
        return "—"
    if not states:
        return "∅"
    return (
        "{" + ", ".join(task.state_labels[s] if s < len(task.state_labels) else str(s) for s in states) + "}"
    )


def _verdict(ok: bool | None) -> str:
    return "not run" if ok is None else ("met" if ok else "**not met**")


def render(tasks: Sequence[Task], header: Mapping[str, str] | None = None) -> str:
    """The suite's Markdown: a summary over the tasks, then one section per task."""
    lines = ["# The task suite", ""]
    for key, value in (header or {}).items():
        lines.append(f"- {key}: `{value}`")
    if header:
        lines.append("")
    lines += [
        "F_g(T) is each run's final fitness; Welch's t compares a series with the random policies. "
        "The targets "
        f"(issue 33): PR-based ≥ the paper's method − {WITHIN:.0%}, PR-based above random with Welch's t > "
        f"{T_MIN:g}, S_des the same for at least {SEEDS_AGREE} of the Model 1 seeds (docs/task-suite.md).",
        "",
        "| task | PR-based | random | t | paper's method | evolved | S_des seeds agreeing | targets met |",
        "|---|---|---|---|---|---|---|---|",
    ]

    def cell(task: Task, key: str) -> str:
        s = task.series.get(key)
        return "—" if s is None else f"{s.mean:.3f} ± {s.std:.3f}"

    for task in tasks:
        t = task.t_against_random("pr")
        targets = task.targets()
        judged = [v for v in targets.values() if v is not None]
        _, agree = task.seeds_agreeing()
        lines.append(
            f"| {task.case} | {cell(task, 'pr')} | {cell(task, 'random')} "
            f"| {'—' if t is None else f'{t:.1f}'} "
            f"| {cell(task, 'paper')} | {cell(task, 'evolved')} | {agree} of {len(task.seeds)} "
            f"| {sum(judged)} of {len(judged)} |"
        )
    lines.append("")
    for task in tasks:
        lines += [f"## {task.case}: {task.title}", ""]
        where = f" at T = {task.duration:g} s" if task.duration is not None else ""
        lines += [
            f"| policy | F_g(T){where}, mean ± std | n | Welch's t against random "
            "| relative to the paper's method |",
            "|---|---|---|---|---|",
        ]
        paper = task.series.get("paper")
        for key, _, label in SERIES:
            s = task.series.get(key)
            if s is None:
                if key not in BLIND_OTHER:  # the workflow makes one of the two
                    lines.append(f"| {label} | not run | | | |")
                continue
            t = task.t_against_random(key) if key != "random" else None
            rel = (
                f"{s.mean / paper.mean - 1:+.1%}"
                if paper is not None and paper.mean != 0 and key != "paper"
                else ""
            )
            lines.append(
                f"| {label} | {s.mean:.3f} ± {s.std:.3f} | {len(s.values)} "
                f"| {'' if t is None else f'{t:.1f}'} | {rel} |"
            )
        lines.append("")
        modal, agree = task.seeds_agreeing()
        seeds = "; ".join(f"seed {k}: {_states(task, s)}" for k, s in enumerate(task.seeds)) or "not run"
        lines += [
            f"- S_des of the workflow (`desired.json`): {_states(task, task.desired)}.",
            f"- S_des of {len(task.seeds)} Model 1 seeds (each as the workflow makes it, from"
            f" `desired.members`"
            f" networks): {seeds}. "
            + (
                f"The most common, {_states(task, modal)}, by {agree} of {len(task.seeds)}."
                if task.seeds
                else ""
            ),
        ]
        if task.table2:
            verdicts = ", ".join(
                f"{name} {'holds' if ok else '**fails**'}" for name, ok in task.table2.items()
            )
            lines.append(
                f"- Table 2 (the PR-based policy): {verdicts}; S_static = {_states(task, task.static)}; "
                f"blind spots kept at the training policy: {_states(task, task.blind_spots)}."
            )
        else:
            lines.append("- Table 2: not run.")
        if (check := _check_line(task)) is not None:
            lines.append(check)
        lines.append(
            "- Targets: " + "; ".join(f"{name}: {_verdict(ok)}" for name, ok in task.targets().items()) + "."
        )
        lines.append("")
    return "\n".join(lines).rstrip() + "\n"


def to_json(tasks: Sequence[Task]) -> list[dict[str, Any]]:
    """The table's numbers, one entry per task (what the tests and scripts read)."""
    out = []
    for task in tasks:
        modal, agree = task.seeds_agreeing()
        out.append(
            {
                "case": task.case,
                "duration": task.duration,
                "series": {
                    k: {
                        "label": s.label,
                        "mean": s.mean,
                        "std": s.std,
                        "n": len(s.values),
                        "t_random": task.t_against_random(k) if k != "random" else None,
                    }
                    for k, s in task.series.items()
                },
                "desired": list(task.desired) if task.desired is not None else None,
                "seeds": [list(s) for s in task.seeds],
                "seeds_modal": list(modal) if modal is not None else None,
                "seeds_agreeing": agree,
                "table2": task.table2,
                "static": list(task.static),
                "blind_spots": list(task.blind_spots),
                "blind_spot_check": task.check,
                "targets": task.targets(),
            }
        )
    return out


def run(
    settings: Settings,
    results: Path_,
    out: Path_,
    *,
    header: Mapping[str, str] | None = None,
    json_out: Path_ | None = None,
) -> list[Task]:
    """Collect every task of ``settings.cases`` from ``results`` and write the suite's Markdown (and JSON)."""
    import json

    from swarmkit.atomic import atomic_write_text
    from swarmkit.cases import CASES
    from swarmkit.errors import SwarmkitError

    if not settings.cases:
        raise SwarmkitError("suite-report: no task given (--cases CASE ...)")
    unknown = [c for c in settings.cases if c not in CASES]
    if unknown:
        raise SwarmkitError(
            f"suite-report: unknown case(s) {', '.join(unknown)}; expected some of {', '.join(CASES)}"
        )
    root = Path(results)
    if not root.is_dir():
        raise SwarmkitError(f"suite-report: results folder {root} does not exist")
    tasks = [collect_task(root, c) for c in settings.cases]
    atomic_write_text(out, render(tasks, header))
    if json_out is not None:
        atomic_write_text(json_out, json.dumps(to_json(tasks), indent=2, ensure_ascii=False) + "\n")
    return tasks


def _call(step: Any, c: Call) -> list[Task]:
    from swarmkit.errors import SwarmkitError

    header = {}
    for item in c.extra["header"]:
        key, sep, value = item.partition("=")
        if not sep or not key:
            raise SwarmkitError(f"--header {item!r}: expected KEY=VALUE")
        header[key] = value
    return step(c.settings, c.extra["results"], c.extra["out"], header=header, json_out=c.extra["json_out"])


def _report(tasks: list[Task], c: Call) -> str:
    met = sum(all(v for v in t.targets().values() if v is not None) for t in tasks)
    out = c.extra["out"]
    return f"suite-report: {len(tasks)} tasks, {met} meeting every target they have results for -> {out}"


def desired_seeds(
    settings: DesiredSettings,
    models: Sequence[Path_],
    train: Path_,
    out_dir: Path_,
    per_seed: int = 1,
) -> list[tuple[int, ...]]:
    """S_des of each seed (``swarmkit desired-states`` with the same settings, in one process): seed g is the
    ensemble of networks ``g·per_seed .. g·per_seed + per_seed − 1`` of ``models`` (the first its
    ``--model``, the others its ``--members``), as the workflow's S_des of ``desired.members`` networks;
    ``out_dir/desired_seed<g>.json``, each written as that step writes it."""
    from swarmkit.errors import SwarmkitError
    from swarmkit.steps import desired

    if not models:
        raise SwarmkitError("suite-desired: no Model 1 network given (--models FILE ...)")
    if not isinstance(per_seed, int) or per_seed < 1 or len(models) % per_seed:
        raise SwarmkitError(
            f"suite-desired: --per-seed {per_seed!r} with {len(models)} networks: expected an integer >= 1 "
            "that divides the number of networks (each seed is an ensemble of that many)"
        )
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    found = []
    for g in range(len(models) // per_seed):
        group = list(models[g * per_seed : (g + 1) * per_seed])
        result = desired.run(
            settings,
            desired.Inputs(model=group[0], train=train, members=tuple(group[1:])),
            desired.Outputs(desired=out / f"desired_seed{g}.json"),
        )
        found.append(tuple(int(s) for s in result.desired))
    return found


def _call_seeds(step: Any, c: Call) -> list[tuple[int, ...]]:
    return step(c.settings, c.extra["models"], c.extra["train"], c.extra["out_dir"], int(c.extra["per_seed"]))


def _report_seeds(found: list[tuple[int, ...]], c: Call) -> list[str]:
    per = int(c.extra["per_seed"])
    return [f"seed {k}: S_des = {list(s)}" for k, s in enumerate(found)] + [
        f"suite-desired: {len(found)} seeds of {per} network{'s' if per > 1 else ''}, "
        f"{len(set(found))} distinct S_des -> {c.extra['out_dir']}"
    ]


#: ``swarmkit suite-desired`` (swarmkit.cli_steps): the desired step's settings, several networks.
SEEDS_CLI = StepCommand(
    desired_seeds,
    DesiredSettings,
    extra=(
        Arg(
            ("--models",),
            "Model 1 networks of one recipe and several seeds (k = 0, 1, ...)",
            nargs="+",
            required=True,
            metavar="FILE",
        ),
        Arg(
            ("--per-seed",),
            "networks per seed: seed g is the ensemble of networks g*N .. g*N+N-1 (the workflow: "
            "desired.members)",
            type=int,
            default=1,
            metavar="N",
        ),
        Arg(("--train",), "training dataset (observed states)", required=True, metavar="DIR"),
        Arg(("--out-dir",), "folder of desired_seed<k>.json", required=True, metavar="DIR"),
    ),
    call=_call_seeds,
    report=_report_seeds,
)


#: ``swarmkit suite-report`` (swarmkit.cli_steps).
CLI = StepCommand(
    run,
    Settings,
    extra=(
        Arg(("--results",), "results folder (default: results)", default="results"),
        Arg(("--out",), "output Markdown (results/suite.md)", required=True),
        Arg(("--json-out",), "optional JSON copy of the numbers"),
        Arg(
            ("--header",),
            "a line for the report's header, e.g. 'command=snakemake -j2 suite' (repeatable)",
            action="append",
            default=[],
            metavar="KEY=VALUE",
        ),
    ),
    call=_call,
    report=_report,
)
