"""``swarmkit import``: a CSV or Parquet table of one's own runs (another simulator's, or robots' logs)
written as a dataset of a case (docs/formats.md, "Importing your own runs")."""

from __future__ import annotations

import argparse

from swarmkit.settings import add_settings_arguments, settings_from_args
from swarmkit.steps.import_data import Settings


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("table", help="the table (.csv, .csv.gz, .parquet): one row per (run, time, robot)")
    parser.add_argument(
        "--case", required=True, help="the case study the runs are of (often a data-only case)"
    )
    parser.add_argument(
        "--decisions",
        default=None,
        help="optional table of the robots' decisions (run_id, time, robot, state, action), "
        "when TABLE has no action column",
    )
    parser.add_argument(
        "--transitions",
        default=None,
        help="optional table of transition counts (run_id, from_state, to_state, action, count)",
    )
    add_settings_arguments(parser, Settings)
    parser.add_argument("--out", required=True, help="the dataset folder to write")


def run(args: argparse.Namespace) -> int:
    from swarmkit.cases import get_case
    from swarmkit.steps import import_data as step

    case = get_case(args.case)
    settings = settings_from_args(Settings, args)
    result = step.run(
        settings,
        step.Inputs(case=case, table=args.table, decisions=args.decisions, transitions=args.transitions),
        step.Outputs(folder=args.out),
    )
    counted = int(result.tables["transitions"].column("count").to_numpy().sum())
    how = {
        "action": f"from the action column ({result.n_decisions} decisions)",
        "decisions": f"from {args.decisions} ({result.n_decisions} decisions)",
        "counts": f"given in {args.transitions}",
        "none": "none: the table has no action column (Model 2 needs transitions)",
    }[result.transitions_from]
    print(
        f"import: case {case.name}, dataset {settings.dataset}: {result.n_runs} runs, "
        f"{result.tables['log'].num_rows} log rows, {counted} transitions {how} -> {args.out}"
    )
    return 0
