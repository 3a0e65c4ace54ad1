"""The ``inspect`` step (issue 14; the paper's transparency claim): the optimised policy and the graph it
induces as pictures a person can read, a DOT file and Table 2 on that graph (docs/inspect.md).

The graph is built by :mod:`swarmkit.verify.inspection` (a model and a policy in, a networkx graph out) and
drawn by
:mod:`swarmkit.plots.inspection`; this module reads and cross-checks the input files (one case throughout)
and writes the outputs.
"""

from __future__ import annotations

import json
import os
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from swarmkit.cli_steps import StepCommand, arg
from swarmkit.errors import SwarmkitError
from swarmkit.settings import setting

if TYPE_CHECKING:
    from swarmkit.verify.inspection import Counterexamples, Inspection

Path_ = str | os.PathLike[str]

#: The node layouts of :func:`swarmkit.plots.inspection.layout_positions` (kept here so that building the
#: CLI does not import networkx or matplotlib; a test keeps the two equal).
LAYOUTS = ("circular", "shell", "spring", "kamada-kawai")


#: An edge threshold is a probability below 1 (the range of Settings.threshold and of each case's default).
THRESHOLD_RANGE = {"minimum": 0, "exclusive_maximum": 1}


@dataclass(frozen=True)
class Settings:
    threshold: float = setting(
        0.02,
        "draw transitions more likely than this (the workflow's default is the case's, Thresholds)",
        config="inspect.threshold.{case}",
        **THRESHOLD_RANGE,
    )
    layout: str = setting("circular", "node layout (networkx)", config="inspect.layout", choices=LAYOUTS)


def _case_threshold(default: float, case: str) -> Any:
    return setting(
        default,
        f"edge threshold of case {case}",
        config=f"inspect.threshold.{case}",
        cli=False,
        **THRESHOLD_RANGE,
    )


@dataclass(frozen=True)
class Thresholds:
    """``inspect.threshold`` of the workflow when it is a mapping: the edge threshold per case. A's robots
    rarely leave a state (its transitions are small); C's environment graph is dense (at 0.02 it has about
    450 edges)."""

    A: float = _case_threshold(0.01, "A")
    B1: float = _case_threshold(0.02, "B1")
    B2: float = _case_threshold(0.02, "B2")
    C: float = _case_threshold(0.05, "C")


@dataclass(frozen=True)
class Inputs:
    case: str = arg("case study (A, B1, B2, C, or one added with swarmkit --case-module)")
    policy: Path_ = arg("policy file (YAML) to inspect", flag="--policy")
    model2: Path_ = arg("Model 2 file written by 'swarmkit model2'", flag="--model2")
    desired: Path_ = arg("desired-state file (JSON with 'case' and 'desired')", flag="--desired")
    verification: Path_ | None = arg(
        "verification JSON of this policy ('swarmkit verify --out-json'); default: verify here",
        flag="--verification",
        default=None,
    )
    baseline: Path_ | None = arg(
        "a second policy (e.g. a random one): also draw the PageRank change baseline -> policy",
        flag="--baseline-policy",
        default=None,
    )


@dataclass(frozen=True)
class Outputs:
    folder: Path_ = arg("output folder", flag="--out")


def run(settings: Settings, inputs: Inputs, outputs: Outputs) -> list[Path]:
    """Build the inspection from the input files and write its pictures and DOT file; the paths written."""
    insp = inspect_files(
        inputs.case,
        policy_path=inputs.policy,
        model2_path=inputs.model2,
        desired_path=inputs.desired,
        verification_path=inputs.verification,
        baseline_path=inputs.baseline,
        threshold=settings.threshold,
    )
    return write_inspection(insp, outputs.folder, layout=settings.layout)


def _read_json(path: Path, what: str) -> dict[str, Any]:
    try:
        doc = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise SwarmkitError(f"{what} {path} does not exist") from None
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise SwarmkitError(f"{what} {path} is not readable JSON ({exc})") from None
    if not isinstance(doc, dict):
        raise SwarmkitError(f"{what} {path}: expected a JSON object")
    return doc


def _state_ids(value: Any, n: int, where: str) -> list[int]:
    if value is None:
        return []
    if not isinstance(value, list) or not all(isinstance(s, int) and not isinstance(s, bool) for s in value):
        raise SwarmkitError(f"{where}: expected a list of integer state ids, got {value!r}")
    bad = sorted(s for s in value if not 0 <= s < n)
    if bad:
        raise SwarmkitError(f"{where}: state id(s) {bad} out of range 0..{n - 1}")
    return sorted(set(value))


def _conditions_from_json(doc: Mapping[str, Any], path: Path) -> list[Counterexamples]:
    from swarmkit.verify.inspection import Counterexamples

    out = []
    conditions = doc.get("conditions")
    if not isinstance(conditions, list):
        raise SwarmkitError(f"verification file {path}: key 'conditions' must be a list (Table 2's rows)")
    for c in conditions:
        try:
            pairs = {int(e["from"]): [int(t) for t in e["to"]] for e in c.get("counterexamples", [])}
            out.append(
                Counterexamples(
                    str(c["name"]), bool(c["outcome"]), str(c["kind"]), pairs, str(c.get("text", ""))
                )
            )
        except (KeyError, TypeError, ValueError, AttributeError):
            raise SwarmkitError(
                f"verification file {path}: condition {c!r} lacks 'name', 'outcome', 'kind' or "
                "'counterexamples' with 'from'/'to'"
            ) from None
    return out


def _conditions_from_report(report: Any) -> list[Counterexamples]:
    from swarmkit.verify.inspection import Counterexamples

    return [
        Counterexamples(c.name, c.outcome, c.kind, dict(c.counterexamples), c.counterexample_text(sep=" "))
        for c in report.conditions
    ]


def inspect_files(
    case: str,
    *,
    policy_path: str | os.PathLike[str],
    model2_path: str | os.PathLike[str],
    desired_path: str | os.PathLike[str],
    verification_path: str | os.PathLike[str] | None = None,
    baseline_path: str | os.PathLike[str] | None = None,
    threshold: float = Settings.threshold,
) -> Inspection:
    """Read and cross-check every input (one case throughout) and build the :class:`Inspection`.

    Without ``verification_path`` the verification is run here with its defaults
    (swarmkit.verify.propositions), so the static states and counterexamples are those ``swarmkit verify``
    would report."""
    import numpy as np

    from swarmkit.cases import get_case
    from swarmkit.model2.estimator import TransitionModel
    from swarmkit.optimize.pagerank import model_pagerank, read_desired
    from swarmkit.policy import read_policy
    from swarmkit.verify.inspection import Inspection, transition_graph
    from swarmkit.verify.propositions import verify

    study = get_case(case) if case in _known_cases() else None
    if study is None:
        raise SwarmkitError(f"unknown case {case!r}; expected one of {', '.join(_known_cases())}")
    model = TransitionModel.load(model2_path, case=study.name)
    if model.case is not None and model.case != study.name:
        raise SwarmkitError(f"model file {model2_path} is for case {model.case}, expected case {study.name}")
    if (model.n_states_, model.n_actions_) != study.policy_shape:
        raise SwarmkitError(
            f"model file {model2_path} has {model.n_states_} states and {model.n_actions_} action(s); case "
            f"{study.name} has {study.n_states} and {study.n_actions}"
        )
    policy = read_policy(policy_path, case=study.name)
    desired = read_desired(desired_path, study.name)
    n = study.n_states
    blind = set(_state_ids(policy.metadata.get("blind_spots"), n, f"{policy_path}: metadata.blind_spots"))
    if verification_path is not None:
        vpath = Path(verification_path)
        doc = _read_json(vpath, "verification file")
        if doc.get("case") != study.name:
            raise SwarmkitError(
                f"verification file {vpath} is for case {doc.get('case')!r}, expected case {study.name!r}"
            )
        static = _state_ids(doc.get("static"), n, f"verification file {vpath}: key 'static'")
        des = _state_ids(doc.get("desired"), n, f"verification file {vpath}: key 'desired'")
        dropped = _state_ids(
            doc.get("desired_dropped", []), n, f"verification file {vpath}: 'desired_dropped'"
        )
        if sorted(set(des) | set(dropped)) != sorted(desired):
            raise SwarmkitError(
                f"verification file {vpath} was made for desired states {sorted(set(des) | set(dropped))}, "
                f"but {desired_path} lists {desired}; rerun 'swarmkit verify' on the same inputs"
            )
        blind |= set(_state_ids(doc.get("blind_spots"), n, f"verification file {vpath}: key 'blind_spots'"))
        conditions = _conditions_from_json(doc, vpath)
    else:
        report = verify(model, policy, desired, study)
        static = list(report.static)
        conditions = _conditions_from_report(report)
    graph = transition_graph(
        model,
        policy.matrix,
        desired=desired,
        static=static,
        blind_spots=blind,
        labels=study.state_labels,
        threshold=threshold,
    )
    baseline = pr_base = None
    sources = {
        "policy": os.fspath(policy_path),
        "model2": os.fspath(model2_path),
        "desired": os.fspath(desired_path),
    }
    if verification_path is not None:
        sources["verification"] = os.fspath(verification_path)
    if baseline_path is not None:
        base = read_policy(baseline_path, case=study.name)
        baseline = base.matrix
        pr_base = model_pagerank(model, model.G(baseline))
        sources["baseline"] = os.fspath(baseline_path)
    return Inspection(
        case=study,
        policy=policy.matrix,
        graph=graph,
        desired=sorted(desired),
        static=sorted(static),
        blind_spots=sorted(blind),
        unobserved=model.unobserved,
        conditions=conditions,
        threshold=float(threshold),
        pagerank=np.array([graph.nodes[s]["pagerank"] for s in range(n)]),
        baseline=baseline,
        pagerank_baseline=pr_base,
        sources=sources,
    )


def _known_cases() -> list[str]:
    from swarmkit.cases import CASES

    return list(CASES)


def write_inspection(
    inspection: Inspection, out_dir: str | os.PathLike[str], *, layout: str = Settings.layout
) -> list[Path]:
    """Write the pictures (PNG + PDF), the DOT file and, with a baseline, the PageRank change; return paths.

    Files in ``out_dir``: ``policy_heatmap``, ``transition_graph`` (+ ``.dot``), ``counterexamples`` and,
    with a baseline policy, ``pagerank_change`` (baseline → policy, as Fig. 10).
    """
    from swarmkit.atomic import atomic_write_text
    from swarmkit.plots import inspection as plots
    from swarmkit.verify.inspection import to_dot

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    paths: list[Path] = []
    paths += plots.plot_policy_heatmap(inspection, out=out / "policy_heatmap")
    pos = plots.layout_positions(inspection.graph, layout)
    paths += plots.plot_transition_graph(inspection, out=out / "transition_graph", pos=pos)
    paths += plots.plot_counterexamples(inspection, out=out / "counterexamples", pos=pos)
    dot = out / "transition_graph.dot"
    comment = (
        f"swarmkit inspect: case {inspection.case.name}, transition graph of G under the policy "
        f"(edges: probability > {inspection.threshold:g})\n"
        + "\n".join(f"{k}: {v}" for k, v in inspection.sources.items())
    )
    atomic_write_text(dot, to_dot(inspection.graph, name=f"case {inspection.case.name}", comment=comment))
    paths.append(dot)
    if inspection.pagerank_baseline is not None:
        paths += plots.plot_baseline_change(inspection, out=out / "pagerank_change")
    return paths


#: ``swarmkit inspect`` (swarmkit.cli_steps): the paths written, one a line.
CLI = StepCommand(run, Settings, Inputs, Outputs, report=lambda paths, c: map(str, paths))
