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
  verification's ``G^H``. Self-transitions are kept (the pictures leave them out). Where the threshold
  would hide the only way from one state to another, the strongest edges below it that restore the way are
  kept too, with ``faint=True`` (:func:`bridges`), so the picture never looks disconnected when it is not.

Blind-spot states (a state where Model 2 has no evidence that the actions differ, whose policy row is
pinned to the random policy) are read from the policy file's ``metadata.blind_spots`` and from the
verification JSON's ``blind_spots``; absent means none.
"""

from __future__ import annotations

import math
import os
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import networkx as nx
import numpy as np

from swarmkit.cases import CaseStudy
from swarmkit.errors import SwarmkitError
from swarmkit.model2.estimator import TransitionModel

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
    from swarmkit.optimize.pagerank import model_pagerank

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
            g.add_edge(int(i), int(j), key=driver, driver=driver, probability=float(mat[i, j]), faint=False)
    for i, j, driver, prob in bridges(g, {"policy": pp, "environment": pe}):
        g.add_edge(i, j, key=driver, driver=driver, probability=prob, faint=True)
    return g


def bridges(graph: nx.MultiDiGraph, parts: Mapping[str, np.ndarray]) -> list[tuple[int, int, str, float]]:
    """The edges below the threshold that the picture needs: (from, to, driver, probability).

    Why: the threshold keeps a picture readable, but it can hide every edge between two groups of states (a
    new task's states split in two halves, each with its strong edges inside), and the graph then looks like
    two separate parts although the walk, and Proposition 1, cross between them. So, strongest first, each
    edge below the threshold (of the parts ``parts``, above the verification's edge tolerance) is kept when
    the graph drawn so far has no path from its source to its target. Then a state reaches another in the
    picture exactly when the walk can go there: nothing looks disconnected, or one-way, that is not, and an
    edge whose target the drawn graph already reaches is left out (usually all of them: nothing is added).
    The kept edges are marked ``faint`` and drawn as such, so the threshold still means what it says.
    """
    from swarmkit.verify.propositions import EDGE_TOL

    threshold = float(graph.graph.get("threshold", 0.0))
    drawn = nx.DiGraph()
    drawn.add_nodes_from(graph.nodes)
    drawn.add_edges_from((u, v) for u, v in graph.edges() if u != v)
    below = sorted(
        (
            (float(mat[i, j]), int(i), int(j), driver)
            for driver, mat in parts.items()
            for i, j in zip(*np.nonzero((mat > EDGE_TOL) & (mat <= threshold)), strict=True)
            if i != j
        ),
        key=lambda e: (-e[0], e[1], e[2], e[3]),
    )
    out = []
    for prob, i, j, driver in below:
        if not nx.has_path(drawn, i, j):
            drawn.add_edge(i, j)
            out.append((i, j, driver, prob))
    return out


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
    orange (dotted: kept below the threshold, :func:`bridges`), pen width ∝ probability. Every attribute of
    the networkx graph is kept (``networkx`` reads the file back with ``nx.nx_pydot.read_dot``).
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
            "style": "dotted" if d.get("faint") else ("solid" if d["driver"] == "policy" else "dashed"),
            "penwidth": f"{0.5 + 3.0 * prob:.2f}",
            "faint": str(bool(d.get("faint"))).lower(),
        }
        lines.append(f"  {u} -> {v} {_attrs(attrs)};")
    lines.append("}")
    return "\n".join(lines) + "\n"


def read_dot(path: str | os.PathLike[str]) -> nx.MultiDiGraph:
    """Read a DOT file written by :func:`to_dot` back into networkx (needs ``pydot``); node ids as ints."""
    g = nx.nx_pydot.read_dot(os.fspath(path))
    return nx.relabel_nodes(g, {n: int(str(n).strip('"')) for n in g.nodes if str(n).strip('"').isdigit()})
