"""The ``import`` step: a user's own runs (a CSV or Parquet table from another simulator, or from robots)
written as a dataset, the same three tables ``swarmkit simulate`` writes (docs/formats.md, "Importing your
own runs"). The columns are checked and the transitions counted by :mod:`swarmkit.data.importing` (tables
in, tables out); this module reads the files and writes the dataset: every input is read and checked before
anything is written, and the three tables are moved into place only when all are complete, so a wrong input
leaves no dataset (and no folder it created) behind."""

from __future__ import annotations

import contextlib
import hashlib
import os
import shutil
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from swarmkit.cli_steps import Call, StepCommand, arg, get_case
from swarmkit.settings import setting

if TYPE_CHECKING:
    from swarmkit.cases import CaseStudy
    from swarmkit.data.importing import ImportResult

Path_ = str | os.PathLike[str]


@dataclass(frozen=True)
class Settings:
    dataset: str = setting("train", "dataset name recorded in the runs table (train, vs1, ...)")
    duration: float | None = setting(
        None,
        "the runs' time T [s]; a row after it is an error (None: each run's last logged time)",
        exclusive_minimum=0,
    )


@dataclass(frozen=True)
class Inputs:
    #: The case study the runs are of (a data-only case, or any registered one).
    case: CaseStudy = arg(
        "the case study the runs are of (often a data-only case)", flag="--case", convert=get_case
    )
    #: The table: one row per (run, time, robot) (docs/formats.md).
    table: Path_ = arg("the table (.csv, .csv.gz, .parquet): one row per (run, time, robot)")
    decisions: Path_ | None = arg(
        "optional table of the robots' decisions (run_id, time, robot, state, action), "
        "when TABLE has no action column",
        flag="--decisions",
        default=None,
    )
    #: Optional: transition counts already made (the columns of transitions.parquet).
    transitions: Path_ | None = arg(
        "optional table of transition counts (run_id, from_state, to_state, action, count)",
        flag="--transitions",
        default=None,
    )


@dataclass(frozen=True)
class Outputs:
    #: The dataset folder (runs.parquet, log.parquet, transitions.parquet).
    folder: Path_ = arg("the dataset folder to write", flag="--out")


def file_digest(path: Path_) -> str:
    """SHA-256 of a file's bytes (the dataset's config records its inputs by name and digest, not by path,
    so the same table imported from anywhere gives the same dataset)."""
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def run(settings: Settings, inputs: Inputs, outputs: Outputs) -> ImportResult:
    """Read, check and convert the inputs, then write the dataset atomically into ``outputs.folder``."""
    from swarmkit.data.dataset import _DATASET_NAME
    from swarmkit.data.importing import IMPORT_FIX, dataset_tables, no_transitions_warning, read_user_table
    from swarmkit.errors import SwarmkitError
    from swarmkit.steps.simulate import _dataset_writers

    case = inputs.case
    if not _DATASET_NAME.match(settings.dataset):
        raise SwarmkitError(
            f"dataset name {settings.dataset!r}: expected letters, digits, '_', '-' or '.' (e.g. train)"
        )
    out = Path(outputs.folder)
    if out.exists() and not out.is_dir():
        raise SwarmkitError(f"output {out}: exists and is not a folder; expected a folder for the dataset")
    extra = {"decisions": inputs.decisions, "transitions": inputs.transitions}
    given = {k: Path(v) for k, v in extra.items() if v is not None}
    result = dataset_tables(
        read_user_table(inputs.table),
        case=case.name,
        n_states=case.n_states,
        n_actions=case.n_actions,
        dataset=settings.dataset,
        path=str(inputs.table),
        duration=settings.duration,
        decisions=(read_user_table(given["decisions"]), str(given["decisions"]))
        if "decisions" in given
        else None,
        counts=(read_user_table(given["transitions"]), str(given["transitions"]))
        if "transitions" in given
        else None,
    )
    if result.transitions_from == "none":  # said now, not when Model 2 stops on the dataset
        warning = no_transitions_warning(inputs.table, IMPORT_FIX)
        print(f"swarmkit import: warning: {warning}", file=sys.stderr)
    sources = {"table": Path(inputs.table), **given}
    config = {
        "case": case.name,
        "dataset": settings.dataset,
        "n_runs": result.n_runs,
        "duration": settings.duration,
        "imported": {k: {"name": p.name, "sha256": file_digest(p)} for k, p in sources.items()},
        "transitions_from": result.transitions_from,
    }
    created = not out.exists()
    try:
        with _dataset_writers(out, config, None) as writers:
            for name, table in result.tables.items():
                writers[name].write(table)
    except BaseException:
        if created:  # the writers made the folder: leave nothing behind
            with contextlib.suppress(OSError):
                shutil.rmtree(out)
        raise
    return result


def _report(result: ImportResult, c: Call) -> str:
    counted = int(result.tables["transitions"].column("count").to_numpy().sum())
    how = {
        "action": f"from the action column ({result.n_decisions} decisions)",
        "decisions": f"from {c.inputs.decisions} ({result.n_decisions} decisions)",
        "counts": f"given in {c.inputs.transitions}",
        "none": "none: the table has no action column (Model 2 needs transitions)",
    }[result.transitions_from]
    return (
        f"import: case {c.inputs.case.name}, dataset {c.settings.dataset}: {result.n_runs} runs, "
        f"{result.tables['log'].num_rows} log rows, {counted} transitions {how} -> {c.outputs.folder}"
    )


#: ``swarmkit import`` (swarmkit.cli_steps).
CLI = StepCommand(run, Settings, Inputs, Outputs, report=_report)
