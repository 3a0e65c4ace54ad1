"""Benchmark of the evolution (swarmkit.evolution): one paper-scale generation, the hybrid's overhead, the
projected wall time of a paper-scale standard evolution, and (``--compare``) standard against model-based on
a small budget.

Run: ``python benchmarks/bench_evolve.py`` (options below; ``--compare`` adds the small-budget experiment).

E1 One generation of the standard evolution at paper scale: population 100 x 5 runs of U{10..19} robots,
   T = the case's duration (A/B 200 s, C 500 s), square20, every run in one engine call (numba threads:
   ``--threads``, default ``config/config.yaml``'s ``evolution.threads``, 1: the main job runs each evolution
   on one thread, two side by side, so that is the setting whose figures count; with 2 the simulations
   halve and the hybrid's serial part does not, so its share grows).
   Measured with :func:`swarmkit.evolution.step` (variation + simulation + bookkeeping), the mean of
   ``--generations`` generations after the initial population; target <= 3 s per generation, cases A and B1.
   Beside the wall clock: this process's CPU time per generation divided by the threads (what the wall clock
   would be if both cores were ours alone; on a machine shared with other jobs the wall clock also counts
   time the threads were not running).
E2 One generation of the model-based hybrid: the same plus the runs' logs and counts, Model 1's pass over
   the new runs (``partial_fit``), Model 2's update, S_des, the PageRank optimiser (``--pr-method``: exact by
   default, or the original's GA 20 x 500) and the 5 runs of the model-based individual; the overhead is
   reported per part, in wall time and in CPU time per thread, against the target <= 25 % of a standard
   generation (issue 10 item 3). Both variants are measured in the same process, one after the other.
   Model 1's samples come from the engine's per-sample state histogram (no robot log); ``--samples-from
   both`` also measures the hybrid with them derived from the robot log (the code before), in the same
   process, so that the two can be compared on the same (shared, noisy) machine. E2' is the generation
   beside its offspring's own simulations (timed around the real call): what the hybrid adds, without the
   difference between the two variants' populations (after a generation their policies differ, and so does
   what simulating them costs).
E3 Paper-scale standard evolution: the measured per-generation wall time x generations (A 100, B1 300),
   i.e. a projection from the measured generations, not a measured full run.
E5 (``--trig-resync`` with several values) The initial population's evaluation per value: the same
   individuals and runs for every value (later generations' populations differ with the bits), so the
   engine's gain in the evolution's own runs.
E4 (``--compare``) Small budget, case A: ``--compare-generations`` generations of population
   ``--compare-population``, standard and model-based, over ``--compare-seeds`` reps; the mean over reps of
   the population's mean fitness per generation, and its average over the first generations.
"""

from __future__ import annotations

import argparse
import time

TARGET_GENERATION_S = 3.0
TARGET_OVERHEAD = 0.25  # the hybrid's overhead per generation, a fraction of a standard generation
TARGET_CASES = ("A", "B1")
PAPER_GENERATIONS = {"A": 100, "B1": 300, "B2": 300, "C": 100}


def _evolution(
    case_name: str, variant: str, population: int, seed: int, rep: int = 0, samples_from="histogram", **kw
):
    from swarmkit.cases import get_case
    from swarmkit.evolution import EvolutionSettings, Simulator, new_state

    case = get_case(case_name)
    settings = EvolutionSettings(variant=variant, population=population, root_seed=seed, rep=rep, **kw)
    sim = Simulator(case, settings, samples_from=samples_from)
    return case, settings, sim, new_state(case, settings)


def generation_times(
    case_name: str,
    variant: str,
    generations: int,
    threads: int,
    seed: int,
    samples_from: str = "histogram",
    **kw,
) -> dict:
    """Wall and CPU seconds per generation (mean of ``generations``), after the initial evaluation."""
    import numba

    from swarmkit.evolution import start, step

    numba.set_num_threads(threads)
    case, settings, sim, state = _evolution(case_name, variant, 100, seed, samples_from=samples_from, **kw)
    # warm the compiled kernels (and torch, for the hybrid) outside the timing
    sim.evaluate(state.genes[:2], 10**9, models=state.models is not None)
    t0, c0 = time.perf_counter(), time.process_time()
    start(state, sim)
    init_wall = time.perf_counter() - t0
    init_cpu = time.process_time() - c0
    # one unmeasured generation: the hybrid's PageRank/MDP optimisers compile on their first call, which
    # would otherwise be charged to whichever case is measured first (both variants skip it, alike)
    step(state, sim)
    steps0 = 0
    if state.models is not None:
        state.models.seconds = dict.fromkeys(state.models.seconds, 0.0)
        steps0 = state.models.model1.n_steps_
    walls, cpus = [], []
    # the offspring's own simulations (wall, CPU), timed around the real call: the rest of a generation is
    # what the variant adds to them (the populations of the two variants differ after the first generation,
    # and so does the cost of simulating them: policies that aggregate sense more neighbours)
    offspring = [0.0, 0.0]
    evaluate = sim.evaluate

    def timed(genes, first_run, *, models):
        t, c = time.perf_counter(), time.process_time()
        ev = evaluate(genes, first_run, models=models)
        if len(genes) > 1:
            offspring[0] += time.perf_counter() - t
            offspring[1] += time.process_time() - c
        return ev

    sim.evaluate = timed
    for _ in range(generations):
        t0, c0 = time.perf_counter(), time.process_time()
        step(state, sim)
        walls.append(time.perf_counter() - t0)
        cpus.append(time.process_time() - c0)
    out = {
        "wall": sum(walls) / len(walls),
        "cpu_per_thread": sum(cpus) / len(cpus) / threads,
        "init_wall": init_wall,
        "init_cpu_per_thread": init_cpu / threads,
        "walls": walls,
        "offspring_wall": offspring[0] / generations,
        "offspring_cpu_per_thread": offspring[1] / generations / threads,
        "mean_fitness": [row["mean"] for row in state.logbook],
    }
    if state.models is not None:
        out["parts"] = {k: v / generations for k, v in state.models.seconds.items()}
        out["model1_steps"] = (state.models.model1.n_steps_ - steps0) // generations
    return out


def _initial_line(name: str, tag: str, variant: str, times: dict, threads: int) -> None:
    print(
        f"E5 {name}{tag} {variant} initial population (the same 100 individuals and 500 runs for every "
        f"trig_resync): {times['init_wall']:.2f} s wall, CPU/{threads} {times['init_cpu_per_thread']:.2f} s",
        flush=True,
    )


def compare(generations: int, population: int, seeds: int, first: int, threads: int, root_seed: int) -> None:
    import numba
    import numpy as np

    from swarmkit.cases import get_case
    from swarmkit.evolution import EvolutionSettings, evolve

    numba.set_num_threads(threads)
    case = get_case("A")
    means = {}
    mb_rows: list = []
    for variant in ("standard", "model-based"):
        rows = []
        for rep in range(seeds):
            t0 = time.perf_counter()
            s = EvolutionSettings(
                variant=variant, generations=generations, population=population, root_seed=root_seed, rep=rep
            )
            res = evolve(case, s, progress=False)
            rows.append(res.logbook["mean"].to_numpy())
            if variant == "model-based":
                mb_rows.append(res.logbook["model_based_fitness"].to_numpy())
            curve = np.array2string(rows[-1], precision=3, max_line_width=200)
            took = time.perf_counter() - t0
            print(
                f"  {variant:11s} rep {rep}: mean fitness per generation {curve} ({took:.0f} s)", flush=True
            )
        means[variant] = np.mean(rows, axis=0)
    diff = means["model-based"] - means["standard"]
    for variant, m in means.items():
        curve = np.array2string(m, precision=3, max_line_width=200)
        print(f"E4 A {variant:11s} mean over {seeds} reps: {curve}")
    curve = np.array2string(np.mean(mb_rows, axis=0), precision=3, max_line_width=200)
    print(f"E4 A the model-based individual's own fitness, mean over {seeds} reps: {curve}")
    k = min(first, generations)
    print(
        f"E4 A mean population fitness, generations 1-{k}: standard {means['standard'][:k].mean():.4f}, "
        f"model-based {means['model-based'][:k].mean():.4f} (difference {diff[:k].mean():+.4f}; "
        f"all {generations} generations: {diff.mean():+.4f})"
    )


def evolution_threads(config: dict) -> int:
    """``evolution.threads`` of a validated config (:func:`swarmkit.workflow_config.load_config`: the
    setting's one default, ``swarmkit.steps.evolve.WorkflowSettings``, filled in where it is not set)."""
    return int(config["evolution"]["threads"])


def workflow_evolution_threads() -> int:
    """``evolution.threads`` of the paper-scale config (``config/config.yaml``): the main job's setting."""
    import os

    from swarmkit.workflow_config import load_config

    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    return evolution_threads(load_config([os.path.join(root, "config", "config.yaml")]))


def main() -> None:
    from swarmkit.cases import get_case
    from swarmkit.evolution import EvolutionSettings

    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument(
        "--cases", nargs="*", default=["A", "B1", "B2", "C"], help="cases of E1-E3 (none: skip them)"
    )
    p.add_argument("--generations", type=int, default=3, help="generations measured per case (default 3)")
    p.add_argument(
        "--threads",
        type=int,
        default=None,
        help="numba threads (default: config/config.yaml's evolution.threads: the main job's evolutions)",
    )
    p.add_argument("--seed", type=int, default=2020)
    p.add_argument("--skip-hybrid", action="store_true", help="no E2")
    p.add_argument("--pr-method", choices=("exact", "ga"), default="exact", help="the hybrid's optimiser")
    p.add_argument(
        "--samples-from",
        choices=("histogram", "log", "both"),
        default="histogram",
        help="where the hybrid's Model 1 samples come from (both: log first, then histogram)",
    )
    p.add_argument(
        "--trig-resync",
        type=int,
        nargs="+",
        default=None,
        help="the evolution's trig_resync (default: the setting's default, 20); several values: each "
        "measured in turn, in this process",
    )
    p.add_argument("--compare", action="store_true", help="run E4 (minutes)")
    p.add_argument("--compare-generations", type=int, default=10)
    p.add_argument("--compare-population", type=int, default=20)
    p.add_argument("--compare-seeds", type=int, default=3)
    p.add_argument("--compare-first", type=int, default=5)
    args = p.parse_args()
    if args.threads is None:
        args.threads = workflow_evolution_threads()

    trigs = args.trig_resync or [EvolutionSettings().trig_resync]
    for name, trig in [(n, t) for n in args.cases for t in trigs]:
        tag = f" [trig_resync {trig}]"
        std = generation_times(name, "standard", args.generations, args.threads, args.seed, trig_resync=trig)
        ratio = std["wall"] / TARGET_GENERATION_S
        duration = get_case(name).duration
        if name in TARGET_CASES:
            verdict = (
                f"target <= {TARGET_GENERATION_S:g} s, ratio {ratio:.2f}{'' if ratio <= 1 else ', NOT MET'}"
            )
        else:
            verdict = f"no target for {name}; {ratio:.2f} x the A/B1 target"
        print(
            f"E1 {name}{tag} standard generation (100 x 5 runs, 10-19 robots, {duration:g} s): "
            f"{std['wall']:.2f} s wall ({verdict}); CPU/{args.threads} threads "
            f"{std['cpu_per_thread']:.2f} s; per generation "
            f"{', '.join(f'{w:.2f}' for w in std['walls'])} s",
            flush=True,
        )
        if len(trigs) > 1:
            _initial_line(name, tag, "standard", std, args.threads)
        gens = PAPER_GENERATIONS[name]
        print(
            f"E3 {name}{tag} paper-scale standard evolution ({gens} generations): projected "
            f"{std['wall'] * gens / 3600:.2f} h wall from {args.generations} measured generations "
            f"({std['cpu_per_thread'] * gens / 3600:.2f} h at the CPU-time rate)",
            flush=True,
        )
        sources = ("log", "histogram") if args.samples_from == "both" else (args.samples_from,)
        for source in sources if not args.skip_hybrid else ():
            mb = generation_times(
                name,
                "model-based",
                args.generations,
                args.threads,
                args.seed,
                samples_from=source,
                pr_method=args.pr_method,
                trig_resync=trig,
            )
            parts = ", ".join(f"{k} {v:.2f} s" for k, v in mb["parts"].items())
            over = mb["wall"] - std["wall"]
            over_cpu = mb["cpu_per_thread"] - std["cpu_per_thread"]
            ratio = over / std["wall"] / TARGET_OVERHEAD
            print(
                f"E2 {name}{tag} model-based generation ({args.pr_method}, samples from the {source}): "
                f"{mb['wall']:.2f} s wall (overhead "
                f"{over:+.2f} s over standard, {100 * over / std['wall']:+.0f} %; target <= "
                f"{100 * TARGET_OVERHEAD:.0f} %, ratio {ratio:.2f}{'' if ratio <= 1 else ', NOT MET'}); "
                f"CPU/{args.threads} threads {mb['cpu_per_thread']:.2f} s (overhead "
                f"{100 * over_cpu / std['cpu_per_thread']:+.0f} %); per generation: {parts}; "
                f"Model 1 Adam steps per generation {mb['model1_steps']}",
                flush=True,
            )
            if len(trigs) > 1:
                _initial_line(name, tag, "model-based", mb, args.threads)
            rest = mb["wall"] - mb["offspring_wall"]
            rest_cpu = mb["cpu_per_thread"] - mb["offspring_cpu_per_thread"]
            print(
                f"E2' {name}{tag} model-based, beside its offspring's own simulations "
                f"({mb['offspring_wall']:.2f} s wall, CPU/{args.threads} "
                f"{mb['offspring_cpu_per_thread']:.2f} s): {rest:+.2f} s wall "
                f"({100 * rest / mb['offspring_wall']:+.0f} %), CPU/{args.threads} {rest_cpu:+.2f} s "
                f"({100 * rest_cpu / mb['offspring_cpu_per_thread']:+.0f} %); the standard generation beside "
                f"its offspring's: {100 * (std['wall'] / std['offspring_wall'] - 1):+.0f} % wall",
                flush=True,
            )
    if args.compare:
        compare(
            args.compare_generations,
            args.compare_population,
            args.compare_seeds,
            args.compare_first,
            args.threads,
            args.seed,
        )


if __name__ == "__main__":
    main()
