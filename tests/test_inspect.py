"""``swarmkit inspect``: the transition graph follows from Model 2's matrices, the DOT file reads back,
and the command's pictures and errors."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import table2a

from swarmkit.cli import main
from swarmkit.errors import SwarmkitError
from swarmkit.model2.estimator import TransitionModel, normalize_rows
from swarmkit.policy import Policy, write_policy
from swarmkit.steps.inspect import inspect_files
from swarmkit.verify.inspection import (
    THRESHOLD,
    edge_probabilities,
    edge_set,
    read_dot,
    to_dot,
    transition_graph,
)


def three_state_model() -> tuple[TransitionModel, np.ndarray]:
    """One action, three states: 0 -move-> 1 -move-> 2; the environment takes 1 to 0 or 2 and 2 to 0.

    α = (1, 1/2, 0); with π = (0.5, 1, 0.2) the row-normalised G is, by hand:
    row 0: policy 0→1 1.0; row 1: policy 1→2 0.5, environment 1→0 0.25, 1→2 0.25; row 2: environment 2→0 1.0.
    """
    c = np.zeros((2, 3, 3), dtype=np.int64)
    c[0, 0, 1] = 4
    c[0, 1, 2] = 2
    c[1, 1, 0] = 1
    c[1, 1, 2] = 1
    c[1, 2, 0] = 3
    return TransitionModel().fit(c), np.array([[0.5], [1.0], [0.2]])


def test_graph_nodes_and_edges_follow_from_the_matrices() -> None:
    model, policy = three_state_model()
    np.testing.assert_allclose(model.alpha_, [1.0, 0.5, 0.0])
    g = transition_graph(model, policy, desired=[2], labels=["a", "b", "c"], threshold=0.0)
    assert sorted(g.nodes) == [0, 1, 2]
    edges = {(u, v, d["driver"]): d["probability"] for u, v, d in g.edges(data=True)}
    assert edges == pytest.approx(
        {
            (0, 1, "policy"): 1.0,
            (1, 2, "policy"): 0.5,
            (1, 0, "environment"): 0.25,
            (1, 2, "environment"): 0.25,
            (2, 0, "environment"): 1.0,
        }
    )
    assert [g.nodes[s]["kind"] for s in range(3)] == ["transitional", "transitional", "desired"]
    assert [g.nodes[s]["label"] for s in range(3)] == ["a", "b", "c"]
    assert sum(g.nodes[s]["pagerank"] for s in range(3)) == pytest.approx(1.0)
    # The two parts add up to the row-normalised G (the walk PageRank runs on).
    pp, pe = edge_probabilities(model, policy)
    np.testing.assert_allclose(pp + pe, normalize_rows(model.G(policy)))
    # The threshold drops the weak edges, only them.
    strong = transition_graph(model, policy, desired=[2], threshold=0.3)
    assert edge_set(strong) == {(0, 1, "policy"), (1, 2, "policy"), (2, 0, "environment")}


def test_static_states_have_no_policy_edges_and_flags_are_kept() -> None:
    model, policy = three_state_model()
    g = transition_graph(model, policy, desired=[2], static=[1], blind_spots=[0], threshold=0.0)
    assert (1, 2, "policy") not in edge_set(g)
    assert {(1, 0, "environment"), (1, 2, "environment")} <= edge_set(g)
    out_of_1 = [d["probability"] for _, _, d in g.out_edges(1, data=True)]
    assert sum(out_of_1) == pytest.approx(1.0)  # renormalised over what is left
    assert g.nodes[1]["static"] and not g.nodes[0]["static"]
    assert g.nodes[0]["blind_spot"] and not g.nodes[2]["blind_spot"]


def test_unobserved_states_are_nodes_without_edges() -> None:
    c = np.zeros((2, 4, 4), dtype=np.int64)
    c[0, 0, 1] = c[1, 1, 0] = 2
    model = TransitionModel().fit(c)
    g = transition_graph(model, np.full((4, 1), 0.5), desired=[1], threshold=0.0)
    assert g.nodes[3]["kind"] == "unobserved" and g.degree(3) == 0 and g.nodes[3]["pagerank"] == 0.0


def test_bad_threshold_is_an_error() -> None:
    model, policy = three_state_model()
    with pytest.raises(SwarmkitError, match="threshold"):
        transition_graph(model, policy, desired=[2], threshold=1.5)


@pytest.mark.filterwarnings("ignore::DeprecationWarning")  # pydot's use of pyparsing
def test_dot_file_parses_back_with_the_same_edges(tmp_path: Path) -> None:
    pytest.importorskip("pydot")
    model, policy = three_state_model()
    labels = ['a "quoted" state', "Δfood ∈ [-1/3, 0)", "back\\slash; {x}"]
    g = transition_graph(model, policy, desired=[2], static=[], blind_spots=[1], labels=labels, threshold=0.0)
    path = tmp_path / "g.dot"
    path.write_text(to_dot(g, name="case X", comment="a comment"), encoding="utf-8")
    back = read_dot(path)
    assert sorted(back.nodes) == [0, 1, 2]
    assert edge_set(back) == edge_set(g)
    for u, v, d in back.edges(data=True):
        assert float(d["probability"].strip('"')) == pytest.approx(
            g.edges[u, v, d["driver"].strip('"')]["probability"]
        )
    assert [
        back.nodes[s]["state_label"].strip('"').replace('\\"', '"').replace("\\\\", "\\") for s in range(3)
    ] == labels
    assert back.nodes[1]["blind_spot"].strip('"') == "true"
    assert back.nodes[2]["kind"].strip('"') == "desired"


def two_halves_model(*, joined: bool = True) -> TransitionModel:
    """Case A's 8 states in two halves, 0-3 and 4-7, each a strong cycle of actions and of the environment;
    ``joined``: one action in ~130 leaves each half (3 -> 4 and 7 -> 0), below the 0.02 threshold."""
    c = np.zeros((2, 8, 8), dtype=np.int64)
    for half in (0, 4):
        for k in range(4):
            c[0, half + k, half + (k + 1) % 4] = 100
            c[1, half + k, half + (k + 2) % 4] = 30
    if joined:
        c[0, 3, 4] = c[0, 7, 0] = 1
    return TransitionModel(case="A").fit(c)


def test_edges_below_the_threshold_are_kept_where_the_walk_has_no_other_way() -> None:
    import networkx as nx

    policy = np.full((8, 1), 0.6)
    g = transition_graph(two_halves_model(), policy, desired=[1, 5], threshold=0.02)
    faint = {(u, v, d["driver"]) for u, v, d in g.edges(data=True) if d["faint"]}
    assert faint == {(3, 4, "policy"), (7, 0, "policy")}
    assert all(g.edges[u, v, k]["probability"] <= 0.02 for u, v, k in faint)
    strong = nx.DiGraph((u, v) for u, v, d in g.edges(data=True) if not d["faint"])
    assert nx.number_weakly_connected_components(strong) == 2  # what the threshold alone drew
    assert nx.is_strongly_connected(nx.DiGraph(g))  # the walk's reach, as the full graph has it
    # Nothing to add when the threshold hides no way, and nothing invented between halves never joined.
    assert not any(d["faint"] for *_, d in transition_graph(two_halves_model(), policy, desired=[1],
                                                             threshold=0.0).edges(data=True))  # fmt: skip
    apart = transition_graph(two_halves_model(joined=False), policy, desired=[1], threshold=0.02)
    assert not any(d["faint"] for *_, d in apart.edges(data=True))
    assert nx.number_weakly_connected_components(nx.DiGraph(apart)) == 2


def test_the_picture_draws_the_kept_edges_dotted_and_says_so(tmp_path: Path, monkeypatch) -> None:
    from matplotlib.patches import FancyArrowPatch

    from swarmkit.plots import _common
    from swarmkit.plots.inspection import plot_transition_graph

    seen = []
    real = _common.save
    monkeypatch.setattr(_common, "save", lambda fig, out: (seen.append(fig), real(fig, out))[1])
    files = {"model2": tmp_path / "m.json", "policy": tmp_path / "p.yaml", "desired": tmp_path / "d.json"}
    two_halves_model().save(files["model2"])
    write_policy(files["policy"], Policy("A", np.full((8, 1), 0.6)))
    files["desired"].write_text(json.dumps({"case": "A", "desired": [1, 5]}))
    insp = inspect_files(
        "A", policy_path=files["policy"], model2_path=files["model2"], desired_path=files["desired"]
    )
    assert [c.outcome for c in insp.conditions] == [True, True, True]  # P 1 holds: the halves are joined
    plot_transition_graph(insp, out=tmp_path / "g")
    ax, side = seen[0].axes
    arrows = [p for p in ax.patches if isinstance(p, FancyArrowPatch)]
    dotted = [p for p in arrows if p.get_linestyle() in (":", "dotted")]
    assert len(dotted) == 2 and len(arrows) == insp.graph.number_of_edges() - sum(
        u == v for u, v in insp.graph.edges()
    )
    labels = [t.get_text() for t in side.get_legend().get_texts()]
    assert any(lab.startswith("dotted: p ≤ 0.02") and lab.endswith("(2)") for lab in labels)


# ---------------------------------------------------------------------- the command, on a hand-built case A
def table2a_files(tmp_path: Path, *, blind: list[int] | None = None) -> dict[str, Path]:
    """Model 2, policy and desired file of Table 2A's situation (s1..s4 static, s0 misses s3..s5)."""
    files = {
        "model2": tmp_path / "model2.json",
        "policy": tmp_path / "policy.yaml",
        "desired": tmp_path / "des.json",
    }
    table2a.model().save(files["model2"])
    meta = {"blind_spots": blind} if blind is not None else {}
    write_policy(files["policy"], Policy("A", table2a.POLICY, meta))
    files["desired"].write_text(json.dumps({"case": "A", "desired": [1, 2, 3, 4, 5]}))
    return files


def test_inspect_reads_static_counterexamples_and_blind_spots(tmp_path: Path) -> None:
    f = table2a_files(tmp_path, blind=[6])
    insp = inspect_files("A", policy_path=f["policy"], model2_path=f["model2"], desired_path=f["desired"])
    assert insp.static == [1, 2, 3, 4]
    assert insp.unobserved == [6, 7]
    assert insp.blind_spots == [6]
    p1 = next(c for c in insp.conditions if c.name == "P 1")
    assert (p1.outcome, p1.pairs) == (False, {0: [3, 4, 5]})
    assert insp.graph.nodes[6]["blind_spot"] and insp.graph.nodes[3]["static"]
    # The verification JSON, when given, is the source of record (and may add blind spots).
    vjson = tmp_path / "verification.json"
    argv = ["verify", "--model2", str(f["model2"]), "--policy", str(f["policy"]), "--desired",
            str(f["desired"]), "--out-md", str(tmp_path / "v.md"), "--out-json", str(vjson)]  # fmt: skip
    assert main(argv) == 0
    doc = json.loads(vjson.read_text())
    doc["blind_spots"] = [7]
    vjson.write_text(json.dumps(doc))
    insp2 = inspect_files(
        "A",
        policy_path=f["policy"],
        model2_path=f["model2"],
        desired_path=f["desired"],
        verification_path=vjson,
    )
    assert insp2.blind_spots == [6, 7]
    assert [(c.name, c.outcome, c.pairs) for c in insp2.conditions] == [
        (c.name, c.outcome, c.pairs) for c in insp.conditions
    ]


def test_cli_writes_every_picture_and_the_dot_file(tmp_path: Path, capsys) -> None:
    f = table2a_files(tmp_path)
    out = tmp_path / "inspect"
    argv = ["inspect", "A", "--policy", str(f["policy"]), "--model2", str(f["model2"]), "--desired",
            str(f["desired"]), "--baseline-policy", str(f["policy"]), "--out", str(out)]  # fmt: skip
    assert main(argv) == 0
    names = {p.name for p in out.iterdir()}
    for stem in ("policy_heatmap", "transition_graph", "counterexamples", "pagerank_change"):
        assert {f"{stem}.png", f"{stem}.pdf"} <= names
        assert (out / f"{stem}.png").stat().st_size > 10_000
    assert "transition_graph.dot" in names
    assert not [n for n in names if n.startswith(".")]  # no temporary files left
    assert str(out / "transition_graph.dot") in capsys.readouterr().out


def run_cli(argv: list[str]) -> int:
    try:
        return main(argv)
    except SystemExit as exc:
        return int(exc.code)


@pytest.mark.parametrize(
    ("edit", "needle"),
    [
        (lambda f, t: {**f, "policy": t / "nope.yaml"}, "nope.yaml"),
        (lambda f, t: {**f, "model2": t / "nope.json"}, "nope.json"),
        (lambda f, t: {**f, "desired": t / "nope.json"}, "nope.json"),
        (lambda f, t: {**f, "case": "B1"}, "case"),  # every file is for case A
        (lambda f, t: {**f, "case": "Z"}, "Z"),
        (lambda f, t: {**f, "verification": _write(t / "v.json", {"case": "C", "conditions": []})}, "case"),
        (lambda f, t: {**f, "verification": _write(t / "v.json", "not json {")}, "v.json"),
        (lambda f, t: {**f, "baseline": _write(t / "b.yaml", "format: other")}, "b.yaml"),
        (lambda f, t: {**f, "desired": _write(t / "d.json", {"case": "B1", "desired": [1]})}, "d.json"),
        (lambda f, t: {**f, "threshold": "2"}, "threshold"),
        (lambda f, t: {**f, "threshold": "x"}, "threshold"),  # usage error
    ],
)
def test_cli_errors_are_one_line_with_status_2(tmp_path: Path, capsys, edit, needle: str) -> None:
    f = {k: str(v) for k, v in table2a_files(tmp_path).items()}
    f = {"case": "A", **f}
    f = {k: str(v) for k, v in edit(f, tmp_path).items()}
    out = tmp_path / "out"
    argv = ["inspect", f["case"], "--policy", f["policy"], "--model2", f["model2"], "--desired", f["desired"],
            "--out", str(out)]  # fmt: skip
    for key, opt in (
        ("verification", "--verification"),
        ("baseline", "--baseline-policy"),
        ("threshold", "--threshold"),
    ):
        if key in f:
            argv += [opt, f[key]]
    assert run_cli(argv) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1, err
    assert needle in err
    assert not out.exists() or not list(out.iterdir())


def _write(path: Path, content: object) -> Path:
    path.write_text(content if isinstance(content, str) else json.dumps(content))
    return path


def test_step_settings_match_the_library() -> None:
    from swarmkit.plots.inspection import LAYOUTS
    from swarmkit.steps import inspect as step

    assert step.Settings().threshold == THRESHOLD
    assert step.LAYOUTS == LAYOUTS


def test_summary_page_shows_the_pictures_with_captions_and_links(tmp_path: Path) -> None:
    from swarmkit.plots.summary import render_index

    case = tmp_path / "results" / "A"
    (case / "inspect").mkdir(parents=True)
    (case / "figures").mkdir()
    for name in ("policy_heatmap", "transition_graph", "counterexamples"):
        for ext in ("png", "pdf"):
            (case / "inspect" / f"{name}.{ext}").write_bytes(b"x")
    (case / "inspect" / "transition_graph.dot").write_text("digraph {}")
    (case / "figures" / "fig10_pagerank_change.png").write_bytes(b"x")
    text = render_index(tmp_path / "results", tmp_path / "results" / "index.md")
    assert "### Reading the policy (`swarmkit inspect`)" in text
    assert "![Transition graph of G under the policy](A/inspect/transition_graph.png)" in text
    assert "[DOT (Graphviz)](A/inspect/transition_graph.dot)" in text
    assert "[Fig. 10](A/figures/fig10_pagerank_change.png)" in text
    assert "area ∝ PageRank" in text  # the caption says how to read it
    # The inspect pictures are not mistaken for paper figures.
    assert text.count("inspect/policy_heatmap.png") == 3  # the picture, its file link and the link text


def test_baseline_change_is_fig10s_delta_for_the_random_policy(tmp_path: Path) -> None:
    from swarmkit.model2.estimator import mean_random_policy
    from swarmkit.policy import read_policy
    from swarmkit.verify.propositions import pagerank_analysis

    f = table2a_files(tmp_path)
    base = tmp_path / "random.yaml"
    write_policy(base, Policy("A", mean_random_policy(8, 1)))
    insp = inspect_files(
        "A", policy_path=f["policy"], model2_path=f["model2"], desired_path=f["desired"], baseline_path=base
    )
    model = TransitionModel.load(f["model2"])
    fig10 = pagerank_analysis(model, None, read_policy(f["policy"]), [1, 2, 3, 4, 5])
    np.testing.assert_allclose(insp.pagerank - insp.pagerank_baseline, fig10.delta, atol=1e-12)
