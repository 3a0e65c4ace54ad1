"""Pictures of a policy and of its transition graph (``swarmkit inspect``, :mod:`swarmkit.verify.inspection`).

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
available (``layout=``). The nodes, edges, labels and legends that the graph pictures share are drawn by
:mod:`swarmkit.plots._graph`.
"""

from __future__ import annotations

import math
import os
import textwrap
from pathlib import Path
from typing import TYPE_CHECKING

import networkx as nx
import numpy as np
import pandas as pd
from matplotlib.lines import Line2D

from swarmkit.errors import SwarmkitError
from swarmkit.plots import _common as c
from swarmkit.plots import _graph as gd
from swarmkit.verify.inspection import FILL, STATIC_COLOUR

if TYPE_CHECKING:
    from swarmkit.verify.inspection import Inspection

LAYOUTS = ("circular", "shell", "spring", "kamada-kawai")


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
        fig, ax, side = gd.split_figure(n)
        sizes = gd.draw_nodes(ax, insp, pos)
        gd.draw_edges(ax, insp, pos, sizes)
        gd.draw_labels(ax, insp, pos, circular, sizes)
        gd.frame(ax, pos, circular, insp)
        top = int(np.argmax(insp.pagerank))
        leg = side.legend(
            handles=gd.node_legend(insp) + gd.edge_legend(insp),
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
                f"{insp.threshold:g}, and dotted below it where the walk has no other way from one state to "
                f"another; ↺p by a label: the state is kept with probability p (self-transition). "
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
        fig, ax, side = gd.split_figure(n)
        nodes = sorted(insp.graph.nodes)
        sizes = gd.node_sizes(insp, nodes)
        gd.draw_edges(ax, insp, pos, sizes, faded=True)
        sizes = gd.draw_nodes(ax, insp, pos)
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
        gd.draw_labels(ax, insp, pos, circular, sizes, rings)
        gd.frame(ax, pos, circular, insp)
        handles = []
        if sources:
            handles.append(
                gd.marker("source of a counterexample", size=17, face="none", edge=STATIC_COLOUR, width=3)
            )
        if targets:
            handles.append(
                gd.marker("cannot be reached from a source", size=17, face="none", edge="black", width=1.5)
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
        handles += gd.edge_legend(insp, faded=True) + gd.node_legend(insp)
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
    from swarmkit.verify.propositions import format_ids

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
            f"those of G above {insp.threshold:g} (dotted: below it, where the walk has no other way).",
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
