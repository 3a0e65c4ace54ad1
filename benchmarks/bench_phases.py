"""Where a step's time goes: the engine's step loop phase by phase, in ns per robot-step, per case, at random
and at learned (PR-based) policies.

Run: ``python benchmarks/bench_phases.py`` (options: ``--cases``, ``--runs``, ``--repeat``, ``--train-runs``,
``--duration``, ``--policy CASE=FILE``, ``--markdown``). Default: the four paper cases and the dispersion
plugin example (``examples/dispersion``), 48 runs per batch, 3 repetitions; a few minutes once the kernels
are compiled (a first run compiles two kernels per case: the engine's and its profiling copy, 1-2 min each).

Method: the real code path. :func:`swarmkit.sim.compose.kernel` with ``profile=True`` composes the same step
loop (:mod:`swarmkit.sim.loop`, unchanged) with a compile-time ``PROFILE`` flag set, whose branches read the
CPU's time-stamp counter between the phases and add each phase's cycles to a per-run vector
(:data:`swarmkit.sim.kernels.P_HEAD` ...); the engines' copy compiles those branches away. The phases:

* headings: the cos and sin of the headings (oriented agents; every 20th step at ``trig_resync`` 20);
* x-sort: the sweep's insertion sort (timed on its own before the sensing, which then finds the order sorted);
* pair sweep: the sensing without the controller's pair hook (neighbour counts and lattice vectors: a copy
  that the profile runs before the real sensing, on the same positions);
* pair hooks: the real sensing minus that copy (about 0 for a controller without a hook: a check);
* wall cells: each robot's wall-grid cell;
* controller: ``begin_step`` and the generated ``control`` (decisions, RNG draws, wall probes, motion
  references);
* motion & walls: commands, kinematics and the 1 s look-ahead wall kill;
* end & items: ``end_step`` and C's items taken during the step;
* log, F_g: the robot log and F_g every 10th step, measured in dataset conditions (``log=True``, exact
  headings); the evolutions' fitness-only runs compute F_g once at the end.

Conditions (the evolutions', as ``bench_sim.py --evo-only`` and ``bench_decisions.py``): one thread, U{10..19}
robots per run, the case's T, square20, ``trig_resync`` 20, fitness only. The *engine* row is the engine
itself (the uninstrumented kernel, :meth:`Batch.advance`, CPU time) on the same runs. Each phase's figure
is less one counter read (measured back to back, :func:`lap_cycles`; the *counter reads* row says what the
profile's 10 reads per step cost together), so the phases' sum can be set beside the engine's time; what is
left between them is what the reads still cost inside the loop (they stop some overlap of the phases),
and the noise of a shared machine: the engine's lowest and highest time over the repetitions are shown
beside its median. *profiling copy, whole*: the profiled call's own CPU time per robot-step, and its ratio
to the engine's (the profiling overhead: the sweep copy, the x-sort timed apart and the counter reads).
Median of ``--repeat`` per figure.

Learned policy: the PR-based policy as the workflow makes it, built here in seconds (no paper-scale run):
``--train-runs`` (500, the paper's) training runs of random policies (the workflow's own: root seed 2020,
dataset ``train``, 1..train_max_robots robots, square20, T), Model 2 from their transition counts, the
blind-spot states pinned (delta 0.05) and F_pr maximised exactly (``optimize.method: exact``) for the
paper's S_des (Table 2: A {1..5}, B1 {1..15}, B2 {1..14}, C {12, 13, 15..29}; the dispersion example
{none}, docs/optimisation.md). It aggregates (A, B1, B2): more neighbours per robot than random policies
(the *neighbours* row), which is what makes learned swarms dearer. ``--policy CASE=FILE`` also profiles a
policy file (an evolved one, ``swarmkit evolve``'s ``--out-policy``: its column says the generation; or a
finished run's ``results/<case>/policy_pr.yaml``).

Needs an x86-64 CPU with an invariant time-stamp counter (calibrated here against the wall clock).
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import sys
import time

import numba
import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DISPERSION = os.path.join(ROOT, "examples", "dispersion", "swarmkit_dispersion.py")
ROBOTS = (10, 19)
TRIG_RESYNC = 20
ROOT_SEED = 2020
BLIND_SPOT_DELTA = 0.05
#: The paper's S_des (Table 2), and the dispersion example's (docs/optimisation.md).
DESIRED = {
    "A": list(range(1, 6)),
    "B1": list(range(1, 16)),
    "B2": list(range(1, 15)),
    "C": [12, 13, *range(15, 30)],
    "Disp": [0],
}
HOOKS = "pair hooks"
#: Counter reads per step in the profiling copy (steps_core: the start, 8 laps, the restart after counting).
READS_PER_STEP = 10


def _phases():
    from swarmkit.sim import kernels as K

    # (label, slot or a function of the profile vector), in the step's order
    return [
        ("headings (cos, sin)", lambda p: p[K.P_HEAD]),
        ("x-sort", lambda p: p[K.P_SORT]),
        ("pair sweep (counts, lattice)", lambda p: p[K.P_SWEEP]),
        (HOOKS, lambda p: p[K.P_SENSE] - p[K.P_SWEEP]),
        ("wall cells", lambda p: p[K.P_CELL]),
        ("controller (decisions, probes)", lambda p: p[K.P_CONTROL]),
        ("motion & walls", lambda p: p[K.P_MOTION]),
        ("end & items", lambda p: p[K.P_END]),
    ]


def tsc_per_ns() -> float:
    """Time-stamp-counter ticks per nanosecond, against ``time.perf_counter_ns`` over 0.3 s."""
    from swarmkit.sim import kernels as K

    read = numba.njit(lambda: K.cycles())
    read()
    t0, c0 = time.perf_counter_ns(), read()
    end = time.perf_counter() + 0.3
    while time.perf_counter() < end:
        pass
    t1, c1 = time.perf_counter_ns(), read()
    return (c1 - c0) / (t1 - t0)


def lap_cycles() -> float:
    """Cycles of one counter read as the profile makes them (:func:`swarmkit.sim.kernels.lap`)."""
    from swarmkit.sim import kernels as K

    @numba.njit
    def laps(prof, k):
        t = K.cycles()
        t0 = t
        for _ in range(k):
            t = K.lap(prof, 0, t)
        return (t - t0) / k

    prof = np.zeros(2 * K.N_PROFILE)  # lap adds into the scratch slots (N_PROFILE + slot)
    laps(prof, 10)
    return min(laps(prof, 100_000) for _ in range(5))


def _specs(case, n_runs: int, policy: np.ndarray | None, dataset: str = "bench-phases"):
    from swarmkit.seeding import rng, run_seed, run_streams
    from swarmkit.sim.arenas import square
    from swarmkit.sim.engine import RunSpec

    arena = square(20.0, "square20")
    runs = []
    for i in range(n_runs):
        seed = run_seed(2024, case.name, dataset, i)
        streams = run_streams(seed)
        n = int(rng(streams["swarm_size"]).integers(ROBOTS[0], ROBOTS[1] + 1))
        pol = policy if policy is not None else np.asarray(case.random_policy(rng(streams["policy"])))
        runs.append(RunSpec(n, pol, arena, seed))
    return runs


def pr_policy(case, n_train: int) -> tuple[np.ndarray, str]:
    """The PR-based policy of ``case`` from ``n_train`` training runs (module docstring), and its recipe."""
    from swarmkit.model2.estimator import TransitionModel
    from swarmkit.optimize.blindspots import action_evidence
    from swarmkit.optimize.optimizer import optimize_policy
    from swarmkit.seeding import step_seed
    from swarmkit.sim.engine import Batch
    from swarmkit.sim.plan import plan

    if case.name not in DESIRED:
        raise SystemExit(f"case {case.name}: no S_des known here; give --policy {case.name}=FILE")
    specs = plan(
        case, root_seed=ROOT_SEED, dataset="train", run_ids=range(n_train),
        robots=(1, case.train_max_robots), arenas="square20",
    )  # fmt: skip
    counts = []
    for start in range(0, n_train, 64):
        batch = Batch(case, specs[start : start + 64], case.duration, log=False)
        batch.advance()
        counts.append(batch.counts())
    c = np.concatenate(counts)
    model = TransitionModel(case=case.name).fit(c)
    evidence = action_evidence(c, seed=step_seed(ROOT_SEED, case.name, "model2/evidence"), case=case.name)
    pinned = evidence.blind_spots(BLIND_SPOT_DELTA)
    res = optimize_policy(
        model, DESIRED[case.name], seed=step_seed(ROOT_SEED, case.name, "optimize"), method="exact",
        pinned=pinned, progress=False,
    )  # fmt: skip
    return np.asarray(res.policy), f"PR-based ({n_train} training runs, pinned {pinned or 'none'})"


def profile_once(case, runs, duration: float, prof_kernel) -> dict[str, float]:
    """One repetition: the profiled phases (evolution and dataset conditions) and the engine's own time."""
    from swarmkit.sim import kernels as K
    from swarmkit.sim.engine import Batch

    out: dict[str, float] = {}
    # the engine itself, uninstrumented (CPU time of its compiled call)
    batch = Batch(case, runs, duration, log=False, trig_resync=TRIG_RESYNC)
    c0 = time.process_time()
    batch.advance()
    out["engine_s"] = time.process_time() - c0
    out["work"] = float(sum(r.n_robots for r in runs) * batch.n_steps)
    out["decisions"] = float(np.sum(batch.n_decisions))
    out["mean_n"] = float(np.mean([r.n_robots for r in runs]))
    out["steps"] = float(batch.n_steps * len(runs))
    fit_engine = batch.fitness()
    # the profiling copy, same runs, evolution conditions
    batch = Batch(case, runs, duration, log=False, trig_resync=TRIG_RESYNC)
    prof = np.zeros((batch.n_runs, 2 * K.N_PROFILE))
    c0 = time.process_time()
    prof_kernel.profile_batch(
        batch.n_steps, 0, batch._resync, batch._params, batch._n, batch.arrays, False, prof
    )  # fmt: skip
    out["profiled_s"] = time.process_time() - c0
    if not np.array_equal(batch.fitness(), fit_engine):  # the profile must not change a run
        raise SystemExit(f"case {case.name}: the profiling copy's F_g differs from the engine's")
    p = prof.sum(axis=0)
    for label, f in _phases():
        out[label] = float(f(p))
    out["neighbours"] = p[K.P_NEIGHBOURS] / p[K.P_ALL_ROBOT_STEPS]
    out["kept"] = float(p[K.P_ROBOT_STEPS])  # robot-steps the scheduler did not interrupt
    out["kept_steps"] = float(p[K.P_STEPS])
    out["dropped"] = float(p[K.P_DROPPED] / p[K.P_ALL_ROBOT_STEPS])
    # dataset conditions: the robot log and F_g every 10th step (exact headings)
    batch = Batch(case, runs, duration, log=True)
    prof = np.zeros((batch.n_runs, 2 * K.N_PROFILE))
    prof_kernel.profile_batch(
        batch.n_steps, 0, batch._resync, batch._params, batch._n, batch.arrays, True, prof
    )  # fmt: skip
    p = prof.sum(axis=0)
    out["log"] = float(p[K.P_LOG])
    out["F_g"] = float(p[K.P_FIT])
    out["samples"] = float(p[K.P_SAMPLES])
    out["log_work"] = float(sum(r.n_robots for r in runs) * batch.n_steps)
    out["log_kept"] = float(p[K.P_SAMPLES] / (batch.n_steps // K.LOG_EVERY * len(runs)))
    return out


def profile(case, policy: np.ndarray | None, n_runs: int, repeat: int, duration: float) -> dict[str, float]:
    """Median over ``repeat`` of :func:`profile_once` (cycles and seconds as measured)."""
    from swarmkit.sim.compose import kernel
    from swarmkit.sim.engine import Batch

    runs = _specs(case, n_runs, policy)
    prof_kernel = kernel(case.controller, case.fitness, profile=True)
    Batch(case, runs[:1], 1.0, log=False).advance()  # compiled kernels loaded outside the timing
    profile_once(case, runs[:1], 1.0, prof_kernel)
    reps = [profile_once(case, runs, duration, prof_kernel) for _ in range(repeat)]
    out = {k: statistics.median(r[k] for r in reps) for k in reps[0]}
    out["engine_lo"] = min(r["engine_s"] for r in reps)  # the engine's spread over the repetitions
    out["engine_hi"] = max(r["engine_s"] for r in reps)
    return out


def table(columns: dict[str, dict[str, float]], tsc: float, lap: float) -> list[str]:
    """The per-phase table (rows: phases; columns: case and policy), as Markdown lines."""
    names = list(columns)
    lines = ["| ns per robot-step | " + " | ".join(names) + " |", "|---|" + "---:|" * len(names)]

    def row(label: str, cells: list[str]) -> None:
        lines.append(f"| {label} | " + " | ".join(cells) + " |")

    def ns(m: dict[str, float], key: str, reads: str = "kept_steps") -> float:
        """The phase's ns per robot-step, less its counter read (one per step, or per log sample), over the
        robot-steps kept (a log sample's: its share of the robot-steps between log samples kept)."""
        work = m["kept"] if reads != "samples" else m["log_work"] * m["log_kept"]
        return (m[key] - (lap * m[reads] if reads else 0.0)) / tsc / work

    labels = [label for label, _ in _phases()]
    cols = list(columns.values())
    for label in labels:  # the hooks are a difference of two timed phases: their reads cancel
        row(label, [f"{ns(m, label, '' if label == HOOKS else 'kept_steps'):.1f}" for m in cols])
    total = [sum(ns(m, k, "" if k == HOOKS else "kept_steps") for k in labels) for m in cols]
    row("**sum of the phases**", [f"**{t:.1f}**" for t in total])
    row("**engine, uninstrumented**", [f"**{1e9 * m['engine_s'] / m['work']:.1f}**" for m in cols])
    row(
        "engine, lowest-highest of the repetitions",
        [f"{1e9 * m['engine_lo'] / m['work']:.1f}-{1e9 * m['engine_hi'] / m['work']:.1f}" for m in cols],
    )
    engine = [1e9 * m["engine_s"] / m["work"] for m in cols]
    row("sum / engine", [f"{t / e:.2f}" for t, e in zip(total, engine, strict=True)])
    row(
        "profiling copy, whole (its overhead)",
        [f"{1e9 * m['profiled_s'] / m['work']:.1f} (x{m['profiled_s'] / m['engine_s']:.2f})" for m in cols],
    )
    row("counter reads (subtracted above)", [f"{READS_PER_STEP * lap / tsc / m['mean_n']:.1f}" for m in cols])
    row("log (datasets)", [f"{ns(m, 'log', 'samples'):.1f}" for m in cols])
    row("F_g every 10th step (datasets)", [f"{ns(m, 'F_g', 'samples'):.1f}" for m in cols])
    row("steps dropped (interrupted)", [f"{100 * m['dropped']:.2f} %" for m in cols])
    row("neighbours per robot", [f"{m['neighbours']:.2f}" for m in columns.values()])
    row("decisions per robot-step", [f"{100 * m['decisions'] / m['work']:.1f} %" for m in columns.values()])
    return lines


def cpu_name() -> str:
    """The CPU's model name (``/proc/cpuinfo``), else the platform's word for it."""
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as fh:
            for line in fh:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--cases", nargs="+", default=["A", "B1", "B2", "C", "Disp"])
    p.add_argument("--runs", type=int, default=48, help="runs per batch (default 48)")
    p.add_argument("--repeat", type=int, default=3, help="repetitions, median kept (default 3)")
    p.add_argument("--train-runs", type=int, default=500, help="training runs of the PR-based policy (500)")
    p.add_argument("--duration", type=float, default=None, help="simulated seconds (default: the case's T)")
    p.add_argument("--policy", action="append", default=[], metavar="CASE=FILE", help="learned policy file")
    p.add_argument("--skip-learned", action="store_true", help="random policies only")
    p.add_argument("--markdown", metavar="FILE", help="also write the table to FILE")
    args = p.parse_args()
    if platform.machine().lower() not in ("x86_64", "amd64"):
        print(f"bench_phases: needs an x86-64 time-stamp counter; this machine is {platform.machine()}")
        return 2
    for opt in ("runs", "repeat", "train_runs"):
        if getattr(args, opt) < 1:
            p.error(f"--{opt.replace('_', '-')} {getattr(args, opt)}: expected at least 1")
    files = {}
    for spec in args.policy:
        name, sep, path = spec.partition("=")
        if not sep or not path:
            p.error(f"--policy {spec!r}: expected CASE=FILE")
        files[name] = path
    numba.set_num_threads(1)
    from swarmkit.cases import get_case, load_case_modules
    from swarmkit.policy import read_policy

    if "Disp" in args.cases:
        load_case_modules([DISPERSION])
    tsc = tsc_per_ns()
    lap = lap_cycles()
    columns: dict[str, dict[str, float]] = {}
    notes = []
    for name in args.cases:
        case = get_case(name)
        T = float(case.duration if args.duration is None else args.duration)
        policies: list[tuple[str, np.ndarray | None, str]] = [("random", None, "random policies")]
        if not args.skip_learned:
            t0 = time.perf_counter()
            pol, how = pr_policy(case, args.train_runs)
            policies.append(("PR", pol, f"{how}, built in {time.perf_counter() - t0:.0f} s"))
        if name in files:
            doc = read_policy(files[name], case)
            meta = doc.metadata
            evolved = str(meta.get("source", "")).startswith("evolution")
            tag = f"evolved g{meta.get('generation', '?')}" if evolved else "file"
            fit = f" (F_g {meta['fitness']:.3g})" if "fitness" in meta else ""
            how = f"policy file {files[name]}{fit}"
            policies.append((tag, np.asarray(doc.matrix), how))
        for tag, pol, how in policies:
            m = profile(case, pol, args.runs, args.repeat, T)
            columns[f"{name} {tag}"] = m
            notes.append(f"{name} {tag}: {how}")
            print(
                f"{name:>4} {tag:>12}: engine {1e9 * m['engine_s'] / m['work']:.1f} ns/robot-step, "
                f"{m['neighbours']:.2f} neighbours per robot ({how})",
                flush=True,
            )
    load = os.getloadavg()
    head = (
        f"Where a step's time goes (ns per robot-step; 1 thread, U{{{ROBOTS[0]}..{ROBOTS[1]}}} robots, "
        f"{args.runs} runs, T = {'the case' if args.duration is None else args.duration}, square20, "
        f"trig_resync {TRIG_RESYNC}, median of {args.repeat}; TSC {tsc:.3f} GHz, counter read "
        f"{lap:.0f} cycles; {cpu_name()}, {os.cpu_count()} CPUs, load average "
        f"{load[0]:.1f} {load[1]:.1f} {load[2]:.1f})"
    )
    lines = table(columns, tsc, lap)
    print(head)
    print("\n".join(lines))
    for n in notes:
        print(f"  {n}")
    if args.markdown:
        with open(args.markdown, "w", encoding="utf-8") as fh:
            fh.write(head + "\n\n" + "\n".join(lines) + "\n\n" + "\n".join(f"- {n}" for n in notes) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
