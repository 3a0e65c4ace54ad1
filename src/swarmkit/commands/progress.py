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
        "--target",
        nargs="+",
        default=None,
        help="the target(s) the run builds (default: those the run recorded, results/logs/run.json; "
        "else reproduce-paper)",
    )
    parser.add_argument(
        "-j",
        "--cores",
        type=int,
        default=None,
        metavar="N",
        help="the run's -j (default: the run's own, else this machine's cores)",
    )
    add_workflow_arguments(parser, default="the config the run recorded, else config/config.yaml")
    parser.add_argument("--detail", action="store_true", help="also the pending jobs' projected work")
    parser.add_argument(
        "--watch",
        type=float,
        default=None,
        metavar="S",
        help="print again every S seconds until the run ends",
    )


def run(args: argparse.Namespace) -> int:
    import contextlib
    import time

    from swarmkit.errors import SwarmkitError
    from swarmkit.eta.cache import core_count
    from swarmkit.eta.calibrate import load_calibration, machine_key
    from swarmkit.eta.estimate import config_files, estimate, run_config_file, workflow_dir
    from swarmkit.eta.progress import check_results_folder, jobs_to_run, read_run, render
    from swarmkit.eta.record import RUN_RECORD, read_run_record
    from swarmkit.eta.schedule import dag_jobs
    from swarmkit.workflow_config import load_config

    res = check_results_folder(args.results)
    record = read_run_record(res)
    workflow = workflow_dir(args.workflow)
    if args.configfile is None and record is not None:
        files = config_files([str(run_config_file(record))], workflow)
        given = ", ".join(record["configfiles"]) or "config/config.yaml alone"
        whose = f"the run's own, as {res / RUN_RECORD} recorded it at its start ({given})"
    else:
        files = config_files(args.configfile, workflow)
        whose = ", ".join(str(f) for f in files)
        whose += "" if record else f" (the run recorded none: no {RUN_RECORD})"
    target = args.target or (record["targets"] if record else ["reproduce-paper"])
    cores = args.cores if args.cores is not None else (record or {}).get("cores") or core_count()
    if cores < 1:
        raise SwarmkitError(f"-j {cores}: expected a positive number of cores")
    here = res.parent.resolve()
    with contextlib.chdir(here):  # the folder the run works in: its config's case modules are relative to it
        cases = load_config(files)["cases"]
        cal = load_calibration(machine_key())
        source = "this machine's calibration"
        if cal is None or any(c not in cal["cases"] for c in cases):
            from swarmkit.eta.reference import REFERENCE

            cpu = REFERENCE["key"]["cpu"]
            cal, source = (
                REFERENCE,
                f"the reference calibration ({cpu}; `swarmkit estimate` makes this machine's)",
            )
        est = estimate(target, cores, files, workflow, cal, rundir=here)
    name = " ".join(target)
    print(f"config: {whose}")
    while True:
        try:  # what snakemake would run now, and why: outputs made with other parameters show
            todo = jobs_to_run(
                dag_jobs(files, cores, workdir=workflow, target=target, forced=False, rundir=here)
            )
        except SwarmkitError as err:
            todo = None
            print(f"(snakemake's dry run failed, so only the files are read: {str(err).splitlines()[0]})")
        p = read_run(res, est.jobs, est.seconds, cores=cores, todo=todo)
        for line in render(p, target=name, results=args.results, detail=args.detail):
            print(line)
        if p.counts["outdated"] and record is not None and (args.configfile or args.target):
            print(f"(the run recorded its own target and config in {RUN_RECORD}: without flags, read that)")
        if args.watch is None or p.complete or not (p.active or p.locked):  # locked: jobs may be queued
            break
        print(flush=True)
        time.sleep(max(args.watch, 1.0))
    print(f"(weights: {source})")
    return 0
