"""Transparent behaviours a person can read: a policy and the graph it induces (``swarmkit inspect``).

The paper's claim of *transparency* (section "Understandability and verification analysis") rests on two
readable objects: the tabular policy π (N states × M actions) and Model 2's "Google" matrix
``G_π = diag(α) H_π + diag(1 − α) Ê`` (section "Model 2: Transition model"), the graph that the PageRank
optimisation (section "Model-based policy optimization") and the verification of Table 2 (section
"Model-based analysis and verification") reason about. This module builds that graph as a networkx
``MultiDiGraph`` and writes it as a Graphviz DOT file; :mod:`swarmkit.plots.inspection` draws it.

The graph (see docs/inspect.md):

* one node per local state ``0..N-1``, with ``label`` (the case's state label), ``pagerank`` (PageRank of
  ``G_π``, the random walk the optimiser maximises over S_des; 0 for states without information), ``alpha``,
  the flags ``desired``, ``static``, ``blind_spot``, ``observed``, and ``kind`` (``desired``,
  ``transitional`` or ``unobserved``: what the node's fill colour shows);
* edges are the row-normalised ``G_π`` (the walk PageRank runs on), split in its two parts: a
  ``policy`` edge ``i → j`` (key and attribute ``driver``) carries ``α_i H_π(i, j) / Σ_j G_π(i, j)``, an
  ``environment`` edge ``(1 − α_i) Ê(i, j) / Σ_j G_π(i, j)``; an edge is kept when its probability is
  above ``threshold``. Static states (S_static, empty rows of ``H_π``) have no policy edges, as in the
  verification's ``G^H``. Self-transitions are kept (the pictures leave them out).

Blind-spot states (a state where Model 2 has no evidence that the actions differ, whose policy row is
pinned to the random policy) are read from the policy file's ``metadata.blind_spots`` and from the
verification JSON's ``blind_spots``; absent means none.
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import networkx as nx
import numpy as np

from swarmkit.cases import CaseStudy, get_case
from swarmkit.errors import SwarmkitError
from swarmkit.model2 import TransitionModel, atomic_write_text

#: Default edge threshold: transitions less likely than this (per step of the walk out of a state) are not
#: drawn. The verification uses 1e-8; a picture with every such edge of a 16-state model is unreadable.
THRESHOLD = 0.02
DRIVERS = ("policy", "environment")
KINDS = ("desired", "transitional", "unobserved")


@dataclass(frozen=True)
class Counterexamples:
    """One condition of Table 2 as the pictures need it: name, outcome, source → targets, Table 2 text."""

    name: str
    outcome: bool
    kind: str  # "missing paths" (P 1, P 2.2) or "no exit" (P 2.1)
    pairs: dict[int, list[int]]
    text: str


@dataclass
class Inspection:
    """Everything ``swarmkit inspect`` shows for one policy of one case.

    Attributes:
        case: the case study (labels).
        policy: float64 (N, M) policy matrix.
        graph: the transition graph (module doc).
        desired, static, blind_spots, unobserved: state ids.
        conditions: Table 2's P 1, P 2.1, P 2.2 with their counterexamples.
        threshold: the edge threshold of :attr:`graph`.
        pagerank: (N,) PageRank of G under :attr:`policy`.
        baseline: (N, M) baseline policy, or None; pagerank_baseline: (N,) its PageRank, or None.
        sources: the input files (for the DOT comment and reports).
    """

    case: CaseStudy
    policy: np.ndarray
    graph: nx.MultiDiGraph
    desired: list[int]
    static: list[int]
    blind_spots: list[int]
    unobserved: list[int]
    conditions: list[Counterexamples]
    threshold: float
    pagerank: np.ndarray
    baseline: np.ndarray | None = None
    pagerank_baseline: np.ndarray | None = None
    sources: dict[str, str] = field(default_factory=dict)


# ---------------------------------------------------------------------- the graph
def edge_probabilities(
    model: TransitionModel, policy: np.ndarray, static: Iterable[int] = ()
) -> tuple[np.ndarray, np.ndarray]:
    """``(P_policy, P_env)``: the row-normalised ``G_π`` split in its policy and environment parts.

    ``P_policy[i, j] = α_i H_π(i, j) / Σ_j G_π(i, j)``, ``P_env[i, j] = (1 − α_i) Ê(i, j) / Σ_j G_π(i, j)``;
    rows of static states have no policy part (their share is left out before normalising); rows without
    any data stay zero.
    """
    p = model.check_policy(policy)
    a = model.alpha_[:, None]
    hp = a * model.H(p)
    static = [int(s) for s in static]
    if static:
        hp[static] = 0.0
    ep = (1.0 - a) * model.E_
    total = (hp + ep).sum(axis=1, keepdims=True)
    safe = np.where(total > 0, total, 1.0)
    return np.where(total > 0, hp / safe, 0.0), np.where(total > 0, ep / safe, 0.0)


def transition_graph(
    model: TransitionModel,
    policy: np.ndarray,
    *,
    desired: Iterable[int],
    static: Iterable[int] = (),
    blind_spots: Iterable[int] = (),
    labels: Sequence[str] | None = None,
    threshold: float = THRESHOLD,
) -> nx.MultiDiGraph:
    """The transition graph of ``G_π`` (module doc): nodes are all states, edges the parts above threshold."""
    from swarmkit.pagerank import model_pagerank

    if not (math.isfinite(threshold) and 0.0 <= threshold < 1.0):
        raise SwarmkitError(f"edge threshold {threshold} is out of range; expected 0 <= threshold < 1")
    p = model.check_policy(policy)
    n = model.n_states_
    labels = list(labels) if labels is not None else [str(s) for s in range(n)]
    des, sta, blind = set(map(int, desired)), set(map(int, static)), set(map(int, blind_spots))
    pr = model_pagerank(model, model.G(p))
    g = nx.MultiDiGraph(threshold=float(threshold))
    for s in range(n):
        observed = bool(model.observed_[s])
        kind = "unobserved" if not observed else ("desired" if s in des else "transitional")
        g.add_node(
            s,
            label=labels[s],
            kind=kind,
            desired=s in des,
            static=s in sta,
            blind_spot=s in blind,
            observed=observed,
            pagerank=float(pr[s]),
            alpha=float(model.alpha_[s]),
        )
    pp, pe = edge_probabilities(model, p, sta)
    for driver, mat in (("policy", pp), ("environment", pe)):
        for i, j in zip(*np.nonzero(mat > threshold), strict=True):
            g.add_edge(int(i), int(j), key=driver, driver=driver, probability=float(mat[i, j]))
    return g


def edge_set(graph: nx.MultiDiGraph) -> set[tuple[int, int, str]]:
    """``{(from, to, driver)}`` of a transition graph (also of one read back from DOT, ids as ints)."""
    return {(int(u), int(v), str(d["driver"]).strip('"')) for u, v, d in graph.edges(data=True)}


# ---------------------------------------------------------------------- DOT
#: Node fill colours (Okabe & Ito), shared with the pictures.
FILL = {"desired": "#009E73", "transitional": "#56B4E9", "unobserved": "#E5E5E5"}
EDGE_COLOUR = {"policy": "#0072B2", "environment": "#E69F00"}
STATIC_COLOUR = "#D55E00"
BLIND_COLOUR = "#CC79A7"


def _q(value: Any) -> str:
    """A DOT double-quoted string."""
    text = str(value).replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n")
    return f'"{text}"'


def _attrs(items: Mapping[str, Any]) -> str:
    return "[" + ", ".join(f"{k}={_q(v)}" for k, v in items.items()) + "]"


def to_dot(graph: nx.MultiDiGraph, *, name: str = "G", comment: str = "") -> str:
    """The graph as Graphviz DOT (``dot -Tpdf``), styled like the pictures.

    Node fill = kind (desired green, transitional blue, no information grey), octagon = static state,
    purple double border = blind spot, width ∝ √PageRank; policy edges solid blue, environment edges dashed
    orange, pen width ∝ probability. Every attribute of the networkx graph is kept (``networkx`` reads the
    file back with ``nx.nx_pydot.read_dot``).
    """
    graph_attrs = {"layout": "circo", "splines": "true", "threshold": graph.graph.get("threshold", "")}
    lines = []
    if comment:
        lines += [f"// {line}" for line in comment.splitlines()]
    lines += [
        f"digraph {_q(name)} {{",
        f"  graph {_attrs(graph_attrs)};",
        '  node [style="filled", fontname="DejaVu Sans", fontsize="10"];',
        '  edge [fontname="DejaVu Sans", fontsize="8"];',
    ]
    pr_max = max((d["pagerank"] for _, d in graph.nodes(data=True)), default=0.0) or 1.0
    for s, d in graph.nodes(data=True):
        attrs: dict[str, Any] = {
            "label": f"{s}: {d['label']}\nPR {d['pagerank']:.3f}",
            "fillcolor": FILL[d["kind"]],
            "shape": "octagon" if d["static"] else "ellipse",
            "width": f"{0.6 + 1.4 * math.sqrt(d['pagerank'] / pr_max):.3f}",
        }
        if d["static"]:
            attrs["color"] = STATIC_COLOUR
            attrs["penwidth"] = "2.5"
        if d["blind_spot"]:
            attrs["peripheries"] = "2"
            attrs["color"] = BLIND_COLOUR
        if not d["observed"]:
            attrs["style"] = "filled,dashed"
        for key in ("kind", "desired", "static", "blind_spot", "observed"):
            attrs[key] = str(d[key]).lower() if isinstance(d[key], bool) else d[key]
        attrs["pagerank"] = repr(float(d["pagerank"]))
        attrs["alpha"] = repr(float(d["alpha"]))
        attrs["state_label"] = d["label"]
        lines.append(f"  {s} {_attrs(attrs)};")
    for u, v, d in sorted(graph.edges(data=True), key=lambda e: (e[0], e[1], e[2]["driver"])):
        prob = float(d["probability"])
        attrs = {
            "driver": d["driver"],
            "probability": repr(prob),
            "label": f"{prob:.2f}",
            "color": EDGE_COLOUR[d["driver"]],
            "style": "solid" if d["driver"] == "policy" else "dashed",
            "penwidth": f"{0.5 + 3.0 * prob:.2f}",
        }
        lines.append(f"  {u} -> {v} {_attrs(attrs)};")
    lines.append("}")
    return "\n".join(lines) + "\n"


def read_dot(path: str | os.PathLike[str]) -> nx.MultiDiGraph:
    """Read a DOT file written by :func:`to_dot` back into networkx (needs ``pydot``); node ids as ints."""
    g = nx.nx_pydot.read_dot(os.fspath(path))
    return nx.relabel_nodes(g, {n: int(str(n).strip('"')) for n in g.nodes if str(n).strip('"').isdigit()})


# ---------------------------------------------------------------------- inputs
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
    threshold: float = THRESHOLD,
) -> Inspection:
    """Read and cross-check every input (one case throughout) and build the :class:`Inspection`.

    Without ``verification_path`` the verification is run here with its defaults (swarmkit.verify), so the
    static states and counterexamples are those ``swarmkit verify`` would report.
    """
    from swarmkit.pagerank import model_pagerank, read_desired
    from swarmkit.policy import read_policy
    from swarmkit.verify import verify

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
    inspection: Inspection, out_dir: str | os.PathLike[str], *, layout: str = "circular"
) -> list[Path]:
    """Write the pictures (PNG + PDF), the DOT file and, with a baseline, the PageRank change; return paths.

    Files in ``out_dir``: ``policy_heatmap``, ``transition_graph`` (+ ``.dot``), ``counterexamples`` and,
    with a baseline policy, ``pagerank_change`` (baseline → policy, as Fig. 10).
    """
    from swarmkit.plots import inspection as plots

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
