"""The sim-to-sim table: benchmark files of both engines -> one row per (engine, series), and its plot."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from swarmkit.errors import SwarmkitError
from swarmkit.evaluate.benchmark import write_benchmark
from swarmkit.evaluate.sim2sim import SIM2SIM_COLUMNS, reference_policies, sim2sim_table
from swarmkit.steps.sim2sim import combine_sim2sim, write_sim2sim


def _bench(path, series: str, finals, engine: str | None):
    rows = []
    for run, f in enumerate(finals):
        for t in (0.5, 1.0):
            rows.append(
                {
                    "series": series,
                    "policy": 0,
                    "run": run,
                    "n_robots": 5,
                    "time": t,
                    "fitness": f if t == 1.0 else 0.0,
                }
            )
    config = {"engine": engine} if engine else {}
    write_benchmark(path, pd.DataFrame(rows), config=config)
    return path


def test_table_ranks_and_tests(tmp_path) -> None:
    rng = np.random.default_rng(0)
    files = [
        _bench(tmp_path / "pr.parquet", "PR-based", 2.0 + 0.1 * rng.standard_normal(30), None),
        _bench(tmp_path / "random.parquet", "Random", 1.0 + 0.1 * rng.standard_normal(30), None),
        _bench(tmp_path / "pm_pr.parquet", "PR-based", 1.5 + 0.1 * rng.standard_normal(30), "pymunk"),
        _bench(tmp_path / "pm_random.parquet", "Random", 1.6 + 0.1 * rng.standard_normal(30), "pymunk"),
    ]
    table = sim2sim_table("A", files)
    assert list(table.columns) == list(SIM2SIM_COLUMNS)
    row = table.set_index(["engine", "series"])
    assert row.loc[("numba", "PR-based"), "rank"] == 1 and row.loc[("pymunk", "PR-based"), "rank"] == 2
    assert not row.loc[("pymunk", "PR-based"), "rank_same_in_other_engine"]
    assert row.loc[("numba", "PR-based"), "vs_random_welch_p"] < 1e-10
    assert row.loc[("numba", "PR-based"), "n_runs"] == 30
    assert row.loc[("pymunk", "PR-based"), "vs_numba_diff"] == pytest.approx(
        row.loc[("pymunk", "PR-based"), "mean"] - row.loc[("numba", "PR-based"), "mean"]
    )
    assert np.isnan(row.loc[("numba", "Random"), "vs_random_welch_p"])
    out = write_sim2sim(tmp_path / "A.csv", table)
    both = combine_sim2sim([out, out])
    assert len(both) == 2 * len(table)
    with pytest.raises(SwarmkitError, match="also in another file"):
        sim2sim_table("A", files + [files[0]])


def test_sim2sim_figure_draws_each_engines_runs(tmp_path, monkeypatch) -> None:
    """One box per engine at its data's median, every run a dot, both files written."""
    from swarmkit.plots import _common
    from swarmkit.plots.sim2sim import plot_sim2sim_box

    drawn = {}
    save = _common.save
    monkeypatch.setattr(_common, "save", lambda fig, out: drawn.setdefault("fig", fig) and save(fig, out))
    files = [
        _bench(tmp_path / "a.parquet", "Random", [1.0, 1.2, 1.1], None),
        _bench(tmp_path / "b.parquet", "Random", [1.3, 1.5, 1.4, 1.6], "pymunk"),
    ]
    paths = plot_sim2sim_box(files, case="B1", out=tmp_path / "fig")
    assert [p.suffix for p in paths] == [".png", ".pdf"] and all(p.is_file() for p in paths)
    ax = drawn["fig"].axes[0]
    medians = sorted(
        line.get_ydata()[0]
        for line in ax.lines
        if line.get_color() == "black" and line.get_linewidth() == 2.0
    )
    assert medians == pytest.approx([1.1, 1.45])
    dots = sorted(len(c.get_offsets()) for c in ax.collections)
    assert dots == [3, 4]
    assert [t.get_text() for t in ax.get_xticklabels()] == ["Random"]


@pytest.mark.parametrize("name", ["A", "B1", "B2", "C"])
def test_reference_policies_are_valid(name: str) -> None:
    from swarmkit.cases import get_case
    from swarmkit.sim.engine import validate_policy_for_engine

    case = get_case(name)
    policies = reference_policies(case)
    assert len(policies) == 3
    for key, policy in policies.items():
        validate_policy_for_engine(case, policy, key)
