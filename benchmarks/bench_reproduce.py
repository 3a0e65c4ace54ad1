"""Where the time of ``snakemake -j2 reproduce-paper`` goes: unit costs measured here, scaled to paper size.

Run: ``python benchmarks/bench_reproduce.py`` (options: ``--configfile``, ``--cases``, ``--generations``,
``--units``, ``--logbooks``, ``--cores``). Its own run time is a few minutes: every stage is measured on a
small sample and scaled.
``--units FILE`` saves the measured unit costs there, or, if the file exists, schedules with them instead of
measuring again (to compare configs' schedules, e.g. threads and priorities, on the same measurements).

1. The DAG: ``snakemake -n -F reproduce-paper`` with the config (default ``config/config.yaml``, paper scale)
   lists every job with its rule, wildcards, inputs, outputs and threads; a job depends on the jobs whose
   outputs its inputs are (or lie under).
2. Unit costs, per case, by the real code path (the ``swarmkit`` commands in child processes, where a job's
   start-up matters; the evolution through :func:`swarmkit.evolve.step`, as ``bench_evolve.py`` does):

   - ``simulate_shard`` and ``simulate_dataset`` (numba; the latter a one-shard dataset, VS1-VS3, priced at
     start-up only before 2026-12-19): a dataset of 1 run (x + r: start-up and a run) and two shards of a
     ``SAMPLE_RUNS``-run dataset of the training set's distribution (2 x + SAMPLE_RUNS r); a job = x + r + the
     rest of its runs at r (VS1-VS3 at the training set's per-run cost: an approximation, VS2's denser
     arena and VS3's random walls differ a little);
   - ``simulate_dataset`` (pymunk, VS4) and ``benchmark_pymunk``: 4 runs (VS4: of the mean training swarm
     size) over T/2 and over T, one worker process; the difference x 2 / 4 is a run's cost (start-up cancels);
   - ``combine_dataset``: combining the two sample shards, less a start-up, scaled by runs;
   - ``train_model1``: ``swarmkit train-model1`` trained on 1 run and on SAMPLE_RUNS / 8 runs (one curve
     point each, the sample dataset x 3 as validation sets), and on the latter with two curve points: per
     training run and epoch, and per curve point x validation run, scaled to the config's;
   - ``train_model1_members``: ``swarmkit train-model1-members`` (``desired.members``) on the same 1-run and
     SAMPLE_RUNS / 8-run datasets: per training run, scaled to the training set's runs;
   - ``evolve``: one standard and one model-based generation (population 100 x 5 runs, U{10..19} robots)
     after the initial one (``bench_evolve.generation_times``, with the config's ``evolution.threads``); a
     job = initial + generations x generation (the initial evaluation's CPU time is taken as threads x its
     wall time: that function reports its wall only);
   - numba benchmarks (PR, paper's method, random, evolved): ``swarmkit benchmark`` of 1 and of SAMPLE_RUNS
     random policies (1 run each, the benchmark swarm size): start-up and per-run cost, scaled by runs;
   - every other job (figures, Model 2, S_des, optimisation, verification, reports): a start-up only (a
     child process importing the plotting, torch and data modules). Their compute is NOT measured: the
     projection says how many such jobs it has and what it assumed.
   These unit costs become rates per unit of the steps' declared work (:func:`as_rates`: per robot-step,
   sample-epoch...; :data:`swarmkit.cli_steps.COST_UNITS`), priced per job by :mod:`swarmkit.eta.cost`
   (``job_costs``: the one costing that ``swarmkit estimate`` also uses, there from a short calibration
   instead, :mod:`swarmkit.eta.calibrate`). The hybrid's generation is measured whole: its rate is per
   robot-step of its evaluations and reruns, its Model 1 passes and optimisers included.
3. The projection: list scheduling of the DAG's jobs on 2 cores (``-j2``), a job taking min(threads, 2)
   cores, ready jobs started as snakemake does, by their ``priority`` (the dry run prints it: the evolve
   rule's; snakemake maximises the sum of the priorities of the jobs it starts together, which with the
   workflow's priorities, a chain job above any two evolutions, is highest first), and among equal
   priorities (snakemake's own tie-break is not modelled) longest remaining path first; printed with the
   breakdown per rule, and beside it the schedule that ignores priorities.

A generation's cost is not constant: as a population learns (B's swarms aggregate), its robots decide and
sense more per step, and later generations cost more than the first ones that step 2 measures (B1's
model-based ones 1.3-1.4x over a run). ``--logbooks DIR`` prices them from a finished run's logbooks
(``DIR/<case>/evolution/<variant>_<rep>.csv``, e.g. an earlier ``results/``): each case and variant's
generations are scaled by the mean ``wall_s`` of all its generations over that of its first ``--generations``
ones (the generations step 2 measures). Without it the projection is low for the long B evolutions.

Two projections are printed: CPU-based (a job's wall time = its measured CPU seconds / its threads: what an
idle machine gives if its threads scale; optimistic for jobs with serial parts, as the hybrid's Model 1 and
GA) and wall-based (the wall clock as measured here: pessimistic on a machine shared with other jobs).

``--cores 2 4 8`` projects ``-j N`` for each N from the same unit costs: what a machine with more cores of
this one's speed would take (the DAG is the dry run's at ``--cores N``; jobs do not slow each other down,
which the measured 2-core run already shows they do, by about 10 %: a lower bound). Only ``-j2`` is checked
against a measured run here.
"""

from __future__ import annotations

import argparse
import collections
import json
import os
import resource
import subprocess
import sys
import tempfile
import time

from bench_evolve import evolution_threads, generation_times

from swarmkit.eta.cost import Cost, generation_growth, job_costs, project
from swarmkit.eta.schedule import Job, dag_jobs
from swarmkit.workflow_config import load_config

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SAMPLE_RUNS = 64  # runs of a sample dataset / benchmark (cheap: the per-run cost must beat start-up noise)
CORES = 2  # this machine's, and the projection's default


# ------------------------------------------------------------------------------------------ measurements
def child(args: list[str]) -> Cost:
    """Wall and CPU (user + sys, of the child and its children) of ``python -m swarmkit <args>``."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    proc = subprocess.run([sys.executable, "-m", "swarmkit", *args], cwd=ROOT, capture_output=True, text=True)
    if proc.returncode != 0:
        raise RuntimeError(f"swarmkit {' '.join(args)} failed:\n{proc.stderr[-2000:]}")
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return Cost(wall, cpu)


LIGHT_IMPORTS = (
    "import matplotlib; matplotlib.use('Agg'); import matplotlib.pyplot, pandas, pyarrow.parquet, torch; "
    "import swarmkit.plots, swarmkit.model1.estimator, swarmkit.model2.estimator, swarmkit.cli"
)


def python_child(code: str) -> Cost:
    """Wall and CPU of ``python -c code`` (a light job's start-up: its imports)."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, check=True)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return Cost(wall, (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime))


def measure_case(case_name: str, config: dict, tmp: str, generations: int) -> dict[str, Cost]:
    """Unit costs of one case (see the module docstring); returns a dict of Costs and per-run Costs."""
    from swarmkit.cases import get_case

    case = get_case(case_name)
    dur = case.duration
    out: dict[str, Cost] = {}
    robots = ["--robots", f"1-{case.train_max_robots}"]
    sim = ["simulate", case_name, "--seed", "1", "--no-progress", *robots]
    one = child([*sim, "--runs", "1", "--threads", "2", "--out", f"{tmp}/{case_name}-one"])
    shards = [f"{tmp}/{case_name}-train{k}" for k in range(2)]
    many = Cost(0.0, 0.0)
    for k in range(2):  # 2 shards of SAMPLE_RUNS / 2 runs: (x + r) for one run, 2 x + SAMPLE_RUNS r for both
        many += child(
            [*sim, "--runs", str(SAMPLE_RUNS), "--shard", f"{k}/2", "--threads", "2", "--out", shards[k]]
        )
    out["sim_one"] = one
    out["sim_per_run"] = (many - one.scaled(2)).scaled(1.0 / (SAMPLE_RUNS - 2))
    comb = child(["combine", "--out", f"{tmp}/{case_name}-data", *shards])
    out["combine_one"] = one  # start-up of a command, with the numba imports
    out["combine_per_run"] = (comb - one).scaled(1.0 / SAMPLE_RUNS)
    # pymunk: 4 runs of the mean training size over T/2 and over T; the difference is 4 runs' second half
    mean_n = str((1 + case.train_max_robots + 1) // 2)
    rig = ["simulate", case_name, "--seed", "1", "--no-progress", "--robots", mean_n, "--engine", "pymunk"]
    rig += ["--dataset", "vs4", "--threads", "1", "--runs", "4"]
    r1 = child([*rig, "--duration", str(dur / 2), "--out", f"{tmp}/{case_name}-rig1"])
    r2 = child([*rig, "--duration", str(dur), "--out", f"{tmp}/{case_name}-rig2"])
    out["pymunk_per_run"] = (r2 - r1).scaled(2.0 / 4)
    data = f"{tmp}/{case_name}-data"
    val = ["--validate", data, data, data, "--names", "V1", "V2", "V3", "--seed", "1", "--threads", "1"]
    train = ["train-model1", *val, "--epochs", str(config["model1"]["epochs"])]
    n = SAMPLE_RUNS // 8  # training runs of the larger sample (the network's cost per run is not small)
    data_n = f"{tmp}/{case_name}-data-n"
    child([*sim, "--runs", str(n), "--threads", "2", "--out", data_n])
    t_a = child([*train, "--train", f"{tmp}/{case_name}-one", "--record-every", "1", "--out", f"{tmp}/a.pt"])
    t_b = child([*train, "--train", data_n, "--record-every", str(n), "--out", f"{tmp}/b.pt"])
    t_c = child([*train, "--train", data_n, "--record-every", str(n // 2), "--out", f"{tmp}/c.pt"])
    epochs = int(config["model1"]["epochs"])
    out["model1_epoch_per_run"] = (t_b - t_a).scaled(1.0 / ((n - 1) * epochs))
    out["model1_point_per_val_run"] = (t_c - t_b).scaled(1.0 / (3 * SAMPLE_RUNS))
    k = int(config["desired"]["members"])
    if k > 1:  # the S_des confidence rule's K - 1 extra networks, trained together
        mem = ["train-model1-members", "--members", str(k), "--seed", "1", "--threads", "1"]
        mem += ["--epochs", str(config["model1"]["epochs"])]
        m_a = child([*mem, "--train", f"{tmp}/{case_name}-one", "--out-dir", f"{tmp}/ma"])
        m_b = child([*mem, "--train", data_n, "--out-dir", f"{tmp}/mb"])
        # per network and epoch (the K - 1 networks x the epochs)
        out["member_epoch_per_run"] = (m_b - m_a).scaled(1.0 / ((n - 1) * (k - 1) * epochs))
    bench = ["benchmark", case_name, "--policy", "random", "--series", "Random", "--runs", "1", "--seed", "1"]
    bench += ["--robots", str(case.benchmark_robots), "--no-progress"]
    b1 = child([*bench, "--random-policies", "1", "--threads", "2", "--out", f"{tmp}/{case_name}-b1.parquet"])
    bn = ["--random-policies", str(SAMPLE_RUNS), "--threads", "2", "--out", f"{tmp}/{case_name}-bn.parquet"]
    out["bench_one"] = b1
    out["bench_per_run"] = (child([*bench, *bn]) - b1).scaled(1.0 / (SAMPLE_RUNS - 1))
    rb = ["--random-policies", "4", "--engine", "pymunk", "--threads", "1"]
    rb1 = child([*bench, *rb, "--duration", str(dur / 2), "--out", f"{tmp}/{case_name}-rb1.parquet"])
    rb2 = child([*bench, *rb, "--duration", str(dur), "--out", f"{tmp}/{case_name}-rb2.parquet"])
    out["bench_pymunk_per_run"] = (rb2 - rb1).scaled(2.0 / 4)
    threads = evolution_threads(config)
    for variant in ("standard", "model-based"):
        g = generation_times(case_name, variant, generations, threads, 1)
        out[f"gen_{variant}"] = Cost(g["wall"], g["cpu_per_thread"] * threads)
        out[f"init_{variant}"] = Cost(g["init_wall"], g["init_wall"] * threads)
    return out


def as_rates(
    light: Cost, units: dict[str, dict[str, Cost]]
) -> tuple[dict[str, Cost], dict[str, dict[str, Cost]]]:
    """(starts, rates): the unit costs measured here (each at the case module's size) as the rates per unit
    of work that :func:`swarmkit.eta.cost.job_costs` multiplies by each job's declared amounts."""
    from swarmkit.cases import get_case
    from swarmkit.cli_steps import log_instants, steps_of
    from swarmkit.evolution import EvolutionSettings

    starts = {"light": light}
    rates: dict[str, dict[str, Cost]] = {}
    ev = EvolutionSettings()  # the population of bench_evolve.generation_times: 100 x reruns, its robots
    for c, u in units.items():
        case = get_case(c)
        steps, instants = steps_of(case.duration), log_instants(case.duration)
        train_mean = (1 + case.train_max_robots) / 2
        starts.setdefault("numba", u["sim_one"] - u["sim_per_run"])
        runs = 100 * ev.reruns
        run_steps = sum(ev.robots) / 2 * steps
        r = {
            "robot-step": u["sim_per_run"].scaled(1 / (train_mean * steps)),
            "pymunk robot-step": u["pymunk_per_run"].scaled(1 / (round(train_mean) * steps)),
            "benchmark robot-step": u["bench_per_run"].scaled(1 / (case.benchmark_robots * steps)),
            "written instant": u["combine_per_run"].scaled(1 / instants),
            "sample-epoch": u["model1_epoch_per_run"].scaled(1 / instants),
            "curve sample": u["model1_point_per_val_run"].scaled(1 / instants),
            "evolution robot-step": u["gen_standard"].scaled(1 / (runs * run_steps)),
            "hybrid robot-step": u["gen_model-based"].scaled(1 / ((runs + ev.reruns) * run_steps)),
            "hybrid sample": Cost(0.0, 0.0),
            "hybrid generation": Cost(0.0, 0.0),
            "ensemble sample-epoch": Cost(0.0, 0.0),
        }
        if "member_epoch_per_run" in u:
            r["member sample-epoch"] = u["member_epoch_per_run"].scaled(1 / instants)
        rates[c] = r
    return starts, rates


def main() -> int:

    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--configfile", default=os.path.join(ROOT, "config", "config.yaml"))
    p.add_argument("--cases", default=None, help="cases to measure (default: the config's)")
    p.add_argument("--generations", type=int, default=1, help="evolution generations measured per variant")
    p.add_argument("--units", default=None, help="JSON file: save the unit costs, or reuse them if it exists")
    p.add_argument(
        "--cores",
        type=int,
        nargs="+",
        default=[CORES],
        metavar="N",
        help=f"project `snakemake -j N` for each N (default {CORES}, this machine's)",
    )
    p.add_argument(
        "--logbooks",
        default=None,
        metavar="DIR",
        help="price later generations from a finished run's logbooks under DIR (e.g. results)",
    )
    args = p.parse_args()
    config = load_config([args.configfile])  # validated: every setting's default filled in
    cases = args.cases.split(",") if args.cases else list(config["cases"])
    if min(args.cores) < 1:
        p.error(f"--cores: expected positive core counts, got {args.cores}")
    t_start = time.perf_counter()
    dags = {n: dag_jobs(args.configfile, n, workdir=ROOT) for n in args.cores}
    for n, jobs in dags.items():
        where = f"{os.path.relpath(args.configfile, ROOT)}, --cores {n}"
        print(f"DAG of reproduce-paper ({where}): {len(jobs)} jobs")
    if args.units and os.path.exists(args.units):
        with open(args.units) as fh:
            saved = json.load(fh)
        light = Cost(**saved["light"])
        units = {c: {k: Cost(**v) for k, v in u.items()} for c, u in saved["units"].items()}
        print(
            f"unit costs from {args.units} (measured {saved['when']}, evolution.threads {saved['threads']})"
        )
    else:
        light, units = measure(config, cases, args.generations)
        if args.units:
            with open(args.units, "w") as fh:
                json.dump(
                    {
                        "when": time.strftime("%Y-%m-%d %H:%M:%S"),
                        "threads": evolution_threads(config),
                        "light": vars(light),
                        "units": {c: {k: vars(v) for k, v in u.items()} for c, u in units.items()},
                    },
                    fh,
                    indent=1,
                )
    growth = None
    if args.logbooks:
        growth = generation_growth(args.logbooks, list(units), args.generations)
        for c, g in growth.items():
            line = ", ".join(f"{v} x{k:.2f}" for v, k in g.items())
            where = f"logbooks under {args.logbooks}, all / first {args.generations}"
            print(f"generation growth {c} ({where}): {line}")
    for n, jobs in dags.items():
        report(jobs, units, light, config, growth, cores=n, breakdown=n == args.cores[0])
    print(f"this benchmark took {time.perf_counter() - t_start:.0f} s")
    return 0


def measure(config: dict, cases: list[str], generations: int) -> tuple[Cost, dict[str, dict[str, Cost]]]:
    """The light jobs' start-up and every case's unit costs (the numba cache warmed first)."""
    light = python_child(LIGHT_IMPORTS)
    units = {}
    with tempfile.TemporaryDirectory(prefix="swarmkit-bench-reproduce-") as tmp:
        for c in cases:  # warm the numba cache (compiling is a once-per-machine cost, not a job's)
            for engine in ("numba", "pymunk"):
                child(
                    ["simulate", c, "--runs", "1", "--duration", "1", "--engine", engine, "--out", f"{tmp}/w"]
                )
        for c in cases:
            t0 = time.perf_counter()
            units[c] = measure_case(c, config, tmp, generations)
            print(f"  measured case {c} in {time.perf_counter() - t0:.0f} s", flush=True)
    return light, units


def report(
    jobs: list[Job],
    units: dict,
    light: Cost,
    config: dict,
    growth: dict | None = None,
    cores: int = CORES,
    breakdown: bool = True,
) -> None:
    """The unit costs and the breakdown per rule (``breakdown``), and the projections on ``cores`` cores."""
    if breakdown:
        for c, u in units.items():
            items = (f"{k} {v.cpu:.3g}/{v.wall:.3g}" for k, v in u.items() if not k.startswith("combine"))
            print(f"unit costs {c} [CPU s/wall s]: {', '.join(items)}")
    starts, rates = as_rates(light, units)
    costs, unmeasured = job_costs(jobs, rates, starts, growth)
    results = {}
    for clock in ("cpu", "wall"):  # cpu: CPU seconds / threads (an idle machine); wall: as measured here
        p = project(jobs, costs, cores, clock)
        results[clock] = (p.makespan, p.core_total, p.core_seconds, p.without_priorities, p.standalone)
    n_rule = collections.Counter(j.rule for j in jobs)
    if breakdown:
        _print_breakdown(results, n_rule, unmeasured)
    for clock, label in (("cpu", "CPU-based (idle machine)"), ("wall", "wall-based (as measured here)")):
        makespan, core_total, _, ideal, early = results[clock]
        print(
            f"P-reproduce {clock}: projected `snakemake -j{cores} reproduce-paper` {makespan / 60:.1f} min, "
            f"{label} (target <= 60 min, ratio {makespan / 3600:.2f}); bound core-seconds/{cores} "
            f"{core_total / cores / 60:.1f} min; without the rules' priorities {ideal / 60:.1f} min; "
            f"every result that needs no evolution done at {early / 60:.1f} min"
        )
    if breakdown:
        print(
            f"{sum(unmeasured.values())} jobs at a start-up cost only ({light.cpu:.1f} CPU s / "
            f"{light.wall:.1f} s wall each: importing the plotting, torch and data modules)"
        )


def _print_breakdown(results: dict, n_rule: collections.Counter, unmeasured: collections.Counter) -> None:
    print("breakdown per rule: core-minutes (CPU-based / wall-based) and share of the CPU-based total")
    total = results["cpu"][1]
    for rule, cs in sorted(results["cpu"][2].items(), key=lambda kv: -kv[1]):
        flag = "" if rule not in unmeasured else "  (start-up only: compute not measured)"
        print(
            f"  {rule:24s} {n_rule[rule]:3d} jobs {cs / 60:7.1f} / {results['wall'][2][rule] / 60:7.1f} "
            f"core-min {100 * cs / total:5.1f} %{flag}"
        )


if __name__ == "__main__":
    sys.exit(main())
