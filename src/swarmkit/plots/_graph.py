"""Drawing primitives of the graph pictures of :mod:`swarmkit.plots.inspection`: node sizes, nodes, labels,
edges, legends, the axes frame and the graph-plus-legend figure.

Kept apart from the pictures themselves so that the transition graph and the counterexample panel, which draw
the same nodes and edges in the same layout, share one encoding (node area ∝ PageRank, fill = kind, octagon =
static, purple ring = blind spot; policy edges solid blue, environment edges dashed orange).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import matplotlib.colors as mcolors
import networkx as nx
import numpy as np
from matplotlib.lines import Line2D

from swarmkit.plots import _common as c
from swarmkit.verify.inspection import BLIND_COLOUR, EDGE_COLOUR, FILL, STATIC_COLOUR

if TYPE_CHECKING:
    from swarmkit.verify.inspection import Inspection

KIND_NAMES = {"desired": "desired (S_des)", "transitional": "transitional", "unobserved": "no information"}
#: Node area [pt²] of the state with the largest PageRank, and of a state with none.
NODE_MAX = 2400.0
NODE_MIN = 160.0


def _node_max(n: int) -> float:
    """Largest node area [pt²] for ``n`` nodes on the circle: neighbours never overlap (0.9 of their gap)."""
    side = _graph_figsize(n)[1]
    pts_per_unit = side * 72 * 0.85 / 3.24  # the axes spans the unit circle plus the label margin
    gap = 2 * math.sin(math.pi / max(n, 2)) * pts_per_unit
    return min(NODE_MAX, (0.9 * gap) ** 2)


def node_sizes(insp: Inspection, nodes: list[int]) -> np.ndarray:
    """Node areas [pt²] ∝ PageRank, between NODE_MIN and the largest area that keeps neighbours apart."""
    pr = np.array([insp.graph.nodes[s]["pagerank"] for s in nodes])
    top = pr.max() if pr.size and pr.max() > 0 else 1.0
    big = _node_max(len(nodes))
    return NODE_MIN + (big - NODE_MIN) * pr / top


def _graph_figsize(n: int) -> tuple[float, float]:
    side = 7.0 if n <= 8 else (8.5 if n <= 16 else 10.0)
    return (side + 4.2, side)


def draw_nodes(ax: Any, insp: Inspection, pos: dict[int, np.ndarray], *, faded: bool = False) -> np.ndarray:
    """Draw the states (fill = kind, octagon = static, ring = blind spot); returns the node areas drawn."""
    g = insp.graph
    nodes = sorted(g.nodes)
    sizes = node_sizes(insp, nodes)
    alpha = 0.35 if faded else 1.0
    for marker, pick in (("o", lambda s: not g.nodes[s]["static"]), ("8", lambda s: g.nodes[s]["static"])):
        idx = [k for k, s in enumerate(nodes) if pick(s)]
        if not idx:
            continue
        xy = np.array([pos[nodes[k]] for k in idx])
        fills = [mcolors.to_rgba(FILL[g.nodes[nodes[k]]["kind"]], alpha) for k in idx]
        edges = [
            STATIC_COLOUR
            if marker == "8"
            else ("#7F7F7F" if g.nodes[nodes[k]]["kind"] == "unobserved" else "black")
            for k in idx
        ]
        ax.scatter(
            xy[:, 0],
            xy[:, 1],
            s=sizes[idx],
            c=fills,
            marker=marker,
            edgecolors=edges,
            linewidths=2.6 if marker == "8" else 0.9,
            zorder=3,
        )
    blind = [k for k, s in enumerate(nodes) if g.nodes[s]["blind_spot"]]
    if blind:
        xy = np.array([pos[nodes[k]] for k in blind])
        ax.scatter(
            xy[:, 0],
            xy[:, 1],
            s=sizes[blind] * 1.9 + 250,
            facecolors="none",
            edgecolors=BLIND_COLOUR,
            linewidths=2.4,
            zorder=2.9,
        )
    for s in nodes:
        ax.text(*pos[s], str(s), ha="center", va="center", fontsize=9, zorder=4, fontweight="bold")
    return sizes


def draw_labels(
    ax: Any,
    insp: Inspection,
    pos: dict[int, np.ndarray],
    circular: bool,
    sizes: np.ndarray,
    extra: dict[int, float] | None = None,
) -> None:
    """State labels just outside each node (and its rings): radially for the circle (along the radius when
    there are more than 16 states, so that neighbours' labels cannot collide), below the node otherwise."""
    g = insp.graph
    radial = circular and len(sizes) > 16
    for k, s in enumerate(sorted(g.nodes)):
        x, y = pos[s]
        label = _label(insp, s)
        ring = math.sqrt(sizes[k] * 1.9 + 250) if g.nodes[s]["blind_spot"] else math.sqrt(sizes[k])
        gap = max(ring, (extra or {}).get(s, 0.0)) / 2 + 5
        if circular:
            r = math.hypot(x, y) or 1.0
            ux, uy = x / r, y / r
        else:
            ux, uy = 0.0, -1.0
        if radial:
            angle = math.degrees(math.atan2(uy, ux))
            left = ux < -1e-9
            ax.annotate(
                label,
                (x, y),
                xytext=(gap * ux, gap * uy),
                textcoords="offset points",
                ha="right" if left else "left",
                va="center",
                rotation=angle + 180 if left else angle,
                rotation_mode="anchor",
                fontsize=9,
                zorder=4,
            )
            continue
        ha = "left" if ux > 0.15 else ("right" if ux < -0.15 else "center")
        va = "bottom" if uy > 0.15 else ("top" if uy < -0.15 else "center")
        ax.annotate(
            label,
            (x, y),
            xytext=(gap * ux, gap * uy),
            textcoords="offset points",
            ha=ha,
            va=va,
            fontsize=9,
            zorder=4,
        )


def _self_probability(insp: Inspection, s: int) -> float:
    """Probability (in the graph, so above the threshold) that a step of the walk stays in ``s``."""
    g = insp.graph
    return sum(d["probability"] for _, v, d in g.out_edges(s, data=True) if v == s)


def _label(insp: Inspection, s: int) -> str:
    """A state's label, with "↺ p" when the walk stays in the state with probability p above the threshold
    (self-transitions are not drawn as edges)."""
    stay = _self_probability(insp, s)
    label = insp.graph.nodes[s]["label"]
    return f"{label}  ↺{stay:.2f}" if stay > 0 else label


def _edges(g: nx.MultiDiGraph, driver: str, *, faint: bool = False) -> list[tuple[int, int, float]]:
    """The drawn edges of one driver: those above the threshold, or (``faint``) those below it that the
    graph keeps to join its parts (:func:`swarmkit.verify.inspection.bridges`)."""
    return sorted(
        (u, v, d["probability"])
        for u, v, d in g.edges(data=True)
        if d["driver"] == driver and u != v and bool(d.get("faint")) == faint
    )


def faint_edges(g: nx.MultiDiGraph) -> list[tuple[int, int, float]]:
    """Every edge kept below the threshold (both drivers)."""
    return sorted(e for driver in ("policy", "environment") for e in _edges(g, driver, faint=True))


def draw_edges(
    ax: Any, insp: Inspection, pos: dict[int, np.ndarray], sizes: np.ndarray, *, faded: bool = False
) -> None:
    """Draw the edges of G, environment-driven arcs under policy-driven ones, clear of the nodes."""
    g = insp.graph
    nodes = sorted(g.nodes)
    for driver, rad, style, faint in (
        ("environment", 0.28, "dashed", True),
        ("policy", 0.12, "solid", True),
        ("environment", 0.28, "dashed", False),
        ("policy", 0.12, "solid", False),
    ):
        edges = _edges(g, driver, faint=faint)
        if not edges:
            continue
        d = nx.DiGraph()
        d.add_nodes_from(nodes)
        d.add_edges_from((u, v) for u, v, _ in edges)
        colour = "#BBBBBB" if faded else EDGE_COLOUR[driver]
        if faint:  # below the threshold, kept to join the graph's parts: thin and dotted, whatever p
            width: Any = 1.4
            line, alpha = "dotted", 0.9
        else:
            width = [0.6 + 4.0 * p for _, _, p in edges] if not faded else 0.8
            line = "solid" if faded else style
            alpha = (0.9 if len(edges) <= 60 else 0.6) if not faded else 0.6
        nx.draw_networkx_edges(
            d,
            pos,
            ax=ax,
            edgelist=[(u, v) for u, v, _ in edges],
            nodelist=nodes,
            node_size=list(sizes),
            width=width,
            edge_color=colour,
            style=line,
            alpha=alpha,
            arrows=True,
            arrowstyle="-|>",
            arrowsize=11,
            connectionstyle=f"arc3,rad={rad}",
            min_source_margin=2,
            min_target_margin=4,
        )


def marker(label: str, *, size: float, face: str, edge: str, width: float = 1.0, shape: str = "o") -> Any:
    """A legend entry that is a node marker (filled disc, ring or octagon)."""
    return Line2D(
        [],
        [],
        marker=shape,
        linestyle="",
        markersize=size,
        markerfacecolor=face,
        markeredgecolor=edge,
        markeredgewidth=width,
        label=label,
    )


def node_legend(insp: Inspection) -> list[Any]:
    """Legend entries for the node encoding (kinds present, static, blind spot)."""
    kinds = [
        k
        for k in ("desired", "transitional", "unobserved")
        if any(d["kind"] == k for _, d in insp.graph.nodes(data=True))
    ]
    handles = [
        marker(KIND_NAMES[k], size=11, face=FILL[k], edge="black" if k != "unobserved" else "#7F7F7F")
        for k in kinds
    ]
    handles.append(
        marker(
            "static (empty row of H)" + ("" if insp.static else " (none)"),
            size=11,
            face="white",
            edge=STATIC_COLOUR,
            width=2.4,
            shape="8",
        )
    )
    handles.append(
        marker(
            "blind spot" + ("" if insp.blind_spots else " (none)"),
            size=15,
            face="none",
            edge=BLIND_COLOUR,
            width=2.2,
        )
    )
    return handles


def edge_legend(insp: Inspection, *, faded: bool = False) -> list[Any]:
    """Legend entries for the edge encoding; one grey entry when the edges are drawn faded."""
    if faded:
        handles = [
            Line2D([], [], color="#BBBBBB", linewidth=1.0, label=f"transition of G (p > {insp.threshold:g})")
        ]
        if faint_edges(insp.graph):
            label = f"dotted: p ≤ {insp.threshold:g}, the only way"
            handles.append(Line2D([], [], color="#BBBBBB", linewidth=1.0, linestyle=":", label=label))
        return handles
    none = {d: "" if _edges(insp.graph, d) else " (none)" for d in ("policy", "environment")}
    handles = [
        Line2D(
            [], [], color=EDGE_COLOUR["policy"], linewidth=2.5, label="policy-driven: α·H" + none["policy"]
        ),
        Line2D(
            [],
            [],
            color=EDGE_COLOUR["environment"],
            linewidth=2.5,
            linestyle="--",
            label="environment-driven: (1−α)·E" + none["environment"],
        ),
    ]
    faint = faint_edges(insp.graph)
    if faint:
        n = len(faint)
        label = f"dotted: p ≤ {insp.threshold:g}, kept where the walk has\nno other way ({n})"
        handles.append(Line2D([], [], color="#404040", linewidth=1.4, linestyle=":", label=label))
    return handles


def frame(ax: Any, pos: dict[int, np.ndarray], circular: bool, insp: Inspection) -> None:
    """Axis limits with room for the labels (radial ones need more), equal aspect, no axes."""
    xy = np.array(list(pos.values()))
    pad = 0.62 if circular else 0.25
    n = len(pos)
    if circular and n > 16:  # radial labels: room for the longest one (about 5.4 pt per character at 9 pt)
        pts_per_unit = _graph_figsize(n)[1] * 72 * 0.85 / 3.24
        longest = max(len(_label(insp, s)) for s in pos)
        pad = max(pad, 0.12 + (longest * 5.4 + 20) / pts_per_unit)
    ax.set_xlim(xy[:, 0].min() - pad, xy[:, 0].max() + pad)
    ax.set_ylim(xy[:, 1].min() - pad, xy[:, 1].max() + pad)
    ax.set_aspect("equal")
    ax.axis("off")


def split_figure(n: int) -> tuple[Any, Any, Any]:
    """A figure with the graph on a square axes on the left and a blank legend axes on the right."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=_graph_figsize(n), dpi=c.DPI, layout="constrained")
    w, h = _graph_figsize(n)
    ax, side = fig.subplots(1, 2, width_ratios=[h, w - h])
    side.axis("off")
    return fig, ax, side
