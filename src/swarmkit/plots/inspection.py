"""Pictures of a policy and of its transition graph (``swarmkit inspect``, :mod:`swarmkit.inspection`).

* :func:`plot_policy_heatmap` — the policy as a heat map: one row per local state (id and label), one column
  per action (the case's action names; a single column for the one-action cases A and C), every cell
  annotated; a column on the right names the states that are desired, static, blind spots or unobserved.
* :func:`plot_transition_graph` — the graph of ``G_π``: node area ∝ PageRank, fill = desired /
  transitional / no information, octagon = static state, purple ring = blind spot; policy-driven edges solid
  blue, environment-driven edges dashed orange, line width ∝ probability; edges are curved, so ``i → j``
  and ``j → i`` are two separate arcs.
* :func:`plot_counterexamples` — the same layout with Table 2's counterexamples on it.
* :func:`plot_baseline_change` — PageRank change from a baseline policy to the policy (Fig. 10's picture).

Nodes sit on a circle in state order by default (the states of every case have a natural order: number of
neighbours, sector occupancy, food-change bin), labels outside the circle; other networkx layouts are
available (``layout=``).
"""

from __future__ import annotations

import math
import os
import textwrap
from pathlib import Path
from typing import TYPE_CHECKING, Any

import matplotlib.colors as mcolors
import networkx as nx
import numpy as np
import pandas as pd
from matplotlib.lines import Line2D

from swarmkit.errors import SwarmkitError
from swarmkit.inspection import BLIND_COLOUR, EDGE_COLOUR, FILL, STATIC_COLOUR
from swarmkit.plots import _common as c

if TYPE_CHECKING:
    from swarmkit.inspection import Inspection

LAYOUTS = ("circular", "shell", "spring", "kamada-kawai")
KIND_NAMES = {"desired": "desired (S_des)", "transitional": "transitional", "unobserved": "no information"}
#: Node area [pt²] of the state with the largest PageRank, and of a state with none.
NODE_MAX = 2400.0
NODE_MIN = 160.0


# ---------------------------------------------------------------------- shared
def _tags(insp: Inspection, s: int) -> list[str]:
    tags = []
    if s in insp.unobserved:
        tags.append("no information")
    if s in insp.desired:
        tags.append("desired")
    if s in insp.static:
        tags.append("static")
    if s in insp.blind_spots:
        tags.append("blind spot")
    return tags


def layout_positions(graph: nx.MultiDiGraph, layout: str = "circular") -> dict[int, np.ndarray]:
    """Node positions (unit scale, centred on 0) for ``layout`` (one of :data:`LAYOUTS`)."""
    nodes = sorted(graph.nodes)
    if layout == "circular":
        # State 0 at the top, ids increasing clockwise (reads like a clock face).
        n = len(nodes)
        return {
            s: np.array([math.sin(2 * math.pi * k / n), math.cos(2 * math.pi * k / n)])
            for k, s in enumerate(nodes)
        }
    simple = nx.DiGraph()
    simple.add_nodes_from(nodes)
    for u, v, d in graph.edges(data=True):
        if u != v:
            w = simple.get_edge_data(u, v, {}).get("weight", 0.0)
            simple.add_edge(u, v, weight=w + d["probability"])
    if layout == "shell":
        shells = [
            [s for s in nodes if graph.nodes[s]["kind"] == kind]
            for kind in ("desired", "transitional", "unobserved")
        ]
        return nx.shell_layout(simple, [sh for sh in shells if sh])
    if layout == "spring":
        return nx.spring_layout(simple.to_undirected(), weight="weight", seed=0)
    if layout == "kamada-kawai":
        return nx.kamada_kawai_layout(simple.to_undirected())
    raise SwarmkitError(f"unknown graph layout {layout!r}; expected one of {', '.join(LAYOUTS)}")


def _node_max(n: int) -> float:
    """Largest node area [pt²] for ``n`` nodes on the circle: neighbours never overlap (0.9 of their gap)."""
    side = _graph_figsize(n)[1]
    pts_per_unit = side * 72 * 0.85 / 3.24  # the axes spans the unit circle plus the label margin
    gap = 2 * math.sin(math.pi / max(n, 2)) * pts_per_unit
    return min(NODE_MAX, (0.9 * gap) ** 2)


def _node_sizes(insp: Inspection, nodes: list[int]) -> np.ndarray:
    pr = np.array([insp.graph.nodes[s]["pagerank"] for s in nodes])
    top = pr.max() if pr.size and pr.max() > 0 else 1.0
    big = _node_max(len(nodes))
    return NODE_MIN + (big - NODE_MIN) * pr / top


def _graph_figsize(n: int) -> tuple[float, float]:
    side = 7.0 if n <= 8 else (8.5 if n <= 16 else 10.0)
    return (side + 4.2, side)


def _draw_nodes(ax: Any, insp: Inspection, pos: dict[int, np.ndarray], *, faded: bool = False) -> np.ndarray:
    g = insp.graph
    nodes = sorted(g.nodes)
    sizes = _node_sizes(insp, nodes)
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


def _draw_labels(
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


def _edges(g: nx.MultiDiGraph, driver: str) -> list[tuple[int, int, float]]:
    return sorted(
        (u, v, d["probability"]) for u, v, d in g.edges(data=True) if d["driver"] == driver and u != v
    )


def _draw_edges(
    ax: Any, insp: Inspection, pos: dict[int, np.ndarray], sizes: np.ndarray, *, faded: bool = False
) -> None:
    g = insp.graph
    nodes = sorted(g.nodes)
    for driver, rad, style in (("environment", 0.28, "dashed"), ("policy", 0.12, "solid")):
        edges = _edges(g, driver)
        if not edges:
            continue
        d = nx.DiGraph()
        d.add_nodes_from(nodes)
        d.add_edges_from((u, v) for u, v, _ in edges)
        colour = "#BBBBBB" if faded else EDGE_COLOUR[driver]
        nx.draw_networkx_edges(
            d,
            pos,
            ax=ax,
            edgelist=[(u, v) for u, v, _ in edges],
            nodelist=nodes,
            node_size=list(sizes),
            width=[0.6 + 4.0 * p for _, _, p in edges] if not faded else 0.8,
            edge_color=colour,
            style="solid" if faded else style,
            alpha=(0.9 if len(edges) <= 60 else 0.6) if not faded else 0.6,
            arrows=True,
            arrowstyle="-|>",
            arrowsize=11,
            connectionstyle=f"arc3,rad={rad}",
            min_source_margin=2,
            min_target_margin=4,
        )


def _marker(label: str, *, size: float, face: str, edge: str, width: float = 1.0, shape: str = "o") -> Any:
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


def _node_legend(insp: Inspection) -> list[Any]:
    kinds = [
        k
        for k in ("desired", "transitional", "unobserved")
        if any(d["kind"] == k for _, d in insp.graph.nodes(data=True))
    ]
    handles = [
        _marker(KIND_NAMES[k], size=11, face=FILL[k], edge="black" if k != "unobserved" else "#7F7F7F")
        for k in kinds
    ]
    handles.append(
        _marker(
            "static (empty row of H)" + ("" if insp.static else " (none)"),
            size=11,
            face="white",
            edge=STATIC_COLOUR,
            width=2.4,
            shape="8",
        )
    )
    handles.append(
        _marker(
            "blind spot" + ("" if insp.blind_spots else " (none)"),
            size=15,
            face="none",
            edge=BLIND_COLOUR,
            width=2.2,
        )
    )
    return handles


def _edge_legend(insp: Inspection, *, faded: bool = False) -> list[Any]:
    if faded:
        return [
            Line2D([], [], color="#BBBBBB", linewidth=1.0, label=f"transition of G (p > {insp.threshold:g})")
        ]
    none = {d: "" if _edges(insp.graph, d) else " (none)" for d in ("policy", "environment")}
    return [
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


def _frame(ax: Any, pos: dict[int, np.ndarray], circular: bool, insp: Inspection) -> None:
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


def _split_figure(n: int) -> tuple[Any, Any, Any]:
    from matplotlib.figure import Figure

    fig = Figure(figsize=_graph_figsize(n), dpi=c.DPI, layout="constrained")
    w, h = _graph_figsize(n)
    ax, side = fig.subplots(1, 2, width_ratios=[h, w - h])
    side.axis("off")
    return fig, ax, side


# ---------------------------------------------------------------------- heat map
def plot_policy_heatmap(insp: Inspection, *, out: str | os.PathLike[str]) -> list[Path]:
    """The policy as a heat map: states as rows (id: label), actions as columns, values in every cell."""
    case = insp.case
    p = insp.policy
    n, m = p.shape
    rows = [f"{s}: {lab}" for s, lab in enumerate(case.state_labels)]
    tags = [", ".join(_tags(insp, s)) for s in range(n)]
    label_w = max(len(r) for r in rows) * 0.075
    tag_w = max((len(t) for t in tags), default=0) * 0.075
    width = max(5.8, 1.4 + label_w + tag_w + 0.82 * m + 1.3)
    height = max(3.6, 0.33 * n + (2.6 if m > 1 else 1.6))
    with c.style():
        fig, ax = c.new_figure((width, height))
        ax.grid(False)
        for side in ("top", "right", "left", "bottom"):
            ax.spines[side].set_visible(False)
        im = ax.imshow(p, cmap="viridis", vmin=0.0, vmax=1.0, aspect="auto", interpolation="nearest")
        for s in range(n):
            for a in range(m):
                v = p[s, a]
                ax.text(
                    a,
                    s,
                    f"{v:.2f}",
                    ha="center",
                    va="center",
                    fontsize=8.5,
                    color="black" if v > 0.55 else "white",
                )
        ax.set_yticks(range(n), rows)
        ax.set_xticks(range(m), list(case.action_labels))
        if m > 1:
            ax.tick_params(axis="x", top=True, labeltop=True, bottom=False, labelbottom=False)
            for t in ax.get_xticklabels():
                t.set(rotation=40, ha="left", rotation_mode="anchor")
        if m > 1:
            ax.xaxis.set_label_position("top")
        ax.set_xlabel("Action" if m > 1 else "")
        ax.set_ylabel("Local state")
        ax.tick_params(length=0)
        right = ax.secondary_yaxis("right")
        right.set_yticks(range(n), tags)
        right.tick_params(length=0)
        right.spines["right"].set_visible(False)
        for t, s in zip(right.get_yticklabels(), range(n), strict=True):
            if s in insp.unobserved:
                t.set_color("#7F7F7F")
            elif s in insp.static:
                t.set_color(STATIC_COLOUR)
            elif s in insp.desired:
                t.set_color(FILL["desired"])
        what = (
            f"P({case.action_labels[0]} | state)"
            if case.policy_kind == "bernoulli"
            else "P(action | state), rows sum to 1"
        )
        cb = fig.colorbar(
            im, ax=ax, shrink=min(1.0, 6.0 / height), pad=0.02, location="bottom" if m == 1 else "right"
        )
        cb.set_label(what)
        c.set_title(fig, case.name, "policy")
        return c.save(fig, out)


# ---------------------------------------------------------------------- graph
def plot_transition_graph(
    insp: Inspection, *, out: str | os.PathLike[str], pos: dict[int, np.ndarray] | None = None
) -> list[Path]:
    """The transition graph of G under the policy (see the module doc for the encoding)."""
    pos = pos if pos is not None else layout_positions(insp.graph)
    circular = _is_circular(pos)
    n = insp.graph.number_of_nodes()
    with c.style():
        fig, ax, side = _split_figure(n)
        sizes = _draw_nodes(ax, insp, pos)
        _draw_edges(ax, insp, pos, sizes)
        _draw_labels(ax, insp, pos, circular, sizes)
        _frame(ax, pos, circular, insp)
        top = int(np.argmax(insp.pagerank))
        leg = side.legend(
            handles=_node_legend(insp) + _edge_legend(insp),
            loc="upper left",
            title=(
                "Node: local state, area ∝ PageRank of G\n"
                f"(largest: state {top}, {insp.pagerank[top]:.2f})\n"
                "Edge: transition, width ∝ probability"
            ),
            alignment="left",
            labelspacing=1.0,
            borderpad=0.8,
            frameon=False,
        )
        leg._legend_box.align = "left"
        side.text(
            0.0,
            0.0,
            textwrap.fill(
                f"Edges: row-normalised G = α·H + (1−α)·E, each part drawn where its probability > "
                f"{insp.threshold:g}; ↺p by a label: the state is kept with probability p (self-transition). "
                "i\u00a0→\u00a0j and j\u00a0→\u00a0i are separate arcs; "
                "the arrowhead marks the target.",
                44,
            ),
            transform=side.transAxes,
            fontsize=9,
            va="bottom",
            ha="left",
            color="#404040",
        )
        c.set_title(fig, insp.case.name, "transition graph of G under the policy")
        return c.save(fig, out)


def _is_circular(pos: dict[int, np.ndarray]) -> bool:
    r = np.array([np.hypot(*p) for p in pos.values()])
    return bool(r.size and np.allclose(r, 1.0))


def plot_counterexamples(
    insp: Inspection, *, out: str | os.PathLike[str], pos: dict[int, np.ndarray] | None = None
) -> list[Path]:
    """Table 2's counterexamples on the transition graph: sources ringed red, the states they cannot reach
    ringed black (dashed), missing paths drawn as dotted red arrows (when there are at most 24 of them), and
    every condition's outcome and counterexamples written beside the graph in Table 2's notation."""
    pos = pos if pos is not None else layout_positions(insp.graph)
    circular = _is_circular(pos)
    n = insp.graph.number_of_nodes()
    failing = [cond for cond in insp.conditions if cond.pairs]
    sources = sorted({s for cond in failing for s in cond.pairs})
    targets = sorted(
        {t for cond in failing if cond.kind == "missing paths" for ts in cond.pairs.values() for t in ts}
    )
    missing = sorted(
        {
            (s, t)
            for cond in failing
            if cond.kind == "missing paths"
            for s, ts in cond.pairs.items()
            for t in ts
            if s != t
        }
    )
    with c.style():
        fig, ax, side = _split_figure(n)
        nodes = sorted(insp.graph.nodes)
        sizes = _node_sizes(insp, nodes)
        _draw_edges(ax, insp, pos, sizes, faded=True)
        sizes = _draw_nodes(ax, insp, pos)
        ring = {s: sizes[nodes.index(s)] for s in nodes}
        if targets:
            xy = np.array([pos[s] for s in targets])
            ax.scatter(
                xy[:, 0],
                xy[:, 1],
                s=[ring[s] * 1.5 + 450 for s in targets],
                facecolors="none",
                edgecolors="black",
                linestyle="--",
                linewidths=1.6,
                zorder=2.8,
            )
        if sources:
            xy = np.array([pos[s] for s in sources])
            ax.scatter(
                xy[:, 0],
                xy[:, 1],
                s=[ring[s] * 1.5 + 450 for s in sources],
                facecolors="none",
                edgecolors=STATIC_COLOUR,
                linewidths=3.2,
                zorder=2.8,
            )
        drawn = bool(missing) and len(missing) <= 24
        if drawn:
            d = nx.DiGraph()
            d.add_nodes_from(nodes)
            d.add_edges_from(missing)
            nx.draw_networkx_edges(
                d,
                pos,
                ax=ax,
                edgelist=missing,
                nodelist=nodes,
                node_size=list(sizes),
                width=1.6,
                edge_color=STATIC_COLOUR,
                style=":",
                arrows=True,
                arrowstyle="-|>",
                arrowsize=12,
                connectionstyle="arc3,rad=-0.18",
                min_target_margin=6,
            )
        rings = {s: math.sqrt(ring[s] * 1.5 + 450) for s in {*sources, *targets}}
        _draw_labels(ax, insp, pos, circular, sizes, rings)
        _frame(ax, pos, circular, insp)
        handles = []
        if sources:
            handles.append(
                _marker("source of a counterexample", size=17, face="none", edge=STATIC_COLOUR, width=3)
            )
        if targets:
            handles.append(
                _marker("cannot be reached from a source", size=17, face="none", edge="black", width=1.5)
            )
        if drawn:
            handles.append(
                Line2D(
                    [],
                    [],
                    color=STATIC_COLOUR,
                    linestyle=":",
                    linewidth=2,
                    label="missing path (no path in G^H)",
                )
            )
        handles += _edge_legend(insp, faded=True) + _node_legend(insp)
        title = (
            "Table 2 on the graph"
            if failing
            else "Table 2: every condition holds,\nno counterexample to show"
        )
        side.legend(
            handles=handles, loc="upper left", frameon=False, labelspacing=0.9, alignment="left", title=title
        )
        side.text(
            0.0,
            0.0,
            _conditions_text(insp),
            transform=side.transAxes,
            fontsize=9,
            va="bottom",
            ha="left",
            family="DejaVu Sans",
            linespacing=1.35,
        )
        c.set_title(fig, insp.case.name, "verification counterexamples (Table 2) on the transition graph")
        return c.save(fig, out)


def _conditions_text(insp: Inspection) -> str:
    from swarmkit.verify import format_ids

    parts = []
    for cond in insp.conditions:
        head = f"{cond.name}: {'holds' if cond.outcome else 'fails'}"
        if cond.pairs:
            what = "missing paths" if cond.kind == "missing paths" else "no exit in E"
            items = [f"  ({s}, {format_ids(t)})" for s, t in cond.pairs.items()]
            if len(items) > 8:
                items = [*items[:7], f"  … and {len(items) - 7} more (see Table 2)"]
            head += f" — {what}:\n" + "\n".join(textwrap.fill(i, 46, subsequent_indent="    ") for i in items)
        parts.append(head)
    static = format_ids(insp.static, "s") if insp.static else "∅"
    parts.append(textwrap.fill(f"S_static = {static}", 46))
    if insp.unobserved:
        parts.append(textwrap.fill(f"No information on {format_ids(insp.unobserved, 's')}", 46))
    parts.append(
        textwrap.fill(
            "Paths are checked in G^H with every non-zero entry; the faded edges are "
            f"only those of G above {insp.threshold:g}.",
            46,
        )
    )
    return "\n".join(parts)


# ---------------------------------------------------------------------- baseline
def plot_baseline_change(insp: Inspection, *, out: str | os.PathLike[str]) -> list[Path]:
    """PageRank change from the baseline policy to the policy, drawn as Fig. 10."""
    from swarmkit.plots.pagerank import plot_pagerank_change

    if insp.pagerank_baseline is None:
        raise SwarmkitError("no baseline policy given; the PageRank change needs --baseline-policy")
    n = insp.case.n_states
    table = pd.DataFrame(
        {
            "state": range(n),
            "label": list(insp.case.state_labels),
            "delta": insp.pagerank - insp.pagerank_baseline,
            "desired": [s in insp.desired for s in range(n)],
            "tag": [
                "no information"
                if s in insp.unobserved
                else ("desired" if s in insp.desired else "transitional")
                for s in range(n)
            ],
        }
    )
    table.attrs["source"] = "swarmkit inspect --baseline-policy"
    return plot_pagerank_change(table, case=insp.case.name, out=out)
