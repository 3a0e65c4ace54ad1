"""``swarmkit estimate``: how long a workflow target takes on this machine, before it starts.

A short calibration of this machine's unit costs (:mod:`swarmkit.eta.calibrate`, cached per machine and code
version), the target's DAG (snakemake's dry run) and the costing and scheduler of
``benchmarks/bench_reproduce.py`` (:mod:`swarmkit.eta.cost`, :mod:`swarmkit.eta.schedule`): the projected
wall time at ``-j N``, when the results that need no evolution are ready, and the CPU it was measured on.
"""

from __future__ import annotations

import argparse


def add_workflow_arguments(parser: argparse.ArgumentParser, default: str = "config/config.yaml") -> None:
    """``--configfile``, ``--workflow`` (shared with ``swarmkit progress``)."""
    parser.add_argument(
        "--configfile",
        nargs="+",
        default=None,
        metavar="FILE",
        help=f"the run's config file(s), layered on config/config.yaml as snakemake's (default: {default})",
    )
    parser.add_argument(
        "--workflow",
        default=None,
        metavar="DIR",
        help="the workflow's folder, with its Snakefile (default: the current folder, else the repository "
        "swarmkit is installed from)",
    )


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "target", nargs="?", default="reproduce-paper", help="workflow target (default reproduce-paper)"
    )
    parser.add_argument(
        "-j",
        "--cores",
        type=int,
        default=None,
        metavar="N",
        help="snakemake's -j (default: this machine's cores)",
    )
    add_workflow_arguments(parser)
    parser.add_argument(
        "--refresh", action="store_true", help="calibrate again even if this machine's calibration is cached"
    )


def run(args: argparse.Namespace) -> int:
    import sys
    import time

    from swarmkit.errors import SwarmkitError
    from swarmkit.eta.cache import core_count
    from swarmkit.eta.calibrate import (
        BUSY_ERROR,
        BUSY_SHARE,
        SIDE_BY_SIDE,
        busy,
        cache_file,
        calibration_load,
        describe,
        load_now,
        load_or_calibrate,
        machine_key,
    )
    from swarmkit.eta.estimate import config_files, estimate, workflow_dir
    from swarmkit.eta.record import format_clock, format_duration
    from swarmkit.workflow_config import load_config

    cores = core_count() if args.cores is None else args.cores
    if cores < 1:
        raise SwarmkitError(f"-j {cores}: expected a positive number of cores")
    workflow = workflow_dir(args.workflow)
    files = config_files(args.configfile, workflow)
    config = load_config(files)
    key = machine_key()
    print(
        f"swarmkit estimate: {args.target} at -j {cores}, {', '.join(_rel(f, workflow) for f in files)}; "
        f"machine: {key['cpu']}, {key['cores']} cores",
        flush=True,
    )

    def log(msg: str) -> None:
        print(f"  calibrating: {msg}", file=sys.stderr, flush=True)

    t0 = time.perf_counter()
    cases = list(config["cases"])
    try:
        cal, cached = load_or_calibrate(cases, refresh=args.refresh, log=log)
    except (SwarmkitError, KeyboardInterrupt):
        raise
    except Exception as exc:  # a probe that cannot run here: one line, as the CLI's other errors
        raise SwarmkitError(f"the calibration failed ({type(exc).__name__}: {exc})") from exc
    if cached:
        how = f"cached (measured {cal['when']} in {cal['seconds']:.0f} s; {cache_file(cal['key'])})"
    else:
        how = (
            f"measured now in {time.perf_counter() - t0:.0f} s (of which "
            f"{cal.get('warmup_seconds', 0):.0f} s warm-up, compiling what the numba cache lacked); "
            f"cached in {cache_file(cal['key'])}"
        )
    load = calibration_load(cal, cases)
    if load is not None:
        how += f"; load average {load:.1f} on {key['cores']} cores while calibrating"
    print(f"calibration: {how}")
    if busy(load, key["cores"]):
        now = load_now()
        print(
            f"  note: calibrated on a busy machine (load {now if now is not None else float('nan'):.1f} now);"
            f" it is measured again once the load is under {BUSY_SHARE * key['cores']:.1f} (or with "
            "--refresh). CPU time is measured, but processes sharing the cores still change it (caches, "
            f"hyper-threads): a busy machine's calibration has been off by x{BUSY_ERROR:.2f} against the run "
            "on the idle machine (docs/performance.md), and this projection may be as far off"
        )
    print("engine under evolution conditions (robot-steps per CPU-second, one core): " + describe(cal, cases))
    if cores > key["cores"]:
        print(
            f"  note: -j {cores} on {key['cores']} cores: the projection assumes {cores} cores of this speed"
        )
    est = estimate(args.target, cores, files, workflow, cal)
    p = est.projection
    now = time.time()
    print(
        f"projected wall time of `snakemake -j{cores} {args.target}`: {format_duration(p.makespan)} "
        f"(started now: done about {format_clock(now + p.makespan)}); {len(est.jobs)} jobs, "
        f"{p.core_total / 60:.0f} core-minutes"
    )
    evo = p.core_seconds.get("evolve", 0.0)
    n_evo = sum(1 for j in est.jobs if j.rule == "evolve")
    if n_evo:
        print(
            "  the standalone results (every result that needs no evolution: Table 2, Figs. 4-6, 9-10) "
            f"ready after {format_duration(p.standalone)}; the {n_evo} evolutions {evo / 60:.0f} "
            f"core-minutes ({100 * evo / max(p.core_total, 1e-9):.0f} %)"
        )
    n_light = sum(est.unmeasured.values())
    growth = "; ".join(
        f"{c} " + ", ".join(f"{v} x{k:.2f}" for v, k in g.items() if k > 1.005)
        for c, g in est.growth.items()
        if any(k > 1.005 for k in g.values())
    )
    print(
        f"  included: {n_light} jobs at a start-up only ({est.light.cpu:.1f} CPU-s each: figures, Model 2, "
        "S_des, optimisers, reports, online learning; their compute is not measured)"
        + (f"; +{100 * (SIDE_BY_SIDE - 1):.0f} % for jobs side by side" if cores >= 2 else "")
        + (f"; later generations dearer ({growth})" if growth and n_evo else "")
    )
    print(
        "  a projection: measured runs came out 5-15 % above bench_reproduce's (docs/performance.md); "
        "`swarmkit progress results/` follows a running one"
    )
    return 0


def _rel(path, base) -> str:
    import os

    try:
        return os.path.relpath(path, base) if str(path).startswith(str(base)) else str(path)
    except ValueError:
        return str(path)
