"""The ``verify`` step (paper Sec. 3.4, Table 2): a policy on Model 2 -> static states, Propositions 1-2 and
the deadlock analysis (Markdown and JSON), and the PageRank analysis of Figs. 9-10."""

from __future__ import annotations

import os
from collections.abc import Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from swarmkit.cli_steps import Call, StepCommand, arg
from swarmkit.settings import setting

if TYPE_CHECKING:
    from swarmkit.verify.propositions import VerificationReport

Path_ = str | os.PathLike[str]


@dataclass(frozen=True)
class Settings:
    static_tol: float = setting(
        1e-3, "S_static: raw row sum of H_pi <= this", config="verify.static_tol", minimum=0
    )
    edge_tol: float = setting(
        1e-8, "graph edge threshold (edges of H_pi and E above this)", config="verify.edge_tol", minimum=0
    )


@dataclass(frozen=True)
class Inputs:
    model2: Path_ = arg("Model 2 file written by 'swarmkit model2'", flag="--model2")
    policy: Path_ = arg("policy file (YAML)", flag="--policy")
    desired: Path_ = arg("desired-state file (JSON with 'case' and 'desired')", flag="--desired")


@dataclass(frozen=True)
class Outputs:
    md: Path_ = arg("report in Table 2's layout (Markdown)", flag="--out-md")
    json: Path_ = arg("report as JSON", flag="--out-json")
    #: The Figs. 9-10 analysis (CSV, or JSON/Parquet by extension), or None.
    pagerank: Path_ | None = arg(
        "optional PageRank analysis table of Figs. 9-10 (CSV; JSON or Parquet by extension)",
        flag="--pagerank-out",
        aliases=("--out-pagerank",),
        default=None,
    )


def run(
    settings: Settings, inputs: Inputs, outputs: Outputs, *, metadata: Mapping[str, Any] | None = None
) -> VerificationReport:
    """Model 2 + policy + desired states -> Table 2.

    All inputs are read and cross-checked (one case throughout) before anything is written; every output is
    written atomically. ``metadata`` is added to the report's.
    """
    from swarmkit.atomic import atomic_write_text
    from swarmkit.errors import SwarmkitError
    from swarmkit.model2.estimator import TransitionModel
    from swarmkit.optimize.pagerank import read_desired
    from swarmkit.policy import read_policy
    from swarmkit.verify.propositions import pagerank_analysis, verify

    model = TransitionModel.load(inputs.model2)
    if model.case is None:
        raise SwarmkitError(f"model file {inputs.model2} names no case; rebuild it with 'swarmkit model2'")
    policy = read_policy(inputs.policy, case=model.case)
    desired = read_desired(inputs.desired, model.case)
    report = verify(
        model, policy, desired, model.case, static_tol=settings.static_tol, edge_tol=settings.edge_tol
    )
    report.metadata.update(
        {
            "model2": os.fspath(inputs.model2),
            "policy": os.fspath(inputs.policy),
            "desired": os.fspath(inputs.desired),
        }
    )
    report.metadata.update(dict(metadata or {}))
    analysis = pagerank_analysis(model, None, policy, desired) if outputs.pagerank is not None else None
    md, js = report.to_markdown(), report.to_json()
    atomic_write_text(outputs.md, md)
    atomic_write_text(outputs.json, js)
    if analysis is not None and outputs.pagerank is not None:
        analysis.write(outputs.pagerank)
    return report


def _report(report: VerificationReport, c: Call) -> str:
    outcomes = ", ".join(f"{x.name} {x.outcome}" for x in report.conditions)
    return f"verify: case {report.case}, {outcomes}; deadlock: {report.deadlock}"


#: ``swarmkit verify`` (swarmkit.cli_steps).
CLI = StepCommand(run, Settings, Inputs, Outputs, report=_report)
