"""Model-based analysis and verification (paper section "Model-based analysis and verification", Table 2).

From Model 2 and a policy π this module checks, with networkx graphs of ``H_π`` and ``Ê``, the paper's local
conditions for deadlocks and livelocks, **as the paper defines them** (docs/design.md, "The original
pipeline"; each difference from the original's shortcuts is a row of docs/fidelity.md):

* ``S_static`` = the states whose row of ``H_π`` is empty (eq. (ostatic)); "empty" means a raw row sum
  ``Σ_k π(s, k)·[Â_k(s, ·) ≠ 0]`` ≤ ``static_tol`` (read before the row normalisation of ``H_π``, which would
  make an almost empty row look full). The original instead took the states whose *policy* row sums to
  < 0.001, which for several actions is (almost) never the case.
* The three deadlock outcomes of "Identifying deadlocks from local states": ``S_static = ∅`` (no
  deadlock), ``S_static ⊆ S_des`` (the swarm may stop only in desired global states), otherwise a deadlock
  may be present, caused by ``S_static − S_des``.
* **P 1** (Proposition 1): in ``G^H`` a path from every ``s ∉ S_des`` to every ``s ∈ S_des``.
* **P 2.1** (Proposition 2, condition 1): in ``G^E`` every ``s ∈ S_static − S_des`` has a direct transition to
  some ``s ∉ S_static``.
* **P 2.2** (Proposition 2, condition 2): in ``G^H`` a path from every ``s ∉ S_static`` to every ``s ∈ S``
  (the paper's "all s ∉ S_static"; the original checked only the active *undesired* states).

Only states with information (that occur in some training count) take part; the others are reported as
"no information" (paper Table 2A). Node labels are the original state ids throughout (the original
re-indexed its arrays after deleting isolates but kept using the old ids: fixed). ``G^H`` has an edge
``i → j`` where ``H_π(i, j) > edge_tol``, except out of static states (they do not transition by their
policy); ``G^E`` where ``Ê(i, j) > edge_tol``. Counterexamples are all reported, grouped by source state as
in Table 2: "Missing paths: (0, {3,4,5})".

:func:`pagerank_analysis` gives the numbers behind Figs. 9 and 10.
"""

from __future__ import annotations

import json
import os
from collections.abc import Iterable, Sequence
from dataclasses import asdict, dataclass, field
from typing import Any

import networkx as nx
import numpy as np

from swarmkit.atomic import atomic_write_text
from swarmkit.cases import CaseStudy, get_case
from swarmkit.errors import SwarmkitError, check_is_fitted
from swarmkit.model2.estimator import TransitionModel, mean_random_policy
from swarmkit.optimize.pagerank import FprEvaluator, model_pagerank, validate_desired

#: Default tolerance on the raw row sums of H_π for S_static (the original's policy threshold, 0.001:
#: for one action the raw row sum *is* π(s) wherever Â has data).
STATIC_TOL = 1e-3
#: Default edge threshold of the graphs (the original binarised its matrices at > 1e-8).
EDGE_TOL = 1e-8

DEADLOCK_NONE = "none"
DEADLOCK_DESIRED_ONLY = "desired-only"
DEADLOCK_POSSIBLE = "possible"


# ---------------------------------------------------------------------- formatting helpers
def format_ids(ids: Iterable[int], prefix: str = "", run: int = 6) -> str:
    """``{3,4,5}`` / ``{12,13,15-29}``: ids in braces, ≥ ``run`` consecutive ids written as a range.

    This is Table 2's notation: the paper writes ``(0, {3,4,5})``, ``{s_1,...,s_5}`` in full and
    ``{12,13,15-29}``, ``{s_{1-15}}`` as ranges.
    """
    xs = sorted(set(int(i) for i in ids))
    parts: list[str] = []
    i = 0
    while i < len(xs):
        j = i
        while j + 1 < len(xs) and xs[j + 1] == xs[j] + 1:
            j += 1
        if j - i + 1 >= run:
            parts.append(f"{prefix}{xs[i]}-{prefix}{xs[j]}")
        else:
            parts.extend(f"{prefix}{x}" for x in xs[i : j + 1])
        i = j + 1
    sep = ", " if prefix else ","
    return "{" + sep.join(parts) + "}"


def _names(ids: Sequence[int]) -> str:
    """ "s6 and s7" / "s1, s2 and s3"."""
    items = [f"s{i}" for i in ids]
    if len(items) <= 1:
        return "".join(items)
    return ", ".join(items[:-1]) + " and " + items[-1]


# ---------------------------------------------------------------------- report
@dataclass(frozen=True)
class ConditionResult:
    """One row of Table 2.

    Attributes:
        name: ``"P 1"``, ``"P 2.1"`` or ``"P 2.2"``.
        outcome: True when the condition holds.
        kind: ``"missing paths"`` (P 1, P 2.2: source → the targets it cannot reach in ``G^H``) or
            ``"no exit"`` (P 2.1: static undesired state → its ``G^E`` successors, none of them non-static).
        counterexamples: source state → sorted target states, sources ascending.
        statement: what was checked, in words.
    """

    name: str
    outcome: bool
    kind: str
    counterexamples: dict[int, list[int]]
    statement: str

    def counterexample_text(self, sep: str = "\n") -> str:
        """``Missing paths:`` + one ``(s, {targets})`` per source, or ``-`` when there is none."""
        if not self.counterexamples:
            return "-"
        head = "Missing paths:" if self.kind == "missing paths" else "No exit to a non-static state in E:"
        lines = [f"({s}, {format_ids(t)})" for s, t in self.counterexamples.items()]
        return head + sep + ("," + sep).join(lines)

    def to_dict(self) -> dict[str, Any]:
        return {
            "name": self.name,
            "outcome": self.outcome,
            "kind": self.kind,
            "statement": self.statement,
            "counterexamples": [{"from": s, "to": t} for s, t in self.counterexamples.items()],
            "text": self.counterexample_text(sep=" "),
        }


@dataclass
class VerificationReport:
    """Everything :func:`verify` found, with Table 2's Markdown and a JSON form.

    Attributes:
        case: case-study name; title and state_labels for the report.
        static: S_static (ids); desired: S_des (ids with information); desired_dropped: desired states
            without information; unobserved: states without information ("no information on ...").
        deadlock: ``"none"``, ``"desired-only"`` or ``"possible"``; deadlock_states: S_static − S_des.
        conditions: P 1, P 2.1, P 2.2.
        alpha_outside: states with information whose α is 0 or 1 (Proposition 2 assumes 0 < α < 1).
        static_tol, edge_tol: the thresholds used.
        blind_spots: states whose policy row was kept at the training policy because Model 2 has no
            evidence that the actions differ there (:mod:`swarmkit.optimize.blindspots`; from the policy's
            metadata).
    """

    case: str
    title: str
    state_labels: tuple[str, ...]
    static: list[int]
    desired: list[int]
    desired_dropped: list[int]
    unobserved: list[int]
    deadlock: str
    deadlock_states: list[int]
    conditions: list[ConditionResult]
    alpha_outside: list[int]
    static_tol: float
    edge_tol: float
    metadata: dict[str, Any] = field(default_factory=dict)
    blind_spots: list[int] = field(default_factory=list)

    def condition(self, name: str) -> ConditionResult:
        """The condition called ``name`` (``"P 1"``, ``"P 2.1"``, ``"P 2.2"``)."""
        for c in self.conditions:
            if c.name.replace(" ", "") == name.replace(" ", ""):
                return c
        raise KeyError(name)

    @property
    def proposition1(self) -> bool:
        return self.condition("P 1").outcome

    @property
    def proposition2(self) -> bool:
        return self.condition("P 2.1").outcome and self.condition("P 2.2").outcome

    @property
    def livelock_free(self) -> bool:
        """Success independent of the initial local states per the model: P 1, or P 2.1 and P 2.2."""
        return self.proposition1 or self.proposition2

    def deadlock_text(self) -> str:
        if self.deadlock == DEADLOCK_NONE:
            return "S_static = ∅: no deadlock (every state has a non-zero probability of transition)."
        if self.deadlock == DEADLOCK_DESIRED_ONLY:
            return (
                "S_static ∪ S_des = S_des: the swarm may cease to transition, but only in desired global "
                "states (not a deadlock)."
            )
        return (
            f"S_static ∪ S_des ≠ S_des: a deadlock may be present, caused by the static undesired state(s) "
            f"{format_ids(self.deadlock_states, 's')}."
        )

    def caption(self) -> str:
        """Table 2's caption: case, S_static, S_des and the states without information."""
        static = format_ids(self.static, "s") if self.static else "∅"
        text = f"Case study {self.case}, S_static = {static}, S_des = {format_ids(self.desired, 's')}."
        if self.unobserved:
            text += f" No information on {_names(self.unobserved)}."
        if self.desired_dropped:
            text += f" Desired but without information (left out): {format_ids(self.desired_dropped, 's')}."
        if self.blind_spots:
            text += (
                f" Blind spots (no evidence that the actions differ; kept at the training policy): "
                f"{format_ids(self.blind_spots, 's')}."
            )
        return text

    def to_markdown(self) -> str:
        """Table 2's layout: caption, Condition / Outcome / Counterexamples; then deadlocks and labels."""
        lines = [
            f"### Verification, case study {self.case} ({self.title})",
            "",
            self.caption(),
            "",
            "| Condition | Outcome | Counterexamples |",
            "|---|---|---|",
        ]
        for c in self.conditions:
            lines.append(f"| {c.name} | {c.outcome} | {c.counterexample_text(sep='<br>')} |")
        lines += ["", f"**Deadlocks.** {self.deadlock_text()}", ""]
        verdict = "holds" if self.livelock_free else "does not hold"
        lines.append(
            f"**Livelocks.** Success independent of the initial local states (P 1, or P 2.1 and P 2.2) "
            f"{verdict} according to the model."
        )
        if self.alpha_outside:
            lines += [
                "",
                "Note: Proposition 2 assumes 0 < α(s) < 1; α is 0 or 1 for "
                f"{format_ids(self.alpha_outside, 's')}.",
            ]
        mentioned = sorted(
            set(self.static)
            | set(self.desired)
            | set(self.unobserved)
            | set(self.desired_dropped)
            | set(self.blind_spots)
        )
        for c in self.conditions:
            for s, t in c.counterexamples.items():
                mentioned.extend([s, *t])
        mentioned = sorted(set(mentioned))
        if mentioned:
            lines += ["", "States: " + "; ".join(f"s{s} = {self.state_labels[s]}" for s in mentioned) + "."]
        lines.append(
            f"\n<sub>S_static: raw row sum of H_π ≤ {self.static_tol:g}; "
            f"graph edges: entries > {self.edge_tol:g}.</sub>"
        )
        return "\n".join(lines) + "\n"

    def to_dict(self) -> dict[str, Any]:
        return {
            "case": self.case,
            "title": self.title,
            "static": self.static,
            "desired": self.desired,
            "desired_dropped": self.desired_dropped,
            "unobserved": self.unobserved,
            "blind_spots": self.blind_spots,
            "deadlock": {
                "outcome": self.deadlock,
                "states": self.deadlock_states,
                "text": self.deadlock_text(),
            },
            "conditions": [c.to_dict() for c in self.conditions],
            "proposition1": self.proposition1,
            "proposition2": self.proposition2,
            "livelock_free": self.livelock_free,
            "alpha_outside": self.alpha_outside,
            "static_tol": self.static_tol,
            "edge_tol": self.edge_tol,
            "state_labels": list(self.state_labels),
            "caption": self.caption(),
            "metadata": self.metadata,
        }

    def to_json(self) -> str:
        return json.dumps(self.to_dict(), indent=2, ensure_ascii=False) + "\n"


# ---------------------------------------------------------------------- verification
def _resolve(model: TransitionModel, policy: Any, case: CaseStudy | str) -> tuple[CaseStudy, np.ndarray]:
    study = case if isinstance(case, CaseStudy) else get_case(case)
    check_is_fitted(model)
    if model.case is not None and model.case != study.name:
        raise SwarmkitError(f"Model 2 is for case {model.case}, but case {study.name} was asked for")
    if (model.n_states_, model.n_actions_) != study.policy_shape:
        raise SwarmkitError(
            f"Model 2 has {model.n_states_} states and {model.n_actions_} action(s); case {study.name} has "
            f"{study.n_states} and {study.n_actions}"
        )
    pcase = getattr(policy, "case", None)
    if pcase is not None and pcase != study.name:
        raise SwarmkitError(f"the policy is for case {pcase}, but case {study.name} is being verified")
    matrix = getattr(policy, "matrix", policy)
    return study, model.check_policy(matrix)


def graphs(
    model: TransitionModel, policy: np.ndarray, *, static_tol: float = STATIC_TOL, edge_tol: float = EDGE_TOL
) -> tuple[nx.DiGraph, nx.DiGraph, list[int]]:
    """``(G^H, G^E, S_static)`` on the states with information, nodes labelled by their state ids."""
    p = model.check_policy(policy)
    obs = model.observed_states
    raw = model.H_raw(p)
    h = model.H(p)
    static = [s for s in obs if raw[s].sum() <= static_tol]
    static_set = set(static)
    gh = nx.DiGraph()
    ge = nx.DiGraph()
    gh.add_nodes_from(obs)
    ge.add_nodes_from(obs)
    for i in obs:
        if i not in static_set:
            gh.add_edges_from((i, int(j)) for j in np.flatnonzero(h[i] > edge_tol))
        ge.add_edges_from((i, int(j)) for j in np.flatnonzero(model.E_[i] > edge_tol))
    return gh, ge, static


def verify(
    model: TransitionModel,
    policy: Any,
    desired: Iterable[int] | np.ndarray,
    case: CaseStudy | str,
    *,
    static_tol: float = STATIC_TOL,
    edge_tol: float = EDGE_TOL,
    blind_spots: Iterable[int] = (),
) -> VerificationReport:
    """Check the deadlock outcome and Propositions 1 and 2 for ``policy`` under ``model`` (see module doc).

    ``policy`` is a matrix ``(N, M)`` or a :class:`swarmkit.policy.Policy` (its case must match); a
    Policy's ``blind_spots`` metadata is reported unless ``blind_spots`` is given.
    """
    if not blind_spots and hasattr(policy, "metadata"):
        blind_spots = policy.metadata.get("blind_spots") or ()
    study, p = _resolve(model, policy, case)
    if static_tol < 0 or edge_tol < 0:
        raise SwarmkitError(f"tolerances must be >= 0, got static_tol={static_tol}, edge_tol={edge_tol}")
    ids = validate_desired(desired, study.n_states)
    observed = set(model.observed_states)
    des = [int(s) for s in ids if s in observed]
    dropped = [int(s) for s in ids if s not in observed]
    if not des:
        raise SwarmkitError(f"none of the desired states {ids.tolist()} occur in the model's counts")
    gh, ge, static = graphs(model, p, static_tol=static_tol, edge_tol=edge_tol)
    nodes = sorted(gh.nodes)
    des_set, static_set = set(des), set(static)
    reach = {s: nx.descendants(gh, s) | {s} for s in nodes}

    # P 1: paths from every undesired state to every desired state.
    p1: dict[int, list[int]] = {}
    for s in nodes:
        if s in des_set:
            continue
        missing = sorted(t for t in des if t not in reach[s])
        if missing:
            p1[s] = missing
    # P 2.1: every static undesired state has a direct E-transition to a non-static state.
    p21: dict[int, list[int]] = {}
    for s in static:
        if s in des_set:
            continue
        succ = sorted(int(t) for t in ge.successors(s))
        if not any(t not in static_set for t in succ):
            p21[s] = succ
    # P 2.2: paths from every non-static state to every state.
    p22: dict[int, list[int]] = {}
    for s in nodes:
        if s in static_set:
            continue
        missing = sorted(t for t in nodes if t not in reach[s])
        if missing:
            p22[s] = missing

    conditions = [
        ConditionResult(
            "P 1", not p1, "missing paths", p1, "in G^H, a path from every s ∉ S_des to every s ∈ S_des"
        ),
        ConditionResult(
            "P 2.1",
            not p21,
            "no exit",
            p21,
            "in G^E, every s ∈ S_static − S_des has a direct transition to some s ∉ S_static",
        ),
        ConditionResult(
            "P 2.2", not p22, "missing paths", p22, "in G^H, a path from every s ∉ S_static to every s ∈ S"
        ),
    ]
    deadlock_states = sorted(static_set - des_set)
    if not static:
        deadlock = DEADLOCK_NONE
    elif not deadlock_states:
        deadlock = DEADLOCK_DESIRED_ONLY
    else:
        deadlock = DEADLOCK_POSSIBLE
    alpha = model.alpha_
    alpha_outside = [s for s in nodes if not 0.0 < alpha[s] < 1.0]
    return VerificationReport(
        case=study.name,
        title=study.title,
        state_labels=tuple(study.state_labels),
        static=sorted(static),
        desired=des,
        desired_dropped=dropped,
        unobserved=model.unobserved,
        deadlock=deadlock,
        deadlock_states=deadlock_states,
        conditions=conditions,
        alpha_outside=alpha_outside,
        static_tol=float(static_tol),
        edge_tol=float(edge_tol),
        blind_spots=sorted(int(b) for b in blind_spots),
    )


# ---------------------------------------------------------------------- PageRank analysis (Figs. 9, 10)
@dataclass
class PageRankAnalysis:
    """PageRank per state behind Figs. 9 and 10 (0 for states without information).

    Attributes:
        pr_H: PageRank of ``H_π`` alone under the training policy (Fig. 9, "H^π only").
        pr_E: PageRank of ``Ê`` alone (Fig. 9, "E only").
        pr_train, pr_opt: PageRank of ``G`` under the training and the optimised policy.
        delta: ``pr_opt − pr_train`` (Fig. 10: new minus old).
        tags: per state ``"desired"``, ``"transitional"`` or ``"no information"``.
        fpr_train, fpr_opt: F_pr of the two policies.
    """

    case: str | None
    states: list[int]
    pr_H: list[float]
    pr_E: list[float]
    pr_train: list[float]
    pr_opt: list[float]
    delta: list[float]
    tags: list[str]
    fpr_train: float
    fpr_opt: float
    training_policy: str
    labels: list[str] = field(default_factory=list)

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)

    def to_json(self) -> str:
        return json.dumps(self.to_dict(), indent=2, ensure_ascii=False) + "\n"

    def to_frame(self) -> Any:
        """One row per state: ``state, label, tag, desired, observed, pagerank_H, pagerank_E,
        pagerank_train, pagerank_opt, delta`` (the tables of Figs. 9 and 10)."""
        import pandas as pd

        labels = self.labels or [str(s) for s in self.states]
        return pd.DataFrame(
            {
                "state": self.states,
                "label": labels,
                "tag": self.tags,
                "desired": [t == "desired" for t in self.tags],
                "observed": [t != "no information" for t in self.tags],
                "pagerank_H": self.pr_H,
                "pagerank_E": self.pr_E,
                "pagerank_train": self.pr_train,
                "pagerank_opt": self.pr_opt,
                "delta": self.delta,
            }
        )

    def write(self, path: str | os.PathLike[str]) -> None:
        """Write atomically as JSON (``.json``), Parquet (``.parquet``) or CSV (anything else)."""
        from swarmkit.atomic import atomic_path

        name = str(path)
        if name.endswith(".json"):
            atomic_write_text(path, self.to_json())
            return
        frame = self.to_frame()
        with atomic_path(path) as tmp:
            if name.endswith(".parquet"):
                frame.to_parquet(tmp, index=False)
            else:
                frame.to_csv(tmp, index=False)


def pagerank_analysis(
    model: TransitionModel,
    policy_train: np.ndarray | None,
    policy_opt: Any,
    desired: Iterable[int] | np.ndarray,
) -> PageRankAnalysis:
    """PageRank of H only and E only under the training model, and its change under the optimised policy.

    ``policy_train=None`` takes the mean random policy (0.5 per entry for one action, uniform rows for
    several): what the training data's random policies amount to on average. Everything uses the same
    ``G = diag(α) H_π + diag(1 − α) Ê`` as the optimiser. (The original's figure instead used
    count-dominated ``G0/G1`` built from raw counts, docs/design.md, "Verification".)
    """
    check_is_fitted(model)
    n, m = model.n_states_, model.n_actions_
    source = "given"
    if policy_train is None:
        policy_train = mean_random_policy(n, m)
        source = "mean random policy"
    p0 = model.check_policy(getattr(policy_train, "matrix", policy_train))
    p1 = model.check_policy(getattr(policy_opt, "matrix", policy_opt))
    ev = FprEvaluator(model, desired)
    des = set(int(s) for s in ev.desired)
    pr_h = model_pagerank(model, model.H(p0))
    pr_e = model_pagerank(model, model.E_)
    pr0 = model_pagerank(model, model.G(p0))
    pr1 = model_pagerank(model, model.G(p1))
    tags = [
        "no information" if not model.observed_[s] else ("desired" if s in des else "transitional")
        for s in range(n)
    ]
    return PageRankAnalysis(
        case=model.case,
        states=list(range(n)),
        pr_H=pr_h.tolist(),
        pr_E=pr_e.tolist(),
        pr_train=pr0.tolist(),
        pr_opt=pr1.tolist(),
        delta=(pr1 - pr0).tolist(),
        tags=tags,
        fpr_train=ev(p0),
        fpr_opt=ev(p1),
        training_policy=source,
        labels=_labels(model.case, n),
    )


def _labels(case: str | None, n: int) -> list[str]:
    from swarmkit.cases import CASES

    study = CASES.get(case) if case is not None else None
    if study is not None and study.n_states == n:
        return list(study.state_labels)
    return [str(s) for s in range(n)]
