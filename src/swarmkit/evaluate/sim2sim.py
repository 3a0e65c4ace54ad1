"""Sim-to-sim: the same policies under the two engines (numba: the original's physics; pymunk: rigid discs).

Two products:

- :func:`engine_comparison`: final F_g of fixed reference policies (:func:`reference_policies`) under both
  engines, with the same seeds (so the same spawns), summarised per policy with Welch's t and the
  Mann-Whitney U test (:mod:`swarmkit.evaluate.stats`): the table of ``docs/fidelity.md`` ("Engines").
- :func:`sim2sim_table`: from benchmark tables (``swarmkit benchmark``, one per series and engine), one row
  per (case, engine, series): n, mean, std, quartiles of F_g(T), the test against the Random series of the
  same engine, the series' rank by mean within its engine, and whether that rank is the same under the
  other engine (does the ranking survive the change of physics?).
"""

from __future__ import annotations

import json
import os
from collections.abc import Sequence

import numpy as np
import pandas as pd
import pyarrow.parquet as pq

from swarmkit.cases.base import CaseStudy
from swarmkit.errors import SwarmkitError
from swarmkit.evaluate.stats import mann_whitney, welch_t

#: Columns of the sim-to-sim table, in order.
SIM2SIM_COLUMNS = (
    "case",
    "engine",
    "series",
    "n_runs",
    "mean",
    "std",
    "median",
    "q25",
    "q75",
    "vs_random_diff",
    "vs_random_welch_t",
    "vs_random_welch_p",
    "vs_random_mwu_p",
    "rank",
    "rank_same_in_other_engine",
    "vs_numba_diff",
    "vs_numba_welch_p",
    "vs_numba_mwu_p",
)


def reference_policies(case: CaseStudy) -> dict[str, np.ndarray]:
    """Fixed policies of a case whose behaviour is easy to state, for comparing the engines.

    The controller declares its own (``Behaviour.reference_policies``: the paper's controllers in
    :mod:`swarmkit.controllers`), in terms of its states and actions. A controller that declares none: a
    bernoulli case gets all-0.5, always, and the action in state 0 alone (``only-in-state-0``); a categorical
    one uniform, and its first and its last action alone (``only-<label>``): swarmkit knows no meaning of its
    actions.
    """
    declared = case.controller.reference_policies if case.controller is not None else {}
    if declared:
        return {name: np.asarray(make(case), dtype=np.float64) for name, make in declared.items()}
    shape = case.policy_shape
    if case.policy_kind == "bernoulli":
        alone = np.zeros(shape)
        alone[0, 0] = 1.0
        return {"all-0.5": np.full(shape, 0.5), "always": np.ones(shape), "only-in-state-0": alone}
    out = {"uniform": np.full(shape, 1.0 / shape[1])}
    for a in dict.fromkeys((0, shape[1] - 1)):
        only = np.zeros(shape)
        only[:, a] = 1.0
        out[f"only-{case.action_labels[a]}"] = only
    return out


def compare_samples(a: Sequence[float], b: Sequence[float]) -> dict[str, float]:
    """Mean, std (ddof 1) and n of both samples, their difference, Welch's t and Mann-Whitney's p."""
    x = np.asarray(a, dtype=np.float64)
    y = np.asarray(b, dtype=np.float64)
    w = welch_t(x, y)
    u = mann_whitney(x, y)
    return {
        "mean_a": float(x.mean()),
        "std_a": float(x.std(ddof=1)),
        "n_a": int(x.size),
        "mean_b": float(y.mean()),
        "std_b": float(y.std(ddof=1)),
        "n_b": int(y.size),
        "diff": float(x.mean() - y.mean()),
        "welch_t": w.statistic,
        "welch_df": float("nan") if w.df is None else w.df,
        "welch_p": w.p,
        "mwu_u": u.statistic,
        "mwu_p": u.p,
    }


def engine_comparison(
    case: CaseStudy,
    *,
    runs: int,
    n_robots: int,
    duration: float,
    root_seed: int,
    processes: int | None = None,
    progress: bool = False,
) -> pd.DataFrame:
    """Final F_g of every reference policy under numba (a) and pymunk (b), ``runs`` runs each with the same
    seeds (``benchmark/reference-<name>``); one row per policy with :func:`compare_samples`' columns."""
    from swarmkit.evaluate.benchmark import benchmark_policies, final_fitness

    rows = []
    for name, policy in reference_policies(case).items():
        finals = {}
        for engine in ("numba", "pymunk"):
            table = benchmark_policies(
                case,
                [policy],
                runs_per_policy=runs,
                n_robots=n_robots,
                duration=duration,
                root_seed=root_seed,
                series=f"reference-{name}",
                progress=progress,
                engine=engine,
                processes=processes,
            )
            finals[engine] = final_fitness(table)["fitness"].to_numpy()
        row = {"case": case.name, "policy": name, "n_robots": n_robots, "duration": duration}
        row.update(compare_samples(finals["numba"], finals["pymunk"]))
        rows.append(row)
    return pd.DataFrame(rows)


def benchmark_engine(path: str | os.PathLike[str]) -> str:
    """The engine a benchmark table was simulated with (its ``swarmkit.config``; absent = numba)."""
    meta = pq.read_schema(path).metadata or {}
    try:
        config = json.loads(meta.get(b"swarmkit.config", b"{}"))
    except json.JSONDecodeError:
        raise SwarmkitError(f"{path}: its swarmkit.config metadata is not JSON") from None
    return str(config.get("engine", "numba"))


def sim2sim_table(case: str, files: Sequence[str | os.PathLike[str]]) -> pd.DataFrame:
    """The sim-to-sim table of one case from benchmark files of both engines (see the module docstring)."""
    from swarmkit.evaluate.benchmark import final_fitness, read_benchmark

    if not files:
        raise SwarmkitError("sim2sim: no benchmark files given")
    finals: dict[tuple[str, str], np.ndarray] = {}
    for path in files:
        engine = benchmark_engine(path)
        last = final_fitness(read_benchmark(path))
        for series, grp in last.groupby("series", sort=False):
            key = (engine, str(series))
            if key in finals:
                raise SwarmkitError(f"{path}: series {series!r} under {engine} is also in another file")
            finals[key] = grp["fitness"].to_numpy(dtype=np.float64)
    engines = [e for e in ("numba", "pymunk") if any(k[0] == e for k in finals)]
    ranks: dict[tuple[str, str], int] = {}
    for engine in engines:
        series = sorted((s for e, s in finals if e == engine), key=lambda s: -finals[(engine, s)].mean())
        for r, s in enumerate(series, start=1):
            ranks[(engine, s)] = r
    rows = []
    for engine in engines:
        for series in sorted((s for e, s in finals if e == engine), key=lambda s: ranks[(engine, s)]):
            v = finals[(engine, series)]
            row: dict[str, object] = {
                "case": case,
                "engine": engine,
                "series": series,
                "n_runs": int(v.size),
                "mean": float(v.mean()),
                "std": float(v.std(ddof=1)) if v.size > 1 else float("nan"),
                "median": float(np.median(v)),
                "q25": float(np.quantile(v, 0.25)),
                "q75": float(np.quantile(v, 0.75)),
            }
            rnd = finals.get((engine, "Random"))
            if rnd is not None and series != "Random" and v.size > 1 and rnd.size > 1:
                cmp = compare_samples(v, rnd)
                row.update(
                    vs_random_diff=cmp["diff"],
                    vs_random_welch_t=cmp["welch_t"],
                    vs_random_welch_p=cmp["welch_p"],
                    vs_random_mwu_p=cmp["mwu_p"],
                )
            row["rank"] = ranks[(engine, series)]
            others = [e for e in engines if e != engine and (e, series) in ranks]
            if others:
                row["rank_same_in_other_engine"] = all(ranks[(e, series)] == row["rank"] for e in others)
            base = finals.get(("numba", series))
            if engine != "numba" and base is not None and v.size > 1 and base.size > 1:
                cmp = compare_samples(v, base)
                row.update(
                    vs_numba_diff=cmp["diff"], vs_numba_welch_p=cmp["welch_p"], vs_numba_mwu_p=cmp["mwu_p"]
                )
            rows.append(row)
    return pd.DataFrame(rows).reindex(columns=list(SIM2SIM_COLUMNS))
