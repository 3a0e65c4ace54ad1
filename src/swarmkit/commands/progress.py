"""``swarmkit progress``: a running workflow as one bar weighted by each job's projected cost, with an ETA.

Reads only what the jobs write (outputs, logs, their progress records): it works for a run someone else
started, and under SLURM (:mod:`swarmkit.eta.progress`).
"""

from __future__ import annotations

import argparse

from swarmkit.commands.estimate import add_workflow_arguments


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "results", nargs="?", default="results", help="the run's results folder (default results)"
    )
    parser.add_argument(
        "--target", default="reproduce-paper", help="the target the run builds (default reproduce-paper)"
    )
    parser.add_argument(
        "-j",
        "--cores",
        type=int,
        default=None,
        metavar="N",
        help="the run's -j (default: this machine's cores)",
    )
    add_workflow_arguments(parser)
    parser.add_argument("--detail", action="store_true", help="also the pending jobs' projected work")
    parser.add_argument(
        "--watch",
        type=float,
        default=None,
        metavar="S",
        help="print again every S seconds until the run ends",
    )


def run(args: argparse.Namespace) -> int:
    import time

    from swarmkit.errors import SwarmkitError
    from swarmkit.eta.calibrate import core_count, load_calibration, machine_key
    from swarmkit.eta.estimate import config_files, estimate, read_config, workflow_dir
    from swarmkit.eta.progress import check_results_folder, read_run, render

    cores = core_count() if args.cores is None else args.cores
    if cores < 1:
        raise SwarmkitError(f"-j {cores}: expected a positive number of cores")
    check_results_folder(args.results)
    workflow = workflow_dir(args.workflow)
    files = config_files(args.configfile, workflow)
    config = read_config(files)
    cal = load_calibration(machine_key())
    source = "this machine's calibration"
    if cal is None or any(c not in cal["cases"] for c in config["cases"]):
        from swarmkit.eta.reference import REFERENCE

        cpu = REFERENCE["key"]["cpu"]
        cal, source = (
            REFERENCE,
            f"the reference calibration ({cpu}; `swarmkit estimate` makes this machine's)",
        )
    est = estimate(args.target, cores, files, workflow, cal)
    while True:
        p = read_run(args.results, est.jobs, est.seconds, cores=cores)
        for line in render(p, target=args.target, results=args.results, detail=args.detail):
            print(line)
        if args.watch is None or p.complete or not (p.active or p.locked):  # locked: jobs may be queued
            break
        print(flush=True)
        time.sleep(max(args.watch, 1.0))
    print(f"(weights: {source})")
    return 0
