"""Tests of swarmkit.plots and the ``swarmkit figure`` command on synthetic tables of the contracted shape.

The tables are made here with a seeded generator (the real ones come from other steps of the pipeline);
each figure must write a non-empty, valid PNG and PDF, name the file and the column when a column is
missing, and give the same bytes for the same data.
"""

from __future__ import annotations

import hashlib
import warnings
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from matplotlib.colors import to_hex
from matplotlib.figure import Figure

from swarmkit import cli
from swarmkit.errors import SwarmkitError
from swarmkit.plots import FIGURES, _common, summary
from swarmkit.plots import model1 as m1

# --- synthetic tables, exactly the contracted columns ---


def learning_curve(rng: np.random.Generator, sets=("VS1", "VS2", "VS3"), n=60) -> pd.DataFrame:
    rows = []
    for k, s in enumerate(sets):
        for r in range(n):
            mean = 0.9 * (1 - np.exp(-r / (8 + 4 * k))) + rng.normal(0, 0.01)
            rows.append((r, s, mean, 0.1 + 0.2 * np.exp(-r / 20), 100, k))
    return pd.DataFrame(rows, columns=["runs_seen", "set", "mean", "std", "n_runs", "n_constant_excluded"])


def prediction(rng: np.random.Generator, runs=(7,)) -> pd.DataFrame:
    t = np.arange(1, 401) * 0.5
    parts = []
    for run in runs:
        true = 1 + 2 * (1 - np.exp(-t / 60)) + rng.normal(0, 0.1, t.size)
        parts.append(
            pd.DataFrame(
                {"time": t, "true": true, "predicted": true + rng.normal(0, 0.2, t.size), "run_id": run}
            )
        )
    return pd.concat(parts, ignore_index=True)


def convergence(rng: np.random.Generator, actions=(-1, 0), n_states=8, n_runs=50) -> pd.DataFrame:
    parts = []
    runs = np.arange(1, n_runs + 1)
    for a in actions:
        for i in range(n_states):
            for j in range(n_states):
                if rng.random() < 0.5:
                    continue
                d = rng.normal(0, 0.5) / np.sqrt(runs)
                d[-1] = 0.0
                parts.append(
                    pd.DataFrame({"runs_seen": runs, "action": a, "from_state": i, "to_state": j, "diff": d})
                )
    return pd.concat(parts, ignore_index=True)


def benchmark_box(
    rng: np.random.Generator, series=("Random", "PR-based", "Simulation-based")
) -> pd.DataFrame:
    loc = {"Random": 1.5, "PR-based": 3.0, "Simulation-based": 3.1}
    return pd.concat(
        [pd.DataFrame({"series": s, "fitness": rng.normal(loc.get(s, 2.0), 0.4, 100)}) for s in series],
        ignore_index=True,
    )


def benchmark_curves(
    rng: np.random.Generator, series=("PR-based", "Simulation-based"), n_runs=20
) -> pd.DataFrame:
    t = np.arange(1, 401) * 0.5
    parts = []
    for k, s in enumerate(series):
        for r in range(n_runs):
            f = 1 + (2 + 0.2 * k) * (1 - np.exp(-t / 50)) + rng.normal(0, 0.2, t.size)
            parts.append(pd.DataFrame({"series": s, "run": r, "time": t.astype(np.float32), "fitness": f}))
    return pd.concat(parts, ignore_index=True)


def pagerank_original(rng: np.random.Generator, n=8) -> pd.DataFrame:
    h = rng.random(n)
    e = rng.random(n)
    return pd.DataFrame(
        {
            "state": np.arange(n),
            "label": [f"s{i}" for i in range(n)],
            "pagerank_H": h / h.sum(),
            "pagerank_E": e / e.sum(),
        }
    )


def pagerank_change(rng: np.random.Generator, n=8, scale=0.05) -> pd.DataFrame:
    desired = np.arange(n) < n // 2
    delta = np.where(desired, 1, -1) * rng.random(n) * scale
    return pd.DataFrame(
        {"state": np.arange(n), "label": [f"s{i}" for i in range(n)], "delta": delta, "desired": desired}
    )


def evolution(rng: np.random.Generator, n_gen=100, seeds=3) -> pd.DataFrame:
    parts = []
    g = np.arange(1, n_gen + 1)
    for v, rate in (("standard", 30.0), ("model-based", 8.0)):
        for s in range(seeds):
            mean = 1 + 2 * (1 - np.exp(-g / rate)) + rng.normal(0, 0.05, g.size)
            parts.append(
                pd.DataFrame(
                    {
                        "variant": v,
                        "seed": s,
                        "generation": g,
                        "mean": mean,
                        "max": mean + 1,
                        "min": mean - 1,
                        "std": 0.3,
                    }
                )
            )
    return pd.concat(parts, ignore_index=True)


def online(rng: np.random.Generator, n_runs=10) -> pd.DataFrame:
    t = np.arange(1, 401) * 0.5
    parts = []
    for v, top in (("local", 2.0), ("shared", 2.6)):
        for r in range(n_runs):
            f = 1 + top * (1 - np.exp(-t / 80)) + rng.normal(0, 0.2, t.size)
            parts.append(pd.DataFrame({"variant": v, "run": r, "time": t, "fitness": f}))
    return pd.concat(parts, ignore_index=True)


SYNTHETIC = {
    "learning-curve": learning_curve,
    "prediction": prediction,
    "model-convergence": convergence,
    "benchmark-box": benchmark_box,
    "benchmark-curves": benchmark_curves,
    "pagerank-original": pagerank_original,
    "pagerank-change": pagerank_change,
    "evolution": evolution,
    "online": online,
}


#: One required column per figure, dropped to provoke the error (the last one of each contract).
REQUIRED = {
    "learning-curve": "n_constant_excluded",
    "prediction": "predicted",
    "model-convergence": "diff",
    "benchmark-box": "fitness",
    "benchmark-curves": "fitness",
    "pagerank-original": "pagerank_E",
    "pagerank-change": "desired",
    "evolution": "mean",
    "online": "fitness",
}


def _valid_outputs(paths: list[Path], out: Path) -> None:
    png, pdf = out.with_suffix(".png"), out.with_suffix(".pdf")
    assert paths == [png, pdf]
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert pdf.read_bytes()[:5] == b"%PDF-"
    assert png.stat().st_size > 10_000 and pdf.stat().st_size > 5_000
    leftovers = [p.name for p in out.parent.iterdir() if p.name.startswith(".")]
    assert leftovers == [], f"temporary files left behind: {leftovers}"


# --- every figure writes a PNG and a PDF ---


def test_registry_covers_every_figure():
    assert set(FIGURES) == set(SYNTHETIC)
    assert sorted(f.paper_figure for f in FIGURES.values()) == list(range(4, 13))


@pytest.mark.parametrize("name", sorted(SYNTHETIC))
def test_figure_writes_png_and_pdf(name, tmp_path):
    df = SYNTHETIC[name](np.random.default_rng(1))
    out = tmp_path / "figs" / name  # folder does not exist yet
    paths = FIGURES[name].function(df, case="B1", out=out)
    _valid_outputs(paths, out)


@pytest.mark.parametrize("name", sorted(SYNTHETIC))
def test_missing_column_names_file_and_column(name, tmp_path):
    df = SYNTHETIC[name](np.random.default_rng(2))
    dropped = REQUIRED[name]
    path = tmp_path / f"{name}.csv"
    df.drop(columns=[dropped]).to_csv(path, index=False)
    with pytest.raises(SwarmkitError) as err:
        FIGURES[name].function(path, case="A", out=tmp_path / "x")
    msg = str(err.value)
    assert str(path) in msg and repr(dropped) in msg
    assert not (tmp_path / "x.png").exists()


def test_same_data_same_bytes(tmp_path):
    df = benchmark_box(np.random.default_rng(3))
    first = FIGURES["benchmark-box"].function(df, case="A", out=tmp_path / "a")
    second = FIGURES["benchmark-box"].function(df, case="A", out=tmp_path / "b")
    digest = [hashlib.sha256(p.read_bytes()).hexdigest() for p in (*first, *second)]
    assert digest[0] == digest[2] and digest[1] == digest[3]


def test_reads_csv_and_parquet_alike(tmp_path):
    df = online(np.random.default_rng(4), n_runs=3)
    df.to_csv(tmp_path / "o.csv", index=False)
    df.to_parquet(tmp_path / "o.parquet")
    a = FIGURES["online"].function(tmp_path / "o.csv", case="A", out=tmp_path / "from_csv")
    b = FIGURES["online"].function(str(tmp_path / "o.parquet"), case="A", out=tmp_path / "from_pq")
    assert a[0].read_bytes() == b[0].read_bytes()


def test_unknown_extension_and_missing_file(tmp_path):
    (tmp_path / "t.xlsx").write_text("x")
    with pytest.raises(SwarmkitError, match=r"t\.xlsx.*expected \.csv or \.parquet"):
        _common.read_table(tmp_path / "t.xlsx")
    with pytest.raises(SwarmkitError, match=r"nope\.csv: no such file"):
        _common.read_table(tmp_path / "nope.csv")


def test_non_numeric_and_empty_tables(tmp_path):
    df = benchmark_box(np.random.default_rng(5))
    df["fitness"] = df["fitness"].astype(object)
    df.loc[3, "fitness"] = "high"
    with pytest.raises(SwarmkitError, match=r"'fitness' holds non-numeric value 'high'"):
        FIGURES["benchmark-box"].function(df, case="A", out=tmp_path / "x")
    with pytest.raises(SwarmkitError, match="has no rows"):
        FIGURES["benchmark-box"].function(df.iloc[:0], case="A", out=tmp_path / "x")


def test_unknown_variant_is_rejected(tmp_path):
    df = evolution(np.random.default_rng(6), n_gen=5, seeds=1)
    df.loc[0, "variant"] = "hybrid"
    with pytest.raises(
        SwarmkitError, match=r"'variant' holds 'hybrid'; expected one of 'standard', 'model-based'"
    ):
        FIGURES["evolution"].function(df, case="A", out=tmp_path / "x")


# --- figure-specific behaviour: inspect the drawn artists ---


def _capture(monkeypatch) -> list[Figure]:
    """Record the figures handed to save(), so tests can look at what was drawn."""
    seen: list[Figure] = []
    real = _common.save

    def spy(fig, out):
        seen.append(fig)
        return real(fig, out)

    monkeypatch.setattr(_common, "save", spy)
    return seen


def _legend(fig: Figure) -> list[str]:
    legend = fig.axes[0].get_legend() or fig.legends[0]
    return [t.get_text() for t in legend.get_texts()]


def test_learning_curve_several_tables_and_cross_case_lines(tmp_path, monkeypatch):
    seen = _capture(monkeypatch)
    rng = np.random.default_rng(7)
    own = learning_curve(rng)
    other = learning_curve(rng, sets=("VS1 (B2 model)",))
    m1.plot_learning_curve([own, other], case="B1", out=tmp_path / "lc")
    ax = seen[0].axes[0]
    assert seen[0].get_suptitle().startswith("Case B1 — ")
    assert ax.get_xlabel() == "Training runs seen" and ax.get_ylabel() == "Correlation (Pearson)"
    labels = _legend(seen[0])
    assert labels[0] == "VS1 (n = 100)" and labels[1] == "VS2 (n = 100; 1 constant excluded)"
    lines = {line.get_label(): line for line in ax.get_lines() if not line.get_label().startswith("_")}
    vs1, cross = lines["VS1 (n = 100)"], lines["VS1 (B2 model) (n = 100)"]
    assert (
        vs1.get_color() == cross.get_color() and vs1.get_linestyle() == "-" and cross.get_linestyle() == "--"
    )
    both = pd.concat([own, other])
    low = min(-0.1, float((both["mean"] - both["std"]).min()) - 0.05)  # the band is never cut off
    assert ax.get_ylim() == pytest.approx((low, 1.05))
    # Correlations that stay above 0: the paper's (−0.1, 1.05).
    high = own.assign(mean=0.8, std=0.1)
    m1.plot_learning_curve(high, case="A", out=tmp_path / "lc2")
    assert seen[1].axes[0].get_ylim() == pytest.approx((-0.1, 1.05))


def _drawn(fig: Figure):
    """The figure laid out and drawn (Agg), for the extents of what is on it [px]."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    canvas = FigureCanvasAgg(fig)
    canvas.draw()
    return canvas.get_renderer()


def test_learning_curve_legend_is_below_the_axes_in_two_columns(tmp_path, monkeypatch):
    """Fig. 4's legend covers no line (it used to sit on VS1's), and a cross-case one is not half the width:
    this case's network in the left column, the other case's in the right, inside the figure."""
    seen = _capture(monkeypatch)
    rng = np.random.default_rng(3)
    own = learning_curve(rng, sets=("VS1", "VS2", "VS3", "VS4, pymunk"))
    other = learning_curve(rng, sets=("VS1 (B2 model)", "VS2 (B2 model)", "VS3 (B2 model)"))
    m1.plot_learning_curve([own, other], case="B1", out=tmp_path / "lc")
    fig = seen[0]
    ax = fig.axes[0]
    assert ax.get_legend() is None and len(fig.legends) == 1
    renderer = _drawn(fig)
    leg, box = fig.legends[0].get_window_extent(renderer), ax.get_window_extent(renderer)
    assert leg.y1 <= box.y0  # under the axes (and their tick labels' row)
    assert leg.x0 >= 0 and leg.x1 <= fig.bbox.width  # not cut off
    texts = fig.legends[0].get_texts()
    left = [t.get_text() for t in texts if t.get_window_extent(renderer).x0 < fig.bbox.width / 2]
    right = [t.get_text() for t in texts if t.get_window_extent(renderer).x0 >= fig.bbox.width / 2]
    assert [t.split(" (")[0] for t in left if t] == ["VS1", "VS2", "VS3", "VS4, pymunk"]
    assert [t.split(" (")[0] for t in right if t] == ["VS1", "VS2", "VS3"] and all(
        "B2 model" in t for t in right if t
    )


def test_learning_curve_duplicate_rows_rejected(tmp_path):
    df = learning_curve(np.random.default_rng(8), sets=("VS1",))
    with pytest.raises(SwarmkitError, match=r"set 'VS1' has more than one row for runs_seen=0"):
        m1.plot_learning_curve([df, df], case="A", out=tmp_path / "lc")


def test_prediction_chooses_run(tmp_path, monkeypatch):
    seen = _capture(monkeypatch)
    df = prediction(np.random.default_rng(9), runs=(3, 5))
    with pytest.raises(SwarmkitError, match=r"holds 2 runs \(3, 5\); choose one with run_id"):
        m1.plot_prediction(df, case="A", out=tmp_path / "p")
    with pytest.raises(SwarmkitError, match="no rows with run_id=4"):
        m1.plot_prediction(df, case="A", out=tmp_path / "p", run_id=4)
    m1.plot_prediction(df, case="A", out=tmp_path / "p", run_id=5)
    ax = seen[0].axes[0]
    d = df[df["run_id"] == 5]
    real = ax.get_lines()[0]
    assert np.array_equal(real.get_ydata(), d["true"].to_numpy())
    assert ax.get_lines()[1].get_linestyle() == "--"
    r = np.corrcoef(d["true"], d["predicted"])[0, 1]
    assert _legend(seen[0])[-1] == f"Pearson r = {r:.3f}"
    assert seen[0].get_suptitle().startswith("Case A — ") and "(run 5)" in seen[0].get_suptitle()


def test_model_convergence_one_line_per_entry(tmp_path, monkeypatch):
    seen = _capture(monkeypatch)
    df = convergence(np.random.default_rng(10), actions=(-1, 0, 1))
    df = df.sample(frac=1.0, random_state=0)  # order must not matter
    FIGURES["model-convergence"].function(df, case="B1", out=tmp_path / "m")
    axes = [ax for ax in seen[0].axes if ax.get_visible()]
    assert len(axes) == 3  # one panel per model: E, action 0, action 1
    per_action = df.groupby("action")[["from_state", "to_state"]].apply(lambda g: len(g.drop_duplicates()))
    for ax, action in zip(axes, (-1, 0, 1), strict=True):
        segs = ax.collections[0].get_segments()
        assert len(segs) == per_action[action]
        assert all(np.all(np.diff(s[:, 0]) > 0) for s in segs)  # each line sorted by runs_seen
        assert ax.get_ylim() == (-1.0, 1.0)
        assert ax.get_title().endswith(f"({per_action[action]} entries)")
    assert axes[0].get_title().startswith("Environment (E)")
    assert axes[1].get_title().startswith("Action 0: turn -1.0 rad/s")  # B1's action label
    n = df.groupby(["action", "from_state", "to_state"]).ngroups
    assert seen[0].get_suptitle() == f"Case B1 — Model 2: convergence of {n} transition probabilities"


def test_benchmark_box_order_and_counts(tmp_path, monkeypatch):
    seen = _capture(monkeypatch)
    df = benchmark_box(np.random.default_rng(11), series=("Simulation-based", "Random"))  # PR-based absent
    df = pd.concat([df, pd.DataFrame({"series": "Random", "fitness": [1.0, 1.1]})], ignore_index=True)
    FIGURES["benchmark-box"].function(df, case="C", out=tmp_path / "b")
    ticks = [t.get_text() for t in seen[0].axes[0].get_xticklabels()]
    assert ticks == ["Random\n(n = 102)", "Simulation-based\n(n = 100)"]


def test_benchmark_curves_mean_and_std(tmp_path, monkeypatch):
    seen = _capture(monkeypatch)
    df = benchmark_curves(np.random.default_rng(12), series=("PR-based",), n_runs=5)
    FIGURES["benchmark-curves"].function(df, case="A", out=tmp_path / "c")
    ax = seen[0].axes[0]
    line = ax.get_lines()[0]
    expect = df.groupby("time")["fitness"].mean().to_numpy()
    assert np.allclose(line.get_ydata(), expect)
    assert _legend(seen[0]) == ["PR-based (5 runs)"]
    band = ax.collections[0].get_paths()[0].vertices[:, 1]
    std = df.groupby("time")["fitness"].std(ddof=0).to_numpy()
    assert band.max() == pytest.approx((expect + std).max())


def test_pagerank_change_scaling_and_colours(tmp_path, monkeypatch):
    seen = _capture(monkeypatch)
    df = pagerank_change(np.random.default_rng(13), n=30, scale=0.005)
    FIGURES["pagerank-change"].function(df, case="C", out=tmp_path / "small")
    ax = seen[0].axes[0]
    assert ax.get_ylabel() == "Δ PageRank (×1000)"
    heights = np.array([p.get_height() for p in ax.patches])
    assert np.allclose(np.sort(heights), np.sort(df["delta"].to_numpy() * 1000))
    assert _legend(seen[0]) == ["Desired", "Transitional"]
    # 30 states: ticks thinned to every second id.
    assert [t.get_text() for t in ax.get_xticklabels()] == [str(i) for i in range(0, 30, 2)]

    df = pagerank_change(np.random.default_rng(13), n=8, scale=0.05)
    df["desired"] = df["desired"].map({True: "True", False: "False"})  # as a CSV round trip may give
    FIGURES["pagerank-change"].function(df, case="A", out=tmp_path / "large")
    ax = seen[1].axes[0]
    assert ax.get_ylabel() == "Δ PageRank"
    desired, transitional = ax.containers
    assert len(desired) == int((df["desired"] == "True").sum()) == 4 and len(transitional) == 4
    assert to_hex(desired[0].get_facecolor()) == _common.OKABE_ITO["green"].lower()
    assert to_hex(transitional[0].get_facecolor()) == _common.OKABE_ITO["blue"].lower()


def test_pagerank_original_labels_small_state_spaces(tmp_path, monkeypatch):
    seen = _capture(monkeypatch)
    FIGURES["pagerank-original"].function(
        pagerank_original(np.random.default_rng(14)), case="A", out=tmp_path / "o"
    )
    ax = seen[0].axes[0]
    assert [t.get_text() for t in ax.get_xticklabels()][:2] == ["0: s0", "1: s1"]
    assert _legend(seen[0]) == ["H only", "E only"]


def test_evolution_lines_and_log_axis(tmp_path, monkeypatch):
    seen = _capture(monkeypatch)
    df = evolution(np.random.default_rng(15), n_gen=50, seeds=4)
    FIGURES["evolution"].function(df, case="B2", out=tmp_path / "e")
    ax = seen[0].axes[0]
    assert ax.get_xscale() == "log"
    assert sum(len(c.get_segments()) for c in ax.collections) == 8
    assert _legend(seen[0]) == ["Model-based (4 runs)", "Standard (4 runs)"]


@pytest.mark.parametrize(
    ("n_gen", "labels"),
    [(2, ["1", "2"]), (6, ["1", "2", "3", "4", "5", "6"]), (150, ["1", "2", "5", "10", "20", "50", "100"])],
)
def test_evolution_axis_is_labelled_in_plain_generations(tmp_path, monkeypatch, n_gen, labels):
    """Fig. 11's log axis reads 1, 2, 5, 10... (it read "10⁰, 2×10⁰" at tiny scale); no minor labels."""
    seen = _capture(monkeypatch)
    FIGURES["evolution"].function(
        evolution(np.random.default_rng(2), n_gen=n_gen, seeds=1), case="A", out=tmp_path / "e"
    )
    fig = seen[0]
    _drawn(fig)
    ax = fig.axes[0]
    lo, hi = ax.get_xlim()
    shown = [t.get_text() for t in ax.get_xticklabels() if lo <= t.get_position()[0] <= hi]
    assert shown == labels
    assert not [t.get_text() for t in ax.get_xticklabels(minor=True) if t.get_text()]


def test_online_mean_per_variant(tmp_path, monkeypatch):
    seen = _capture(monkeypatch)
    df = online(np.random.default_rng(16), n_runs=4)
    FIGURES["online"].function(df, case="A", out=tmp_path / "on")
    ax = seen[0].axes[0]
    assert len(ax.collections[0].get_segments()) == 8  # every run a grey line
    means = {line.get_label().split(" (")[0]: line for line in ax.get_lines()}
    shared = df[df["variant"] == "shared"].groupby("time")["fitness"].mean().to_numpy()
    assert np.allclose(means["Shared model"].get_ydata(), shared)
    assert _legend(seen[0]) == ["Local model (4 runs)", "Shared model (4 runs)", "Individual runs"]


def test_online_local_line_stays_visible_on_the_shared_one(tmp_path, monkeypatch):
    """Fig. 12 with the two means equal (one run each, as the tiny config's): the local line lies on top,
    dashed and marked, narrower than the solid shared line, so both are seen; neither is moved."""
    seen = _capture(monkeypatch)
    one = online(np.random.default_rng(5), n_runs=1)
    local = one[one["variant"] == "local"]
    df = pd.concat([local, local.assign(variant="shared")], ignore_index=True)
    FIGURES["online"].function(df, case="A", out=tmp_path / "on")
    means = {line.get_label().split(" (")[0]: line for line in seen[0].axes[0].get_lines()}
    lo, sh = means["Local model"], means["Shared model"]
    assert np.array_equal(lo.get_ydata(), sh.get_ydata())  # drawn where the values are: no offset
    assert lo.get_zorder() > sh.get_zorder() and lo.get_linewidth() < sh.get_linewidth()
    assert lo.get_linestyle() == "--" and sh.get_linestyle() == "-" and lo.get_marker() == "o"


# --- the command ---


def test_cli_draws_learning_curve_from_two_files(tmp_path, capsys):
    rng = np.random.default_rng(17)
    a, b = tmp_path / "own.csv", tmp_path / "other.parquet"
    learning_curve(rng).to_csv(a, index=False)
    learning_curve(rng, sets=("VS1 (B2 model)",)).to_parquet(b)
    out = tmp_path / "results" / "B1" / "figures" / "fig4"
    assert cli.main(["figure", "learning-curve", "--case", "B1", "--out", str(out), str(a), str(b)]) == 0
    assert capsys.readouterr().out.split() == [str(out) + ".png", str(out) + ".pdf"]


def test_cli_errors_are_one_line(tmp_path, capsys):
    path = tmp_path / "box.csv"
    benchmark_box(np.random.default_rng(18)).drop(columns=["series"]).to_csv(path, index=False)
    assert cli.main(["figure", "benchmark-box", "--case", "A", "--out", str(tmp_path / "b"), str(path)]) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and str(path) in err and "'series'" in err
    assert (
        cli.main(
            ["figure", "online", "--case", "A", "--run-id", "3", "--out", str(tmp_path / "o"), str(path)]
        )
        == 2
    )
    assert "--run-id applies to the prediction figure only" in capsys.readouterr().err


def test_cli_box_and_curves_from_per_series_curve_files(tmp_path, capsys, monkeypatch):
    """The workflow passes the benchmark step's F_g(t) files, one per series, to both Figs. 7 and 8."""
    seen = _capture(monkeypatch)
    rng = np.random.default_rng(20)
    files = []
    for s in ("PR-based", "Random"):
        f = tmp_path / f"{s}.parquet"
        benchmark_curves(rng, series=(s,), n_runs=6).assign(policy=0).to_parquet(f)
        files.append(str(f))
    assert cli.main(["figure", "benchmark-box", "--case", "B2", "--out", str(tmp_path / "box"), *files]) == 0
    assert (
        cli.main(["figure", "benchmark-curves", "--case", "B2", "--out", str(tmp_path / "cur"), *files]) == 0
    )
    box = seen[0].axes[0]
    assert [t.get_text() for t in box.get_xticklabels()] == ["Random\n(n = 6)", "PR-based\n(n = 6)"]
    # The points of each box are the runs' last samples, F_g(T).
    pr = pd.read_parquet(files[0])
    final = pr[pr["time"] == pr["time"].max()].sort_values("run")["fitness"].to_numpy()
    assert np.allclose(np.sort(box.collections[1].get_offsets()[:, 1]), np.sort(final))
    assert _legend(seen[1]) == ["Random (6 runs)", "PR-based (6 runs)"]


def test_prediction_reads_model1_sample_columns(tmp_path, monkeypatch):
    seen = _capture(monkeypatch)
    df = prediction(np.random.default_rng(21)).rename(columns={"true": "F_true", "predicted": "F_pred"})
    m1.plot_prediction(df.assign(pearson=0.5), case="B1", out=tmp_path / "p")
    assert np.array_equal(seen[0].axes[0].get_lines()[1].get_ydata(), df["F_pred"].to_numpy())


def test_pagerank_change_no_information_states(tmp_path, monkeypatch):
    seen = _capture(monkeypatch)
    df = pagerank_change(np.random.default_rng(22), n=8)
    df["tag"] = np.where(df["desired"], "desired", "transitional")
    df.loc[7, ["tag", "desired"]] = ["no information", False]
    FIGURES["pagerank-change"].function(df, case="A", out=tmp_path / "pc")
    assert _legend(seen[0]) == ["Desired", "Transitional", "No information (unseen)"]
    assert [len(b) for b in seen[0].axes[0].containers] == [4, 3, 1]


# --- the summary page ---


def _tiny_png(path: Path) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    fig = Figure(figsize=(1, 1))
    fig.add_subplot().plot([0, 1])
    fig.savefig(path, format="png", dpi=20)


def test_summary_lists_found_and_missing(tmp_path):
    results = tmp_path / "results"
    _tiny_png(results / "B1" / "figures" / "fig4.png")
    (results / "B1" / "figures" / "fig4.pdf").write_bytes(b"%PDF-")
    _tiny_png(results / "B1" / "figures" / "pagerank_change.png")
    _tiny_png(results / "B1" / "figures" / "extra" / "trajectories.png")
    (results / "B1" / "verification.md").write_text(
        "# Table 2\n\n| P1 | True |\n\n```\n# not a heading\n```\n"
    )
    _tiny_png(results / "A" / "figures" / "fig12.png")
    _tiny_png(results / "C" / "figures" / "fig7.png")
    out = tmp_path / "results" / "index.md"
    assert summary.write_index(results, out) == out
    text = out.read_text()
    assert "## Case B1 — Aggregation, directional neighbour sensors" in text
    assert "![Fig. 4 — Correlation between predicted" in text
    assert "(B1/figures/fig4.png)" in text and "[PDF](B1/figures/fig4.pdf)" in text
    assert "(B1/figures/pagerank_change.png)" in text and "#### Fig. 10 — " in text
    assert "#### Trajectories" in text  # a PNG of no known figure is still shown
    assert (
        "#### Table 2" in text and "# not a heading" in text and "#### # not" not in text
    )  # demoted, fences kept
    b1 = text.split("## Case B1")[1].split("## Case")[0]
    assert "- Fig. 5 (prediction): no PNG under `B1/figures/`" in b1
    assert "- Fig. 12 (online)" in b1 and "Table 2" not in b1.split("### Missing")[1]
    c = text.split("## Case C")[1]
    assert "- Fig. 4 (learning-curve)" in c and "Fig. 12" not in c  # the paper has no Fig. 12 for C
    a = text.split("## Case A")[1].split("## Case")[0]
    assert "Fig. 12 — " in a and "- Table 2: `A/verification.md`" in a
    assert "**Not run yet**: Case B2 (no folder under `results/`)" in text
    # Fig. 4 comes before Fig. 10 in the B1 section.
    assert b1.index("fig4.png") < b1.index("pagerank_change.png") < b1.index("trajectories.png")


def test_summary_of_nothing(tmp_path):
    out = summary.write_index(tmp_path / "absent", tmp_path / "index.md")
    assert "No results yet" in out.read_text()


def test_summary_command_uses_write_index(tmp_path):
    _tiny_png(tmp_path / "results" / "C" / "figures" / "fig9_pagerank_original.png")
    out = tmp_path / "site" / "index.md"
    assert cli.main(["summary", "--results", str(tmp_path / "results"), "--out", str(out)]) == 0
    text = out.read_text()
    assert "(../results/C/figures/fig9_pagerank_original.png)" in text and "#### Fig. 9 — " in text


@pytest.mark.parametrize("name", sorted(SYNTHETIC))
def test_single_row_tables_draw_without_warnings(name, tmp_path):
    """A table with one sample (a tiny CI config) still gives a figure, with no singular-axis warning."""
    df = SYNTHETIC[name](np.random.default_rng(19)).head(1)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        paths = FIGURES[name].function(df, case="A", out=tmp_path / name)
    assert all(p.stat().st_size > 0 for p in paths)


def test_online_one_panel_per_method(tmp_path, monkeypatch):
    seen = _capture(monkeypatch)
    df = online(np.random.default_rng(18), n_runs=3)
    both = pd.concat([df.assign(method="nelder-mead"), df.assign(method="exact", fitness=df["fitness"] + 1)])
    FIGURES["online"].function(both, case="B1", out=tmp_path / "on")
    axes = seen[0].axes
    assert [ax.get_title() for ax in axes] == [
        "Exact optimiser (ours)",
        "10 Nelder–Mead iterations (the paper's)",
    ]
    exact_shared = both[(both["method"] == "exact") & (both["variant"] == "shared")]
    means = {line.get_label().split(" (")[0]: line for line in axes[0].get_lines()}
    assert np.allclose(means["Shared model"].get_ydata(), exact_shared.groupby("time")["fitness"].mean())
    assert axes[0].get_ylim() == axes[1].get_ylim()  # one F_g axis
    with pytest.raises(SwarmkitError, match="method"):
        FIGURES["online"].function(df.assign(method="gradient"), case="B1", out=tmp_path / "bad")


def test_fig7_report_caption_names_every_series_the_box_plot_draws():
    """The report's Fig. 7 caption left out the "PR-based (paper's method)" box; every series is named."""
    from swarmkit.plots.benchmark import SERIES_ORDER

    report = FIGURES["benchmark-box"].report
    assert [s for s in SERIES_ORDER if s.lower() not in report.lower()] == []
    assert '"PR-based (paper\'s method)"' in report
    assert "paper's method" in FIGURES["benchmark-box"].caption


def test_the_index_of_a_partial_run_is_rewritten_only_when_it_changes(tmp_path) -> None:
    """What every run that ends well calls (workflow/rules/figures.smk, onsuccess): the page of what the
    folder holds; an unchanged page keeps its file, so a full run's `summary` record stays."""
    results = tmp_path / "results"
    assert summary.refresh_index(results, results / "index.md") is False  # no results folder: nothing
    (results / "A" / "figures").mkdir(parents=True)
    (results / "A" / "figures" / "fig4_learning_curve.png").write_bytes(b"png")
    assert summary.refresh_index(results, results / "index.md") is True
    text = (results / "index.md").read_text()
    assert "A/figures/fig4_learning_curve.png" in text and "**Not run yet**: Case B1, Case B2, Case C" in text
    stamp = (results / "index.md").stat().st_mtime_ns
    assert summary.refresh_index(results, results / "index.md") is False
    assert (results / "index.md").stat().st_mtime_ns == stamp
    (results / "A" / "verification.md").write_text("# Table 2\n")
    assert summary.refresh_index(results, results / "index.md") is True
    assert "# Table 2" not in text and "Table 2" in (results / "index.md").read_text()
