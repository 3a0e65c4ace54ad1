"""This machine's unit costs from a short calibration (well under a minute), cached per machine and code.

``swarmkit estimate`` projects a run's wall time on the machine it runs on: the same DAG and scheduler as
``benchmarks/bench_reproduce.py`` (:mod:`swarmkit.eta.schedule`, :mod:`swarmkit.eta.cost`), but with unit
costs from a few seconds of each stage's real code path instead of minutes of whole commands.

What is measured (:func:`calibrate`), per case, in this process on one thread, after a warm-up that compiles
the kernels (a cold numba cache compiles them here once; the run then finds them cached), as CPU seconds
(so that another user's load on a shared machine slows the calibration, not its figures):

- ``data``: a 16-run training dataset (U{1..max} robots, the case's T; the engine with its log, the three
  tables, their Parquet files): seconds per robot-step of a dataset job, and per run of writing the tables
  once more (what combining shards does);
- ``model1``: one epoch of Model 1 over that dataset (per sample), a learning-curve point on it (per
  sample), and the ensemble of 2 and of 14 networks (per sample, linear in the networks);
- ``evolve``: the initial population of an evolution (about 6e6 robot-steps: A and B 20 individuals x 5 runs
  of U{10..19} robots over the case's T, C 8 x 5), simulated fitness only (the standard evolution's) and
  with the models' counts and histograms (the hybrid's), alternately, best of two each: seconds per
  robot-step under evolution conditions;
- ``hybrid``: one model-based generation of half that population after its initial one: Model 1's pass
  (per sample) and S_des + the optimiser (per generation);
- ``benchmark``: 4 random policies at the benchmark swarm size (per robot-step);
- ``pymunk``: one run of the mean training swarm under pymunk over 20 s (per robot-step);

and once: the start-up of a light job (a child importing the plotting, torch and data modules) and of a
numba job (``swarmkit simulate`` of one 1-s run in a child).

The cache (:func:`cache_dir`: ``$SWARMKIT_CACHE_DIR``, else ``$XDG_CACHE_HOME/swarmkit``, else
``~/.cache/swarmkit``) holds one file per :func:`machine_key`: the CPU model, the cores this process may use,
swarmkit's version and a hash of the package's source. Another machine, or changed code, calibrates again;
a rerun on the same machine and code does not.

The probes are config-independent (each case at its module's size); :func:`rates_for` turns them into
rates per unit of the steps' declared work (:data:`swarmkit.cli_steps.COST_UNITS`), which
:func:`swarmkit.eta.cost.job_costs` multiplies by each job's amounts (its command's datasets, swarm sizes,
durations, populations and generations). Two corrections measured on full runs are applied there, and printed:
:data:`GENERATION_GROWTH` (learned populations cost more per generation than random ones) and
:data:`SIDE_BY_SIDE` (jobs sharing the machine slow each other).
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

from swarmkit.cache import mark_used
from swarmkit.eta.cache import cache_dir, core_count, cpu_model, source_digest

#: Version of the calibration file (bump when the probes change meaning).
CALIBRATION_FORMAT = 1

#: What a light job imports at start-up (figures, Model 2, S_des, reports...): its cost is a start-up.
LIGHT_IMPORTS = (
    "import matplotlib; matplotlib.use('Agg'); import matplotlib.pyplot, pandas, pyarrow.parquet, torch; "
    "import swarmkit.plots, swarmkit.model1.estimator, swarmkit.model2.estimator, swarmkit.cli"
)

DATA_RUNS = 16  # runs of the probe dataset (2 shards)
MODEL1_RUNS = 8  # of which Model 1 and the ensembles train on
EVO_ROBOT_STEPS = 6e6  # the probe evolution's population is sized to about this (A, B: 20 x 5 runs; C: 8 x 5)
EVO_POPULATION = (4, 20)
EVO_RERUNS = 5
EVO_ROBOTS = (10, 19)
BENCH_POLICIES = 4
PYMUNK_SECONDS = 20.0
MEMBERS = (2, 14)  # ensemble sizes measured, for the line through them (K - 1 = 14: desired.members 15, the
# paper config's until S_des came from one network, desired.members' default 1: no extra networks to price)
SEED = 1

#: A generation's cost over a whole paper-scale evolution against its first generations, from the measured
#: run of 46f8181 (docs/performance.md, "The arithmetic"): learned B1 swarms decide more per step. Applied in
#: proportion to the config's generations over the case's paper-scale ones.
GENERATION_GROWTH = {"B1": {"standard": 1.09, "model-based": 1.29}, "B2": {"standard": 1.09}}
#: A load average above this share of the cores is a busy machine: a calibration measured on one is measured
#: again once the machine is idle (:func:`load_or_calibrate`), and until then the estimate says how far off
#: such a calibration has been (``swarmkit estimate``).
BUSY_SHARE = 0.5
#: What a busy machine's calibration has come to: a `standalone` projected 4 min 14 s from a calibration at
#: load 2.6 on 2 cores took 5 min 39 s on the idle machine (docs/performance.md).
BUSY_ERROR = 1.33

#: Jobs running side by side (``-j`` >= 2) slow each other: two evolutions together took about 10 % longer
#: than one alone (docs/performance.md; bench_evolve: B1 1.45 s against 1.27 s per generation).
SIDE_BY_SIDE = 1.10


# ------------------------------------------------------------------------------------------ the key
def machine_key() -> dict[str, Any]:
    """What a calibration is valid for: this CPU model and core count, this swarmkit version and source, and
    the numba engine's loop when it is not the scalar one (``$SWARMKIT_ENGINE``: the lanes engine's unit
    costs are its own; the scalar engine's key is as before, so its cached calibrations stay valid)."""
    from swarmkit import __version__
    from swarmkit.sim.lanes import engine_name

    key: dict[str, Any] = {
        "format": CALIBRATION_FORMAT,
        "cpu": cpu_model(),
        "cores": core_count(),
        "swarmkit": __version__,
        "source": source_digest(),
    }
    engine = engine_name()
    if engine != "scalar":
        key["engine"] = engine
    return key


def cache_file(key: dict[str, Any], cache: str | os.PathLike[str] | None = None) -> Path:
    digest = hashlib.sha256(json.dumps(key, sort_keys=True).encode()).hexdigest()[:16]
    return Path(cache if cache is not None else cache_dir()) / f"calibration-{digest}.json"


def load_calibration(
    key: dict[str, Any], cache: str | os.PathLike[str] | None = None
) -> dict[str, Any] | None:
    """The cached calibration of ``key``, or None (missing, unreadable, or another key's)."""
    try:
        data = json.loads(cache_file(key, cache).read_text())
    except (OSError, ValueError):
        return None
    if not isinstance(data, dict) or data.get("key") != key or not isinstance(data.get("cases"), dict):
        return None
    mark_used(cache_file(key, cache))  # swarmkit cache prune keeps what was used lately
    return data


def save_calibration(cal: dict[str, Any], cache: str | os.PathLike[str] | None = None) -> Path | None:
    """Write ``cal`` to its key's file (atomically); None when the cache cannot be written."""
    from swarmkit.atomic import atomic_write_text

    path = cache_file(cal["key"], cache)
    try:
        atomic_write_text(path, json.dumps(cal, indent=1, sort_keys=True) + "\n")
    except OSError:
        return None
    return path


# ------------------------------------------------------------------------------------------ measuring
def _timed(fn: Callable[[], Any]) -> tuple[dict[str, float], Any]:
    """(CPU seconds of this process and its waited-for children, and wall seconds, of ``fn()``; its value)."""
    c0, ch0, t0 = time.process_time(), resource.getrusage(resource.RUSAGE_CHILDREN), time.perf_counter()
    value = fn()
    ch1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = time.process_time() - c0 + (ch1.ru_utime - ch0.ru_utime) + (ch1.ru_stime - ch0.ru_stime)
    return {"wall": time.perf_counter() - t0, "cpu": cpu}, value


def _per(t: dict[str, float], n: float) -> dict[str, float]:
    return {k: v / max(n, 1e-12) for k, v in t.items()}


def _child(argv: list[str]) -> dict[str, float]:
    """CPU (with the child's) and wall seconds of a child process."""
    t, proc = _timed(lambda: subprocess.run(argv, capture_output=True, text=True))
    if proc.returncode != 0:
        raise RuntimeError(f"{' '.join(argv)} failed:\n{proc.stderr[-2000:]}")
    return t


def _robot_steps(specs, duration: float) -> float:
    from swarmkit.cli_steps import steps_of

    return float(sum(int(s.n_robots) for s in specs)) * steps_of(duration)


def _robots_simulated(folder: Path, duration: float) -> float:
    """Robot-steps of the dataset in ``folder`` (its runs table's swarm sizes x the steps of a run)."""
    import pyarrow.parquet as pq

    from swarmkit.cli_steps import steps_of
    from swarmkit.data.io import TABLE_FILES

    robots = pq.read_table(folder / TABLE_FILES["runs"], columns=["n_robots"]).column("n_robots")
    return float(sum(int(n) for n in robots.to_pylist())) * steps_of(duration)


def probe_case(name: str, tmp: Path, *, small: bool = False) -> dict[str, Any]:
    """One case's probes (see the module docstring); ``small``: a warm-up of every code path (2-s runs).

    The dataset, combine, Model 1, ensemble, benchmark and pymunk probes call the steps' own functions (what
    their jobs run: ``swarmkit.steps.simulate.run`` and ``run_combine``, ``steps.model1.run`` and
    ``train_members``, ``steps.benchmark.run``) at a small size; the evolution's probes time its
    evaluations alone (``swarmkit.evolution``), which no step runs without a whole evolution's files."""
    from swarmkit.cases import get_case
    from swarmkit.cli_steps import steps_of
    from swarmkit.data.runs import load_runs
    from swarmkit.evolution import EvolutionSettings, Simulator, new_state, start, step
    from swarmkit.optimize.pagerank import decode_genome
    from swarmkit.steps import benchmark as bench_step
    from swarmkit.steps import model1 as m1_step
    from swarmkit.steps import simulate as sim_step

    case = get_case(name)
    T = 2.0 if small else float(case.duration)
    runs = 4 if small else DATA_RUNS
    here = tmp / f"{name}-{'w' if small else 'p'}"
    out: dict[str, Any] = {"duration": T}

    # a dataset job, as two shards (swarmkit simulate's function: the engine with its log, the three tables,
    # their Parquet files), then combining them (swarmkit combine's)
    shards = [here / f"shard{k}" for k in range(2)]

    def dataset() -> None:
        for k, shard in enumerate(shards):
            settings = sim_step.Settings(
                dataset="train",
                runs=runs,
                robots=f"1-{case.train_max_robots}",
                duration=T,
                arena="square20",
                seed=SEED,
                shard=f"{k}/2",
                progress=False,
            )
            sim_step.run(settings, sim_step.Inputs(case), sim_step.Outputs(shard), threads=1)

    t_sim, _ = _timed(dataset)
    t_write, _ = _timed(lambda: sim_step.run_combine(shards, sim_step.Outputs(here / "train")))
    out["data_per_robot_step"] = _per(t_sim, _robots_simulated(here / "train", T))
    out["combine_per_run"] = _per(t_write, runs)

    # Model 1 (swarmkit train-model1's function): an epoch over the first shard (per sample), a learning-curve
    # point on it (per sample); the ensembles of 2 and 14 networks (train-model1-members')
    train = load_runs(shards[0], name="train")
    samples = float(train.n_samples)
    out["samples_per_run"] = samples / len(train.runs)
    m1 = m1_step.Settings(epochs=1, threads=1, record_every=runs, seed=SEED)
    t, model = _timed(
        lambda: m1_step.run(m1, m1_step.Inputs(train=shards[0]), m1_step.Outputs(here / "m1.pt"))
    )
    out["model1_epoch_per_sample"] = _per(t, samples)
    t, _ = _timed(lambda: model.correlations(train))
    out["model1_point_per_sample"] = _per(t, samples)
    for k in (2,) if small else MEMBERS:
        ms = m1_step.MembersSettings(members=k + 1, epochs=1, threads=1, seed=SEED)
        inputs = m1_step.MembersInputs(train=shards[0])
        t, _ = _timed(lambda ms=ms, inputs=inputs, k=k: m1_step.train_members(ms, inputs, here / f"m{k}"))
        out[f"members{k}_epoch_per_sample"] = _per(t, samples)

    # evolution conditions: the initial population's simulations (fitness only)
    lo, hi = EVO_POPULATION
    per_individual = EVO_RERUNS * sum(EVO_ROBOTS) / 2 * steps_of(T)
    pop = 2 if small else max(lo, min(hi, int(EVO_ROBOT_STEPS / per_individual)))
    s = EvolutionSettings(
        variant="standard", population=pop, reruns=EVO_RERUNS, robots=EVO_ROBOTS, root_seed=SEED, duration=T
    )
    sim = Simulator(case, s)
    state = new_state(case, s)
    policies = [decode_genome(g, case.n_states, case.n_actions) for g in state.genes]
    robot_steps = _robot_steps(sim.specs(policies, 0), T)
    # the same runs fitness only (standard) and with the models' counts and histograms (the hybrid's),
    # alternately, best of 2 each: another process on the machine only ever adds time
    best: dict[bool, dict[str, float]] = {}
    for _ in range(1 if small else 2):
        for with_models in (False, True):
            t, _ = _timed(lambda with_models=with_models: sim.evaluate(state.genes, 0, models=with_models))
            if with_models not in best or t["cpu"] < best[with_models]["cpu"]:
                best[with_models] = t
    out["evolve_per_robot_step"] = _per(best[False], robot_steps)
    out["hybrid_per_robot_step"] = _per(best[True], robot_steps)

    # the hybrid's models: the initial population, then one measured generation (the warm-up ran one
    # first: the optimisers compile on their first call)
    mb = dataclasses.replace(s, variant="model-based", population=2 if small else max(lo, pop // 2))
    sim = Simulator(case, mb)
    state = new_state(case, mb)
    start(state, sim)
    if small:
        step(state, sim)
    models = state.models
    models.seconds = dict.fromkeys(models.seconds, 0.0)
    n0 = models.n_samples
    step(state, sim)
    per_sample = models.seconds["model1"] / max(models.n_samples - n0, 1)
    out["hybrid_model1_per_sample"] = {"wall": per_sample, "cpu": per_sample}
    fixed = models.seconds["desired"] + models.seconds["optimize"] + models.seconds["model2"]
    out["hybrid_fixed_per_generation"] = {"wall": fixed, "cpu": fixed}
    out["log_instants_per_run"] = steps_of(T) / 10.0  # the engine logs every 0.5 s

    # benchmarks (swarmkit benchmark's function): random policies at the benchmark swarm size
    n_pols = 1 if small else BENCH_POLICIES
    bench = bench_step.Settings(
        runs=1, random_policies=n_pols, robots=case.benchmark_robots, duration=T, seed=SEED, progress=False
    )
    t, _ = _timed(
        lambda: bench_step.run(
            bench, bench_step.Inputs(case, "random"), bench_step.Outputs(here / "bench.parquet"), threads=1
        )
    )
    out["bench_per_robot_step"] = _per(t, n_pols * case.benchmark_robots * steps_of(T))

    # pymunk: one run of the mean training swarm (swarmkit simulate's function, one worker process)
    n_mean = (1 + case.train_max_robots + 1) // 2
    T_rigid = 1.0 if small else min(PYMUNK_SECONDS, T)
    rigid = sim_step.Settings(
        dataset="vs4",
        runs=1,
        robots=str(n_mean),
        duration=T_rigid,
        seed=SEED,
        engine="pymunk",
        progress=False,
    )
    t, _ = _timed(
        lambda: sim_step.run(rigid, sim_step.Inputs(case), sim_step.Outputs(here / "vs4"), threads=1)
    )
    out["pymunk_per_robot_step"] = _per(t, n_mean * steps_of(T_rigid))
    return out


def calibrate(cases: list[str], *, log: Callable[[str], None] | None = None) -> dict[str, Any]:
    """Measure this machine's probes for ``cases`` (see the module docstring); a calibration dict."""
    import numba
    import torch

    from swarmkit.sim.threads import limit_threads

    say = log or (lambda _msg: None)
    t_start = time.perf_counter()
    load = load_now()
    out: dict[str, Any] = {
        "key": machine_key(),
        "when": time.strftime("%Y-%m-%d %H:%M:%S"),
        "load_before": load,
        "cases": {},
    }
    torch_threads = torch.get_num_threads()
    torch.set_num_threads(1)
    try:
        with tempfile.TemporaryDirectory(prefix="swarmkit-calibrate-") as tmp, limit_threads(1):
            numba.set_num_threads(1)
            t0 = time.perf_counter()
            for c in cases:  # compiles the kernels on a cold numba cache (once per machine)
                probe_case(c, Path(tmp), small=True)
            out["warmup_seconds"] = time.perf_counter() - t0
            say(f"warm-up (compiling what the numba cache lacks) {out['warmup_seconds']:.0f} s")
            for c in cases:
                t0 = time.perf_counter()
                out["cases"][c] = probe_case(c, Path(tmp))
                say(f"case {c} measured in {time.perf_counter() - t0:.1f} s")
            py = sys.executable
            out["startup_light"] = _child([py, "-c", LIGHT_IMPORTS])
            sim = [py, "-m", "swarmkit", "simulate", cases[0], "--runs", "1", "--duration", "1"]
            sim += ["--no-progress", "--threads", "1", "--out", str(Path(tmp) / "startup")]
            out["startup_numba"] = _child(sim)
    finally:
        torch.set_num_threads(torch_threads)
    out["seconds"] = time.perf_counter() - t_start
    out["load_after"] = load_now()
    for probes in out["cases"].values():  # each case keeps the load it was measured at
        probes["load"] = calibration_load(out)
    return out


def load_now() -> float | None:
    """This machine's load average over the last minute (None where the platform has none)."""
    return os.getloadavg()[0] if hasattr(os, "getloadavg") else None


def calibration_load(cal: dict[str, Any], cases: list[str] | None = None) -> float | None:
    """The load average while ``cases`` (default all) were calibrated: each case's own, else the
    calibration's, the higher of the load before and the load after less the calibration's own process
    (one, busy all along)."""
    after = cal.get("load_after")
    loads = [x for x in (cal.get("load_before"), None if after is None else after - 1.0) if x is not None]
    whole = max(loads) if loads else None
    per_case = [cal["cases"][c].get("load", whole) for c in (cases or cal["cases"]) if c in cal["cases"]]
    return max((x for x in per_case if x is not None), default=whole)


def busy(load: float | None, cores: int) -> bool:
    """Whether a load average is a busy machine's (:data:`BUSY_SHARE` of its cores)."""
    return load is not None and load > BUSY_SHARE * cores


def load_or_calibrate(
    cases: list[str],
    *,
    cache: str | os.PathLike[str] | None = None,
    refresh: bool = False,
    log: Callable[[str], None] | None = None,
    measure: Callable[..., dict[str, Any]] | None = None,
) -> tuple[dict[str, Any], bool]:
    """(The calibration of this machine and code for ``cases``, whether it came from the cache). Cases the
    cache lacks are measured and added (``measure``: :func:`calibrate`, replaceable in tests), and so are
    cases measured on a busy machine once this one is idle (:func:`busy`)."""
    key = machine_key()
    cal = None if refresh else load_calibration(key, cache)
    missing = list(cases) if cal is None else [c for c in cases if c not in cal["cases"]]
    if cal is not None and not busy(load_now(), key["cores"]):
        again = [c for c in cases if c not in missing and busy(calibration_load(cal, [c]), key["cores"])]
        if again and log is not None:
            log(
                f"{', '.join(again)} measured at load {calibration_load(cal, again):.1f} on {key['cores']} "
                f"cores; the machine is idle now (load {load_now():.1f}): measuring again"
            )
        missing += again
    if not missing:
        return cal, True
    fresh = (measure or calibrate)(missing, log=log)
    if cal is not None:  # the cached cases stay, the new ones join them; the rest is this measurement's
        fresh = {**cal, **fresh, "cases": {**cal["cases"], **fresh["cases"]}}
    fresh["key"] = key
    save_calibration(fresh, cache)
    return fresh, False


# ------------------------------------------------------------------------------------------ rates
def growth_for(config: dict, cases: list[str]) -> dict[str, dict[str, float]]:
    """:data:`GENERATION_GROWTH` in proportion to the config's generations over the case's paper scale."""
    from swarmkit.cases import get_case
    from swarmkit.eta.cost import generations_of

    out: dict[str, dict[str, float]] = {}
    for c in cases:
        share = min(generations_of(config, c) / get_case(c).evolution_generations, 1.0)
        for variant, k in GENERATION_GROWTH.get(c, {}).items():
            out.setdefault(c, {})[variant] = 1.0 + (k - 1.0) * share
    return out


def rates_for(cal: dict[str, Any], cores: int = 2) -> tuple[dict[str, Any], dict[str, dict]]:
    """(starts, rates): the calibration as :func:`swarmkit.eta.cost.job_costs` prices the steps' declared
    work: the start-ups (``light``, ``numba``) and, per case, a Cost per unit of
    :data:`swarmkit.cli_steps.COST_UNITS` (every cost x :data:`SIDE_BY_SIDE` when ``cores`` >= 2)."""
    from swarmkit.eta.cost import Cost

    side = SIDE_BY_SIDE if cores >= 2 else 1.0

    def cost(d: dict[str, float], k: float = 1.0) -> Cost:
        return Cost(d["wall"] * k * side, d["cpu"] * k * side)

    starts = {"light": cost(cal["startup_light"]), "numba": cost(cal["startup_numba"])}
    rates: dict[str, dict] = {}
    for c, p in cal["cases"].items():
        per_instant = p["samples_per_run"] / p["log_instants_per_run"]  # a run's instants that are samples
        u = {
            "robot-step": cost(p["data_per_robot_step"]),
            "pymunk robot-step": cost(p["pymunk_per_robot_step"]),
            "benchmark robot-step": cost(p["bench_per_robot_step"]),
            "evolution robot-step": cost(p["evolve_per_robot_step"]),
            "hybrid robot-step": cost(p["hybrid_per_robot_step"]),
            "hybrid sample": cost(p["hybrid_model1_per_sample"]),
            "hybrid generation": cost(p["hybrid_fixed_per_generation"]),
            "sample-epoch": cost(p["model1_epoch_per_sample"], per_instant),
            "curve sample": cost(p["model1_point_per_sample"], per_instant),
            "written instant": cost(p["combine_per_run"], 1.0 / p["log_instants_per_run"]),
        }
        if all(f"members{k}_epoch_per_sample" in p for k in MEMBERS):
            # linear in the networks, through the two ensembles measured: a shared part and one per network
            a, b = (p[f"members{k}_epoch_per_sample"] for k in MEMBERS)
            per = {x: max((b[x] - a[x]) / (MEMBERS[1] - MEMBERS[0]), 0.0) for x in ("wall", "cpu")}
            shared = {x: max(a[x] - MEMBERS[0] * per[x], 0.0) for x in ("wall", "cpu")}
            u["member sample-epoch"] = cost(per, per_instant)
            u["ensemble sample-epoch"] = cost(shared, per_instant)
        rates[c] = u
    return starts, rates


def describe(cal: dict[str, Any], cases: list[str]) -> str:
    """One line: the engine's throughput per case of ``cases`` under evolution conditions (robot-steps per
    CPU-second); a cached calibration may hold other checkouts' cases too."""
    parts = [f"{c} {1.0 / cal['cases'][c]['evolve_per_robot_step']['cpu']:.2g}" for c in cases]
    return ", ".join(parts)


__all__ = [
    "BUSY_ERROR",
    "BUSY_SHARE",
    "CALIBRATION_FORMAT",
    "GENERATION_GROWTH",
    "LIGHT_IMPORTS",
    "SIDE_BY_SIDE",
    "busy",
    "cache_file",
    "calibrate",
    "calibration_load",
    "describe",
    "growth_for",
    "load_calibration",
    "load_now",
    "load_or_calibrate",
    "machine_key",
    "probe_case",
    "save_calibration",
    "rates_for",
]
