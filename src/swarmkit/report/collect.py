"""The reproduction report's numbers, gathered from a results folder (:func:`collect`).

Kept apart from :mod:`swarmkit.report.claims` so that the claim table stays pure (numbers in, rows out,
tested without files) and this module is the only one that knows where each step writes its results: Model 1's
sidecar, ``desired.json``, ``verification.json``, the benchmark tables, the PageRank analysis, the sim-to-sim
summary, VS4's curve, the online-learning runs and the evolution logbooks. Whatever is absent stays empty, so
the claims that need it are judged "not run"."""

from __future__ import annotations

import json
import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from swarmkit.errors import SwarmkitError
from swarmkit.report.claims import CaseResults
from swarmkit.report.verdicts import Sample


def collect(results_dir: str | os.PathLike[str], cases: Sequence[str]) -> dict[str, CaseResults]:
    """The numbers of each case from a results folder (whatever exists; absent parts stay empty)."""
    root = Path(results_dir)
    if not root.is_dir():
        raise SwarmkitError(f"results folder {root} does not exist")
    return {case: _collect_case(root / case) for case in cases}


def _read_json(path: Path) -> Any:
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise SwarmkitError(f"{path} is not readable JSON ({exc})") from None


def _collect_case(d: Path) -> CaseResults:
    import pandas as pd

    r = CaseResults()
    sidecar = d / "model1" / "model1.json"
    if sidecar.is_file():
        for name, m in (_read_json(sidecar).get("metrics") or {}).items():
            if m.get("n_runs"):
                r.correlations[name] = Sample(float(m["mean"]), float(m["std"]), int(m["n_runs"]))
    desired = d / "desired.json"
    if desired.is_file():
        r.desired = tuple(int(s) for s in _read_json(desired)["desired"])
    verification = d / "verification.json"
    if verification.is_file():
        v = _read_json(verification)
        r.table2 = {c["name"]: bool(c["outcome"]) for c in v["conditions"]}
        r.table2_text = {c["name"]: c.get("text", "") for c in v["conditions"]}
        r.static = tuple(v.get("static", ()))
        r.blind_spots = tuple(v.get("blind_spots", ()))
    from swarmkit.evaluate.benchmark import final_fitness, read_benchmark

    for path in sorted((d / "benchmark").glob("*.parquet")) if (d / "benchmark").is_dir() else []:
        if path.name.startswith("pymunk_"):
            continue  # the same series under the pymunk engine: read through sim2sim.csv, not as Figs. 7-8
        table = read_benchmark(path)
        if table.empty:
            continue
        r.benchmark_duration = float(table["time"].max())
        for series, group in final_fitness(table).groupby("series"):
            r.benchmark[str(series)] = Sample.of(group["fitness"])
    analysis = d / "pagerank_analysis.csv"
    if analysis.is_file():
        df = pd.read_csv(analysis)
        des = df["desired"].astype(bool)
        r.pagerank_desired = (
            float(df.loc[des, "pagerank_train"].sum()),
            float(df.loc[des, "pagerank_opt"].sum()),
        )
        r.pagerank_other = (
            float(df.loc[~des, "pagerank_train"].sum()),
            float(df.loc[~des, "pagerank_opt"].sum()),
        )
    sim2sim = d / "sim2sim.csv"
    if sim2sim.is_file():
        for row in pd.read_csv(sim2sim).itertuples():
            r.sim2sim[(str(row.engine), str(row.series))] = Sample(
                float(row.mean), float(row.std), int(row.n_runs)
            )
    curve = d / "model1" / "curve_vs4.csv"
    if curve.is_file() and "VS4" not in r.correlations:
        c = pd.read_csv(curve)
        if {"mean", "std", "n_runs"} <= set(c.columns) and len(c):
            last = c.iloc[-1]
            r.correlations["VS4"] = Sample(float(last["mean"]), float(last["std"]), int(last["n_runs"]))
    from swarmkit.online.table import claim_values

    r.online = {k: Sample.of(v) for k, v in claim_values(d).items() if len(v)}
    logbooks = sorted((d / "evolution").glob("*.csv")) if (d / "evolution").is_dir() else []
    if logbooks:
        frames = [pd.read_csv(p) for p in logbooks]
        df = pd.concat(frames, ignore_index=True)
        g_max = int(df["generation"].max())
        early = max(1, g_max // 10)
        r.evolution_generations = early
        first = df[df["generation"] <= early]
        for variant, group in first.groupby("variant"):
            per_rep = group.groupby("seed")["mean"].mean()
            r.evolution_early[str(variant)] = Sample.of(per_rep)
    return r
