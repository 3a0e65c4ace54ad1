"""What would a controller vectorised over lanes buy? A prototype for case A, measured against the scalar
engine and the lanes engine of today, side by side.

Run: ``python benchmarks/study_lanes_controller.py`` (options: ``--runs``, ``--repeat``, ``--train-runs``;
a few minutes, most of it compiling). Not an engine: a measurement for the lanes engine's next stage
(docs/performance.md, "The lanes engine").

The prototype is the lanes engine's own loop (:mod:`swarmkit.sim.loop_lanes`, composed for case A as the
engine composes it) with its per-lane controller call replaced by a hand-written lane form of the
aggregation behaviour's generated ``control`` (``swarmkit.controllers.aggregation``), in four passes:

1. lanes, branch-free: each robot's local state min(neighbours, 7) and whether it decides (its state changed
   or its timer fired);
2. scalar, one lane at a time, only the robots that decide: the transition count, the draw from the policy
   row and the behaviour's own ``act`` (the generated part, unchanged);
3. lanes: the timer, the held motion plus the lattice term into the reference, and a flag where the bounce
   probe can meet a wall (the robot's wall cell lists one, or it is outside the grid);
4. scalar, only the flagged robots: the probe, and on a hit the redirection draw.

So a run's draws come in another order than the scalar engine's within a step (decisions first, then
bounces): the bits differ, the statistics must not, and the script prints both engines' mean F_g with
Welch's t. Conditions as ``bench_lanes.py``: one thread, 500 runs of U{10..19} robots, T, square20, fitness
only, random and PR-based policies; ns per robot-step, median of ``--repeat``, the engines alternating.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time

import numba
import numpy as np

sys.path.insert(0, __file__.rsplit("/", 1)[0])
from bench_lanes import time_engine, welch  # noqa: E402
from bench_phases import _specs, cpu_name, pr_policy  # noqa: E402

_CONTROL_A = """

import sys as _sys
from swarmkit.sim.codegen_helpers import _sk_draw, _sk_uniform, _hits, _cross

_BM = _sys.modules[control.py_func.__module__]
_part_act = _BM._part_act


@nb.njit(inline="always", **_JIT)
def control_lanes_A(n, L, FL, IL, cnt, lgx, lgy, cell, ref, runs, B, params, dec, stv):
    ST = IL[0]
    MOVING = IL[1]
    TIMER = IL[2]
    ACTION = IL[3]
    X = FL[0]
    Y = FL[1]
    H0 = FL[7]
    H1 = FL[8]
    period = int(params[0])
    top = B.policy.shape[2] - 1
    env = B.policy.shape[3]
    for i in range(n):
        for l in range(L):
            st = min(cnt[i, l], top)
            stv[i, l] = st
            dec[i, l] = (st != ST[i, l]) | (TIMER[i, l] == 1)
    for l in range(L):
        r = runs[l]
        policy = B.policy[r]
        counts = B.counts[r]
        stats = B.stats[r]
        rng = B.rng[r]
        rcounts = B.rcounts[r]
        Il = IL[:, :, l]
        Fl = FL[:, :, l]
        cl = cnt[:, l]
        for i in range(n):
            if dec[i, l]:
                st = stv[i, l]
                af = ACTION[i, l] if MOVING[i, l] != 0 else env
                K.transition(i, st, af, Il, counts, stats, rcounts)
                a = _sk_draw(rng, policy, i, st)
                m0, m1 = _part_act(i, a, Il[3], cl, Fl[7], Fl[8], Il[1], params, policy, rng, stats)
                H0[i, l] = m0
                H1[i, l] = m1
                ACTION[i, l] = a
                MOVING[i, l] = 1 if a >= 0 else 0
    for i in range(n):
        for l in range(L):
            t = TIMER[i, l]
            TIMER[i, l] = 1 if t > period - 1 else t + 1
            a0 = cell[0, i, l]
            dec[i, l] = (a0 < 0) | (cell[1, i, l] > a0)
            ref[0, i, l] = lgx[i, l] + H0[i, l]
            ref[1, i, l] = lgy[i, l] + H1[i, l]
    for l in range(L):
        r = runs[l]
        walls = B.walls[r]
        n_walls = B.n_walls[r]
        cidx = B.cidx[r]
        rng = B.rng[r]
        for i in range(n):
            if dec[i, l]:
                x = X[i, l]
                y = Y[i, l]
                vx = H0[i, l]
                vy = H1[i, l]
                mag = math.sqrt(vx * vx + vy * vy)
                if mag > 0.0:
                    ex = K.BOUNCE_PROBE * vx / mag
                    ey = K.BOUNCE_PROBE * vy / mag
                else:
                    ex = K.BOUNCE_PROBE
                    ey = 0.0
                a0 = cell[0, i, l]
                hit = False
                if a0 < 0:
                    hit = _hits(x, y, x + ex, y + ey, walls, n_walls)
                else:
                    for kw in range(a0, cell[1, i, l]):
                        w = walls[cidx[kw]]
                        if _cross(x, y, x + ex, y + ey, w[0], w[1], w[2], w[3]):
                            hit = True
                            break
                if hit:
                    theta = K.TWO_PI * _sk_uniform(rng)
                    vx = mag * math.cos(theta)
                    vy = mag * math.sin(theta)
                    H0[i, l] = vx
                    H1[i, l] = vy
                    MOVING[i, l] = 0
                    ref[0, i, l] = lgx[i, l] + vx
                    ref[1, i, l] = lgy[i, l] + vy
"""

#: The per-lane controller block of loop_lanes.lanes_core that the prototype replaces (up to its lap).
_START = "        for l in range(L):\n            r = runs[l]\n            Fl = FL[:, :, l]\n"
_END = "            if PROFILE:\n                t = K.lap(prof, K.P_CONTROL, t)\n"
_CALL = (
    "        control_lanes_A(n, L, FL, IL, cnt, lgx, lgy, cell, ref, runs, B, params, flag, sensed)\n"
    "        if PROFILE:\n            t = K.lap(prof, K.P_CONTROL, t)\n"
)


def prototype(case):
    """The lanes kernel of case A with the lane-form controller (module docstring)."""
    from pathlib import Path

    from swarmkit.sim import compose

    text = (Path(compose.__file__).parent / "loop_lanes.py").read_text()
    a = text.index(_START)
    b = text.index(_END, a) + len(_END)
    text = text[:a] + _CALL + text[b:] + _CONTROL_A
    name = compose.kernel_name(case.controller, case.fitness, lanes=True) + "_study_controller"
    compose._BOUND[name] = compose._parts(case.controller, case.fitness)
    return compose.load_generated(name, text)


def time_prototype(case, runs, module) -> tuple[float, np.ndarray]:
    from swarmkit.sim.engine import Batch
    from swarmkit.sim.lanes import groups

    batch = Batch(case, runs, case.duration, log=False, trig_resync=20, engine="lanes")
    c0 = time.process_time()
    module.advance_lanes(
        batch.n_steps, 0, batch._resync, batch._params, batch.arrays, False, *groups(batch.n_robots)
    )
    cpu = time.process_time() - c0
    batch.step = batch.n_steps
    return cpu, batch.fitness()


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=500)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--train-runs", type=int, default=500)
    args = parser.parse_args()
    numba.set_num_threads(1)
    from swarmkit.cases import get_case

    case = get_case("A")
    module = prototype(case)
    print(f"case A, 1 thread, {args.runs} runs of U{{10..19}} robots, T 200 s, median of {args.repeat}")
    print(cpu_name())
    print(
        "| policy | scalar ns | lanes ns | lanes + lane-form controller ns | x scalar "
        "| mean F_g scalar / prototype | Welch t |"
    )
    print("|---|---:|---:|---:|---:|---|---:|")
    for label, pol in (("random", None), ("PR", pr_policy(case, args.train_runs)[0])):
        runs = _specs(case, args.runs, pol)
        time_engine(case, runs[:2], "scalar")
        time_engine(case, runs[:2], "lanes")
        time_prototype(case, runs[:2], module)
        t: dict[str, list[float]] = {"scalar": [], "lanes": [], "proto": []}
        for _ in range(args.repeat):
            s, fs = time_engine(case, runs, "scalar")
            t["scalar"].append(s)
            s, _f = time_engine(case, runs, "lanes")
            t["lanes"].append(s)
            s, fp = time_prototype(case, runs, module)
            t["proto"].append(s)
        work = sum(r.n_robots for r in runs) * int(round(case.duration * 20))
        ns = {k: 1e9 * statistics.median(v) / work for k, v in t.items()}
        print(
            f"| {label} | {ns['scalar']:.1f} | {ns['lanes']:.1f} | {ns['proto']:.1f} | "
            f"x{ns['scalar'] / ns['proto']:.2f} | {fs.mean():.4g} / {fp.mean():.4g} | {welch(fs, fp):+.2f} |",
            flush=True,
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
