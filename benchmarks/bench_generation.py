"""Where an evolution generation's time goes outside the engine (issue 35, item 4), per case and variant.

Run: ``python benchmarks/bench_generation.py [--cases A B1 B2 C] [--generations 4] [--repeat 3]
[--baseline REF]``.

Each measurement is a child process that runs the real evolution (:func:`swarmkit.evolution.loop.start`,
then ``--generations`` calls of :func:`swarmkit.evolution.loop.step`) at paper scale: population 100 x 5
runs of U{10..19} robots, the case's T, square20, one numba thread, ``trig_resync`` 20: the main job's
evolutions. The first generation is not timed (the hybrid's first S_des and optimiser calls compile, once
per process). Timers (CPU time of the process, so that another tenant's load on a shared machine counts less)
wrap the parts by name, over the generations after the initial population:

- *plan*: the runs' specs (:meth:`swarmkit.evolution.evaluation.Simulator.specs`: seeds, swarm sizes);
- *set-up*: the engine's arrays, spawn points and controllers' start (:func:`swarmkit.sim.layout.allocate`);
- *engine*: the simulation itself (:meth:`swarmkit.sim.engine.Batch.advance`);
- *results*: F_g, counts and histograms read back (:func:`swarmkit.sim.fitness.fitness_result`);
- *hybrid add* and *hybrid policy*: the model-based variant's Model 1 and Model 2 updates, and S_des with
  the PageRank optimiser (:class:`swarmkit.evolution.hybrid.HybridModels`);
- *rest*: the generation's time not in any of these (variation, Model 1's samples, bookkeeping).

With ``--baseline REF`` the same children run the code of git revision ``REF`` (its ``src/``, as
``bench_sim.py --baseline`` does), alternating with this tree's, and each part's figure is the best of
``--repeat``. Both trees simulate the same runs, so the two engines' times should agree: where they do not,
read the machine's noise from them.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from bench_sim import _baseline_src  # noqa: E402

PARTS = ("plan", "set-up", "engine", "results", "hybrid add", "hybrid policy")

_CHILD = r"""
import collections, functools, json, sys, time
import swarmkit.evolution.evaluation as EV
import swarmkit.evolution.hybrid as H
import swarmkit.evolution.loop as LO
import swarmkit.sim.engine as E
import swarmkit.sim.fitness as SF
import swarmkit.sim.layout as LY
from swarmkit.cases import get_case
from swarmkit.evolution import EvolutionSettings, Simulator, new_state

case_name, variant, generations, population = sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4])
T = collections.defaultdict(float)
on = [False]

def wrap(owner, name, key):
    f = getattr(owner, name)
    @functools.wraps(f)
    def g(*a, **k):
        t = time.process_time()
        try:
            return f(*a, **k)
        finally:
            if on[0]:
                T[key] += time.process_time() - t
    setattr(owner, name, g)
    return g

E.allocate = wrap(LY, "allocate", "set-up")
wrap(EV.Simulator, "specs", "plan")
wrap(E.Batch, "advance", "engine")
wrap(SF, "fitness_result", "results")
wrap(H.HybridModels, "add", "hybrid add")
wrap(H.HybridModels, "policy", "hybrid policy")
case = get_case(case_name)
settings = EvolutionSettings(variant=variant, population=population, root_seed=0, rep=0)
sim = Simulator(case, settings)
state = new_state(case, settings)
LO.start(state, sim)
LO.step(state, sim)  # a first generation untimed: the hybrid's first S_des and optimiser calls compile
on[0] = True
t = time.process_time()
for _ in range(generations):
    LO.step(state, sim)
T["generation"] = time.process_time() - t
print(json.dumps({k: 1e3 * v / generations for k, v in T.items()}))
"""


def child(case: str, variant: str, generations: int, population: int, src: str | None) -> dict[str, float]:
    """ms of CPU per generation, per part, of one child process (``src``: a baseline's source tree)."""
    env = dict(os.environ, NUMBA_NUM_THREADS="1")
    env.pop("SWARMKIT_ENGINE", None)
    if src is not None:
        env["PYTHONPATH"] = src + os.pathsep + env.get("PYTHONPATH", "")
        env.pop("SWARMKIT_CASE_MODULES", None)
    argv = [sys.executable, "-c", _CHILD, case, variant, str(generations), str(population)]
    proc = subprocess.run(argv, env=env, capture_output=True, text=True, check=False)
    if proc.returncode != 0:
        tree = "this tree" if src is None else f"the baseline's tree ({src})"
        raise SystemExit(
            f"bench_generation: {case} {variant} failed in {tree} (exit {proc.returncode}); its last "
            f"lines:\n{proc.stderr.strip()[-2000:]}"
        )
    return json.loads(proc.stdout.splitlines()[-1])


def best(samples: list[dict[str, float]]) -> dict[str, float]:
    keys = {k for s in samples for k in s}
    return {k: min(s.get(k, 0.0) for s in samples) for k in keys}


def outside(t: dict[str, float]) -> float:
    return t["generation"] - t.get("engine", 0.0)


def row(label: str, t: dict[str, float]) -> str:
    rest = t["generation"] - sum(t.get(p, 0.0) for p in PARTS)
    cells = [f"{t.get(p, 0.0):.0f}" for p in PARTS] + [f"{rest:.0f}", f"{t['generation']:.0f}"]
    share = outside(t) / t["generation"]
    return f"| {label} | " + " | ".join(cells) + f" | {outside(t):.0f} ({100 * share:.0f} %) |"


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument(
        "--cases", nargs="+", default=["A", "B1", "B2", "C"], help="cases (default: the paper's four)"
    )
    ap.add_argument(
        "--variants",
        nargs="+",
        default=["standard", "model-based"],
        choices=["standard", "model-based"],
        help="evolution variants (default: both)",
    )
    ap.add_argument("--generations", type=int, default=4, help="generations timed per child (default 4)")
    ap.add_argument("--repeat", type=int, default=3, help="children per tree; best of (default 3)")
    ap.add_argument("--population", type=int, default=100, help="individuals (default 100: the paper's)")
    ap.add_argument("--baseline", metavar="REF", help="also measure git revision REF, alternating")
    args = ap.parse_args()
    from swarmkit.cases import get_case
    from swarmkit.errors import SwarmkitError

    for case in args.cases:  # a typo is named before any child starts
        try:
            get_case(case)
        except SwarmkitError as err:
            ap.error(str(err))
    base_src = _baseline_src(args.baseline) if args.baseline else None
    from bench_phases import cpu_name

    print(
        f"ms of CPU per generation (1 thread, {args.population} x 5 runs of U{{10..19}}, T, square20, "
        f"trig_resync 20; "
        f"best of {args.repeat} children of {args.generations} generations; {cpu_name()}, "
        f"load average {' '.join(f'{x:.1f}' for x in os.getloadavg())})"
    )
    print()
    print("| case, variant, tree | " + " | ".join(PARTS) + " | rest | generation | outside the engine |")
    print("|---|" + "---:|" * (len(PARTS) + 3))
    summary = []
    for case in args.cases:
        for variant in args.variants:
            ours, theirs = [], []
            for _ in range(args.repeat):
                ours.append(child(case, variant, args.generations, args.population, None))
                if base_src is not None:
                    theirs.append(child(case, variant, args.generations, args.population, base_src))
            b_ours = best(ours)
            print(row(f"{case} {variant}", b_ours), flush=True)
            if base_src is not None:
                b_theirs = best(theirs)
                print(row(f"{case} {variant}, {args.baseline}", b_theirs), flush=True)
                summary.append(
                    f"{case} {variant}: outside the engine {outside(b_theirs):.0f} -> "
                    f"{outside(b_ours):.0f} ms "
                    f"(x{outside(b_theirs) / outside(b_ours):.2f}); generation "
                    f"x{b_theirs['generation'] / b_ours['generation']:.2f}; engine "
                    f"x{b_theirs['engine'] / b_ours['engine']:.2f} (same runs: noise)"
                )
    for line in summary:
        print(line)
    return 0


if __name__ == "__main__":
    sys.exit(main())
