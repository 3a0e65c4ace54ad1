"""Benchmark of the batched engine (swarmkit.sim.engine): throughput per case and JIT compile time.

Run: ``python benchmarks/bench_sim.py`` (options: ``--runs``, ``--repeat``, ``--skip-compile``,
``--baseline REF``, ``--evo-only``, ``--engine lanes``: the lanes engine in the evolution conditions, against
a baseline revision's scalar engine; give it ``--evo-runs 500``, a generation, so that its lanes fill).

B-evo also shows the engine's optional heading rotation (``trig_resync=20``, bits-changing: without the
option the engine takes the exact path; the evolutions use 20, ``evolution.trig_resync``, so that line is
theirs; with ``--baseline`` it has the baseline's figure with the same option beside it, unless the
revision has no such option).

Evolution conditions (B-evo, the figure the evolution's wall time depends on): the fitness-only path
(:func:`swarmkit.sim.fitness.simulate_fitness`, i.e. ``Batch(..., log=False)``), one thread, swarm sizes
U{10..19} drawn per run, random policies, T = the case's duration (A/B 200 s, C 500 s), square20; robot-steps
per CPU-second of the child process that runs it (``time.process_time``), best of ``--repeat``, with the ratio
to the issue's targets (A >= 4e7, B1/B2 >= 2.5e7, C >= 2e7). ``--baseline REF`` also measures the code of git
revision REF (``git archive`` of its ``src/`` into a temporary folder, its own numba cache) in alternating
child processes, so both figures see the same machine load, and prints the speed-up.

Throughput: one thread (``numba.set_num_threads(1)``), 30 robots, 200 s simulated, logging on, random
policies as the training data uses, arena square20, several runs per batch so the figure is steady. The
figure is robot-steps per second of :meth:`Batch.advance` (the compiled call, wall clock), best of
``--repeat``. Beside it: the same per CPU-second of this process (``time.process_time``; on a machine shared
with other jobs the wall clock also counts time the thread was not running), and the wall-clock figure
including the Batch set-up (spawning, wall grid, allocation).

Compile time: a child process with an empty ``NUMBA_CACHE_DIR`` compiles every kernel (first call in a
fresh process); a second child with the same cache folder shows what is left once the cache is warm.

End to end: ``swarmkit simulate <case> --runs 500`` in a child process (all cores, Parquet writing
included): wall time, the child's peak RSS (``RUSAGE_CHILDREN``) and CPU time.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time

TARGETS = {"A": 2e7, "B1": 1e7, "B2": 1e7, "C": 1e7}
EVO_TARGETS = {"A": 4e7, "B1": 2.5e7, "B2": 2.5e7, "C": 2e7}
EVO_ROBOTS = (10, 19)
TRIG_RESYNC = 20  # the engine's optional heading rotation, exact cos/sin every 20 steps (1 s)

_EVO_CHILD = """
import inspect, json, sys, time
import numba
import numpy as np
numba.set_num_threads(1)
from swarmkit.cases import get_case
from swarmkit.seeding import rng, run_seed, run_streams
from swarmkit.sim.arenas import square
from swarmkit.sim.engine import Batch, RunSpec
n_runs, lo, hi, resync = int(sys.argv[1]), int(sys.argv[2]), int(sys.argv[3]), int(sys.argv[5])
kw = {"trig_resync": resync} if resync > 1 else {}  # older revisions have no such option
if kw and "trig_resync" not in inspect.signature(Batch).parameters:
    print(json.dumps({})); sys.exit(0)
out = {}
for name in sys.argv[4].split(","):
    try:
        case = get_case(name)
    except Exception as exc:  # a revision that cannot load this case (a plugin on a newer API)
        out[name] = None
        print(f"bench_sim child: case {name}: {exc}", file=sys.stderr)
        continue
    arena = square(20.0, "square20")
    runs = []
    for i in range(n_runs):
        streams = run_streams(run_seed(2024, name, "bench-evo", i))
        n = int(rng(streams["swarm_size"]).integers(lo, hi + 1))
        pol = np.asarray(case.random_policy(rng(streams["policy"])))
        runs.append(RunSpec(n, pol, arena, run_seed(2024, name, "bench-evo", i)))
    Batch(case, runs[:1], 1.0, log=False, **kw).advance()  # compiled kernels loaded outside the timing
    batch = Batch(case, runs, case.duration, log=False, **kw)
    c0 = time.process_time()
    batch.advance()
    cpu = time.process_time() - c0
    work = sum(r.n_robots for r in runs) * batch.n_steps
    out[name] = [work / cpu, float(np.mean(batch.fitness()))]
print(json.dumps(out))
"""


def _baseline_src(ref: str) -> str:
    """``src/`` of git revision ``ref`` in a temporary folder (reused per commit: its numba cache too)."""
    import tarfile

    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    sha = subprocess.run(
        ["git", "rev-parse", ref], cwd=root, capture_output=True, text=True, check=True
    ).stdout.strip()
    dest = os.path.join(tempfile.gettempdir(), f"swarmkit-baseline-{sha[:12]}")
    if not os.path.isdir(os.path.join(dest, "src")):
        tmp = dest + f".part{os.getpid()}"
        os.makedirs(tmp, exist_ok=True)
        archive = subprocess.run(["git", "archive", sha, "src"], cwd=root, capture_output=True, check=True)
        with tarfile.open(fileobj=__import__("io").BytesIO(archive.stdout)) as tar:
            tar.extractall(tmp, filter="data")
        os.replace(tmp, dest)
    return os.path.join(dest, "src")


def evo_throughput(
    cases: str, n_runs: int, src: str | None = None, resync: int = 1, engine: str | None = None
) -> dict[str, tuple[float, float]]:
    """{case: (robot-steps per CPU-second, mean F_g)} under evolution conditions, in a child process
    (``src``: put that source tree first on the path, for a baseline, which runs its default engine;
    ``resync`` > 1: the engine's ``trig_resync`` option, bits-changing; ``engine``: ``$SWARMKIT_ENGINE``
    of this tree's child, :mod:`swarmkit.sim.lanes`)."""
    import json

    env = dict(os.environ)
    env.pop("SWARMKIT_ENGINE", None)
    if engine is not None and src is None:
        env["SWARMKIT_ENGINE"] = engine
    if src is not None:
        env["PYTHONPATH"] = src + os.pathsep + env.get("PYTHONPATH", "")
        # a baseline revision loads the paper's cases only: a case module written on a newer API would
        # stop its registry for every case
        env.pop("SWARMKIT_CASE_MODULES", None)
    argv = [sys.executable, "-c", _EVO_CHILD, str(n_runs), *map(str, EVO_ROBOTS), cases, str(resync)]
    proc = subprocess.run(argv, env=env, capture_output=True, text=True, check=True)
    return {k: (v[0], v[1]) for k, v in json.loads(proc.stdout.splitlines()[-1]).items() if v is not None}


def report_evo(cases: str, n_runs: int, repeat: int, baseline: str | None, engine: str | None = None) -> None:
    """Print B-evo lines: best of ``repeat`` child runs, alternating with the baseline's if asked
    (``engine``: this tree's engine; the baseline runs its own default, the scalar engine)."""
    base_src = _baseline_src(baseline) if baseline else None
    best: dict[str, float] = {}
    best_base: dict[str, float] = {}
    best_rot: dict[str, float] = {}
    best_base_rot: dict[str, float] = {}
    fit: dict[str, tuple[float, float]] = {}
    for _ in range(repeat):
        for k, (v, _f) in evo_throughput(cases, n_runs, resync=TRIG_RESYNC, engine=engine).items():
            best_rot[k] = max(best_rot.get(k, 0.0), v)
        if base_src is not None:
            for k, (v, _f) in evo_throughput(cases, n_runs, base_src, resync=TRIG_RESYNC).items():
                best_base_rot[k] = max(best_base_rot.get(k, 0.0), v)
            for k, (v, f) in evo_throughput(cases, n_runs, base_src).items():
                best_base[k] = max(best_base.get(k, 0.0), v)
                fit[k] = (f, fit.get(k, (f, f))[1])
        for k, (v, f) in evo_throughput(cases, n_runs, engine=engine).items():
            best[k] = max(best.get(k, 0.0), v)
            fit[k] = (fit.get(k, (f, f))[0], f)
    lo, hi = EVO_ROBOTS
    print(
        f"engine throughput, evolution conditions: fitness-only, 1 thread, U{{{lo}..{hi}}} robots, "
        f"T = case duration, square20, {n_runs} runs per batch, per CPU-second, best of {repeat}; "
        f"engine {engine or 'scalar'}"
    )
    for name in cases.split(","):
        if name not in best:
            print(f"B-evo {name:>2}: the case did not load (above)")
            continue
        v = best[name]
        line = f"B-evo {name:>2}: {v:.3g} robot-steps/s/core ({_against(name, v, EVO_TARGETS, best)})"
        if base_src is not None and name not in best_base:
            line += f"; baseline {baseline} cannot run this case"
        elif base_src is not None:
            target = EVO_TARGETS.get(name, best.get("A", v))
            b = best_base[name]
            same = "same" if fit[name][0] == fit[name][1] else "DIFFERENT"
            line += (
                f"; baseline {baseline} {b:.3g} (ratio {b / target:.2f}); speed-up x{v / b:.2f}; "
                f"mean F_g {same} ({fit[name][1]:.6g})"
            )
        print(line)
    for name in cases.split(","):
        if name in best_rot and name in best and name not in ("A",):  # A has no headings: no change there
            v = best_rot[name]
            target = EVO_TARGETS.get(name, best.get("A", v))
            line = (
                f"B-evo {name:>2} with trig_resync={TRIG_RESYNC} (the evolutions' default; bits change, "
                f"statistics do not): {v:.3g} "
                f"robot-steps/s/core (ratio {v / target:.2f}, {'met' if v >= target else 'NOT met'}); "
                f"x{v / best[name]:.2f} over the exact path"
            )
            if name in best_base_rot:  # a baseline without the option ran its exact path: no line then
                b = best_base_rot[name]
                line += f"; baseline {baseline} with it {b:.3g}, speed-up x{v / b:.2f}"
            print(line)


def _against(name: str, v: float, targets: dict[str, float], measured: dict[str, float]) -> str:
    """The figure against its target, or, for a case with none (a plugin), against case A's."""
    if name in targets:
        t = targets[name]
        return f"target >= {t:.1e}, ratio {v / t:.2f}, {'met' if v >= t else 'NOT met'}"
    if "A" in measured:
        return f"no target (not a paper case); x{v / measured['A']:.2f} case A's"
    return "no target (not a paper case; add A to --cases to compare)"


def _specs(case_name: str, n_runs: int, n_robots: int):
    import numpy as np

    from swarmkit.cases import get_case
    from swarmkit.seeding import rng, run_seed, run_streams
    from swarmkit.sim.arenas import square
    from swarmkit.sim.engine import RunSpec

    case = get_case(case_name)
    arena = square(20.0, "square20")
    runs = []
    for i in range(n_runs):
        seq = run_seed(2024, case_name, "bench", i)
        policy = case.random_policy(rng(run_streams(seq)["policy"]))
        runs.append(RunSpec(n_robots=n_robots, policy=np.asarray(policy), arena=arena, seed=seq))
    return case, runs


def throughput(case_name: str, n_runs: int, repeat: int, n_robots: int = 30, duration: float = 200.0):
    """Robot-steps/s of advance (wall clock), including the set-up (wall clock), and of advance per CPU
    second of this process (a fairer figure on a machine shared with other jobs); best of ``repeat``."""
    from swarmkit.sim.engine import Batch

    case, runs = _specs(case_name, n_runs, n_robots)
    Batch(case, runs[:1], 1.0).advance()  # load the compiled kernels outside the timing
    best_adv = best_all = best_cpu = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        batch = Batch(case, runs, duration, log=True)
        t1 = time.perf_counter()
        c1 = time.process_time()
        batch.advance()
        c2 = time.process_time()
        t2 = time.perf_counter()
        best_adv = min(best_adv, t2 - t1)
        best_all = min(best_all, t2 - t0)
        best_cpu = min(best_cpu, c2 - c1)
    work = n_runs * n_robots * batch.n_steps
    return work / best_adv, work / best_all, work / best_cpu


_CHILD = """
import time
t0 = time.perf_counter()
import numpy as np
from swarmkit.cases import get_case
from swarmkit.seeding import run_seed
from swarmkit.sim.arenas import square
from swarmkit.sim.engine import Batch, RunSpec
t1 = time.perf_counter()
for name in ("A", "B1", "B2", "C"):
    case = get_case(name)
    pol = case.random_policy(np.random.default_rng(0))
    Batch(case, [RunSpec(3, pol, square(20.0), run_seed(0, name, "jit", 0))], 1.0).advance()
t2 = time.perf_counter()
print(f"{t1 - t0:.3f} {t2 - t1:.3f}")
"""


def compile_times() -> tuple[tuple[float, float], tuple[float, float]]:
    """(import s, first-calls s) in a fresh process with an empty cache, then again with the cache warm."""
    out = []
    with tempfile.TemporaryDirectory(prefix="swarmkit-numba-cache-") as cache:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache)
        for _ in range(2):
            proc = subprocess.run(
                [sys.executable, "-c", _CHILD], env=env, capture_output=True, text=True, check=True
            )
            imp, first = (float(v) for v in proc.stdout.split())
            out.append((imp, first))
    return out[0], out[1]


_E2E_TARGET_S = 20.0
_E2E_TARGET_GIB = 2.0

_E2E_WRAPPER = """
import resource, subprocess, sys, time
t0 = time.perf_counter()
subprocess.run(sys.argv[1:], check=True)
wall = time.perf_counter() - t0
ru = resource.getrusage(resource.RUSAGE_CHILDREN)
print(f"{wall:.3f} {ru.ru_maxrss / 2**20:.4f} {ru.ru_utime + ru.ru_stime:.3f}")
"""


def end_to_end(case_name: str, runs: int = 500) -> tuple[float, float, float]:
    """Wall time [s], peak RSS [GiB] and CPU time [s] of ``swarmkit simulate <case> --runs 500``.

    Defaults of the command: swarm sizes 1..30 (C 1..20), T = the case's (200 s; C 500 s), square20, all
    cores, Parquet tables written to a temporary folder. The wrapper process waits for the command only, so
    its RUSAGE_CHILDREN peak is the command's own.
    """
    with tempfile.TemporaryDirectory(prefix="swarmkit-e2e-") as out:
        argv = [sys.executable, "-m", "swarmkit", "simulate", case_name, "--runs", str(runs)]
        argv += ["--out", os.path.join(out, case_name), "--no-progress"]
        proc = subprocess.run(
            [sys.executable, "-c", _E2E_WRAPPER, *argv], capture_output=True, text=True, check=True
        )
    wall, gib, cpu = (float(v) for v in proc.stdout.split()[-3:])
    return wall, gib, cpu


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=16, help="runs per batch (default 16)")
    parser.add_argument("--repeat", type=int, default=3, help="timed repetitions, best kept (default 3)")
    parser.add_argument("--skip-compile", action="store_true", help="skip the JIT compile-time measurement")
    parser.add_argument("--cases", default="A,B1,B2,C", help="comma-separated cases (default all)")
    parser.add_argument(
        "--case-module",
        action="append",
        default=[],
        help="a module or .py file that defines more cases (repeatable; as swarmkit --case-module)",
    )
    parser.add_argument("--evo-runs", type=int, default=128, help="runs per batch, evolution conditions")
    parser.add_argument(
        "--baseline", metavar="REF", help="also measure git revision REF (evolution conditions)"
    )
    parser.add_argument("--evo-only", action="store_true", help="only the evolution-conditions figures")
    parser.add_argument(
        "--engine",
        choices=("scalar", "lanes"),
        help="this tree's engine in the evolution conditions (default: scalar; $SWARMKIT_ENGINE is ignored)",
    )
    parser.add_argument(
        "--skip-e2e", action="store_true", help="skip the end-to-end `swarmkit simulate` timing"
    )
    args = parser.parse_args()
    if args.case_module:  # the child processes find the cases through the registry's variable
        from swarmkit.cases import export_case_modules

        export_case_modules(args.case_module)

    report_evo(args.cases, args.evo_runs, args.repeat, args.baseline, args.engine)
    if args.evo_only:
        return 0
    import numba

    numba.set_num_threads(1)
    print(f"engine throughput: 1 thread, 30 robots, 200 s, log on, square20, {args.runs} runs per batch")
    measured: dict[str, float] = {}
    for name in args.cases.split(","):
        adv, total, cpu = throughput(name, args.runs, args.repeat)
        measured[name] = adv
        print(
            f"B-sim {name:>2}: {adv:.3g} robot-steps/s ({_against(name, adv, TARGETS, measured)}); "
            f"per CPU-second {cpu:.3g}; with Batch set-up {total:.3g} robot-steps/s"
        )
    if not args.skip_compile:
        (imp0, first0), (imp1, first1) = compile_times()
        print(f"JIT, fresh process, empty cache: import {imp0:.2f} s, first calls (4 cases) {first0:.2f} s")
        print(f"JIT, second process, warm cache: import {imp1:.2f} s, first calls (4 cases) {first1:.2f} s")
    if not args.skip_e2e:
        print(
            "end to end: swarmkit simulate <case> --runs 500 "
            "(sizes 1..30, C 1..20; T 200 s, C 500 s; square20)"
        )
        for name in args.cases.split(","):
            wall, gib, cpu = end_to_end(name)
            print(
                f"B-e2e {name:>2}: {wall:.1f} s wall (target <= {_E2E_TARGET_S:.0f} s, ratio "
                f"{wall / _E2E_TARGET_S:.2f}), peak RSS {gib:.2f} GiB "
                f"(target <= {_E2E_TARGET_GIB:.0f}, ratio {gib / _E2E_TARGET_GIB:.2f}), CPU {cpu:.1f} s"
            )
    return 0


if __name__ == "__main__":
    sys.exit(main())
