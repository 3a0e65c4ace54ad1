"""A user's own runs (logs of another simulator, or of robots) turned into the tables of a dataset.

The input is one table, CSV or Parquet, one row per (run, time, robot), with the columns of
:data:`LOG_COLUMNS` (docs/formats.md, "Importing your own runs"): what Model 1 reads (each robot's local
state and the run's global fitness over time) and, optionally, what Model 2 is counted from (the action
each robot took at each decision). Transitions may instead come from a separate decisions table
(:data:`DECISION_COLUMNS`: robots that decide at times the log does not sample) or as counts already
made (:data:`COUNT_COLUMNS`, the columns of ``transitions.parquet``).

Why checked here and not by the writers: a hand-written file fails in many places at once (a column
missing, another mistyped, a state out of range); the user gets every problem in one message that names the
file, the column, what was expected and what was found, instead of one per attempt. The types are cast
as the readers cast them (:func:`swarmkit.data.io.compatible_type`): strings where numbers are expected are
refused, integers and floats of any width are accepted. Nothing is written here: :func:`dataset_tables`
returns the three tables, which ``swarmkit import`` (:mod:`swarmkit.steps.import_data`) writes atomically.

Transitions are counted as the simulator counts them (``swarmkit.sim.kernels``, the ``decide_*``
functions; docs/design.md, "Controllers"): a robot's decisions in time order; each pair of consecutive
decisions is one transition from the state of the first to the state of the second, under the action
taken at the first (its ``action``; -1, "did not act", is the environment's). A robot's first decision only
sets its previous state, and a row with state -1 (no state yet) is not a decision.
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pyarrow as pa

from swarmkit.data.io import _PANDAS_INDEX, _kind, conform
from swarmkit.errors import SwarmkitError

#: Recorded in the runs table of an imported dataset (no seed, arena or policy is known to swarmkit).
IMPORTED_ARENA = "external"
IMPORTED_POLICY_SOURCE = "imported"


@dataclass(frozen=True)
class Column:
    """One column of an import table: its name, the kind of value, whether it must be there, its meaning."""

    name: str
    kind: str  # "integer" or "number"
    required: bool
    meaning: str


LOG_COLUMNS: tuple[Column, ...] = (
    Column("run_id", "integer", True, "the run (any integers >= 0; kept as the dataset's run ids)"),
    Column("time", "number", True, "time of the sample [s], >= 0"),
    Column("robot", "integer", True, "the robot within its run (0..32767)"),
    Column("state", "integer", True, "the robot's local state at that time: 0..n_states-1, -1 = none yet"),
    Column("fitness", "number", True, "global fitness F_g(t) of the run at that time, on every robot's row"),
    Column("action", "integer", False, "the action taken at this decision: 0..n_actions-1, -1 = none"),
    Column("x", "number", False, "position x [m] (NaN when absent)"),
    Column("y", "number", False, "position y [m] (NaN when absent)"),
    Column("heading", "number", False, "heading [rad] (NaN when absent)"),
)
DECISION_COLUMNS: tuple[Column, ...] = (
    Column("run_id", "integer", True, "the run"),
    Column("time", "number", True, "time of the decision [s]"),
    Column("robot", "integer", True, "the robot"),
    Column("state", "integer", True, "the state the robot decided in: 0..n_states-1"),
    Column("action", "integer", True, "the action it took: 0..n_actions-1, -1 = none"),
)
COUNT_COLUMNS: tuple[Column, ...] = (
    Column("run_id", "integer", True, "the run"),
    Column("from_state", "integer", True, "origin state"),
    Column("to_state", "integer", True, "destination state"),
    Column("action", "integer", True, "the action that caused it; -1 = environment"),
    Column("count", "integer", True, "number of such transitions in the run, >= 0"),
)

_INT32 = int(np.iinfo(np.int32).max)
_INT16 = int(np.iinfo(np.int16).max)


class Problems:
    """Every problem of one input file, raised together as one SwarmkitError naming the file."""

    def __init__(self, path: str) -> None:
        self.path = path
        self.items: list[str] = []

    def add(self, text: str) -> None:
        self.items.append(text)

    def raise_if_any(self) -> None:
        if len(self.items) == 1:
            raise SwarmkitError(f"{self.path}: {self.items[0]}")
        if self.items:
            listed = "; ".join(f"({i}) {t}" for i, t in enumerate(self.items, 1))
            raise SwarmkitError(f"{self.path}: {len(self.items)} problems: {listed}")


def read_user_table(path: str | os.PathLike[str]) -> pa.Table:
    """A CSV (``.csv``, ``.csv.gz``) or Parquet (``.parquet``, ``.pq``) file as a pyarrow Table."""
    p = Path(path)
    name = p.name.lower()
    if not p.is_file():
        raise SwarmkitError(f"{p}: no such file; expected a CSV or Parquet table to import")
    try:
        if name.endswith((".parquet", ".pq")):
            import pyarrow.parquet as pq

            return pq.read_table(p)
        if name.endswith((".csv", ".csv.gz")):
            from pyarrow import csv

            return csv.read_csv(p)
    except (pa.ArrowInvalid, OSError) as exc:
        raise SwarmkitError(f"{p}: unreadable table ({exc})") from None
    raise SwarmkitError(f"{p}: expected a .csv, .csv.gz, .parquet or .pq file")


def table_columns(path: str | os.PathLike[str]) -> list[str] | None:
    """The column names of a table to import, from its header alone (a CSV's first line, a Parquet file's
    schema), for a warning before the import runs; None where the file is missing or unreadable (the import
    itself names that problem)."""
    import csv
    import gzip

    p = Path(path)
    name = p.name.lower()
    try:
        if name.endswith((".parquet", ".pq")):
            import pyarrow.parquet as pq

            return list(pq.read_schema(p).names)
        if name.endswith((".csv", ".csv.gz")):
            with (gzip.open if name.endswith(".gz") else open)(p, "rt", encoding="utf-8", newline="") as fh:
                return [c.strip() for c in next(csv.reader(fh), [])]
    except (OSError, UnicodeDecodeError, EOFError, csv.Error, pa.ArrowInvalid):
        return None
    return None


def no_transitions_warning(path: str | os.PathLike[str], fix: str) -> str:
    """What an import without transitions means (``swarmkit import`` at import time, the workflow at
    start-up): the table at ``path`` has no ``action`` column and neither decisions nor counts were given, so
    the dataset has no transitions and Model 2 cannot be built from it; ``fix`` says how to give them."""
    return (
        f"{path} has no action column, and no decisions or transition counts were given: the dataset will "
        "have no transitions, and Model 2 (swarmkit model2) cannot be built from it (it stops with 'has no "
        f"transitions to build Model 2 from'); {fix}"
    )


#: How ``swarmkit import`` gives the transitions of a table without actions.
IMPORT_FIX = (
    "import it again with --transitions FILE (counts: run_id, from_state, to_state, action, count) or "
    "--decisions FILE (the robots' decisions: run_id, time, robot, state, action) to give them"
)


def _describe(column: Column) -> str:
    return f"{column.name} ({'an integer' if column.kind == 'integer' else 'a number'}: {column.meaning})"


def typed_columns(
    table: pa.Table, columns: Sequence[Column], problems: Problems, *, role: str
) -> dict[str, np.ndarray]:
    """The columns of ``table`` as numpy arrays (int64 or float64), each checked for presence, type and
    missing values; a problem per wrong, missing or unexpected column (the column left out of the result)."""
    known = {c.name for c in columns}
    present = [n for n in table.column_names if not _PANDAS_INDEX.fullmatch(n)]
    out: dict[str, np.ndarray] = {}
    for c in columns:
        if c.name not in table.column_names:
            if c.required:
                problems.add(f"missing column {_describe(c)}")
            continue
        col = table.column(c.name)
        kind = _kind(col.type)
        if kind not in ("integer", "float", "null"):
            problems.add(f"column {c.name} has type {col.type}; expected {_describe(c)}")
            continue
        if col.null_count:
            first = int(np.flatnonzero(col.is_null().to_numpy(zero_copy_only=False))[0]) + 1
            problems.add(
                f"column {c.name} has {col.null_count} missing value(s) (first in data row {first}); "
                f"expected {_describe(c)}"
            )
            continue
        values = col.to_numpy(zero_copy_only=False)
        if c.kind == "integer":
            if kind == "float":
                fractional = ~np.isfinite(values) | (values != np.round(values))
                if fractional.any():
                    i = int(np.flatnonzero(fractional)[0])
                    problems.add(
                        f"column {c.name} has type {col.type} with the non-integer value "
                        f"{values[i].item()!r} in data row {i + 1}; expected {_describe(c)}"
                    )
                    continue
            out[c.name] = values.astype(np.int64)
        else:
            out[c.name] = values.astype(np.float64)
    extra = [n for n in present if n not in known]
    if extra:
        problems.add(
            f"unexpected column(s) {', '.join(extra)} in the {role} table; it reads "
            f"{', '.join(c.name for c in columns)}"
        )
    return out


def _check_range(
    values: Mapping[str, np.ndarray], name: str, lo: float, hi: float, expected: str, problems: Problems
) -> None:
    if name not in values:
        return
    v = values[name]
    bad = ~((v >= lo) & (v <= hi))  # NaN is out of range too
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        problems.add(
            f"column {name}: {int(bad.sum())} value(s) out of range, first {v[i].item()!r} in data row "
            f"{i + 1}; expected {expected}"
        )


def _first_duplicate(keys: np.ndarray) -> int | None:
    """The first row (in table order) whose key (a row of a 2-D array) repeats an earlier one."""
    if len(keys) < 2:
        return None
    _, first_index, inverse = np.unique(keys, axis=0, return_index=True, return_inverse=True)
    repeated = np.flatnonzero(first_index[inverse.reshape(-1)] != np.arange(len(keys)))
    return int(repeated[0]) if len(repeated) else None


@dataclass(frozen=True)
class ImportResult:
    """The three tables of the dataset (conformed to the schemas) and what the import noted."""

    tables: dict[str, pa.Table]
    n_runs: int
    n_decisions: int
    transitions_from: str  # "action", "decisions", "counts" or "none"


def _decision_ranges(
    values: dict[str, np.ndarray], n_states: int, n_actions: int, problems: Problems
) -> None:
    _check_range(values, "run_id", 0, _INT32, f"an integer 0..{_INT32}", problems)
    _check_range(values, "robot", 0, _INT16, f"an integer 0..{_INT16}", problems)
    _check_range(values, "time", 0, np.inf, "a finite time >= 0", problems)
    _check_range(values, "action", -1, n_actions - 1, f"-1 (none) or 0..{n_actions - 1}", problems)


def check_log(
    table: pa.Table, *, n_states: int, n_actions: int, path: str, duration: float | None = None
) -> dict[str, np.ndarray]:
    """The log table's columns, every problem of it raised at once (one SwarmkitError naming ``path``)."""
    problems = Problems(path)
    values = typed_columns(table, LOG_COLUMNS, problems, role="import")
    _decision_ranges(values, n_states, n_actions, problems)
    _check_range(values, "state", -1, n_states - 1, f"-1 (no state yet) or 0..{n_states - 1}", problems)
    _check_range(values, "fitness", -np.inf, np.inf, "a finite number", problems)
    if duration is not None:
        _check_range(values, "time", 0, duration, f"a time in 0..{duration:g} (--duration)", problems)
    problems.raise_if_any()
    if len(values["run_id"]) == 0:
        raise SwarmkitError(f"{path}: has no rows; expected one row per (run, time, robot)")
    key = np.stack([values["run_id"], values["time"], values["robot"]], axis=1).astype(np.float64)
    dup = _first_duplicate(key)
    if dup is not None:
        problems.add(
            f"data row {dup + 1} repeats run {values['run_id'][dup]}, time {values['time'][dup]:g}, robot "
            f"{values['robot'][dup]}; expected one row per (run, time, robot)"
        )
    order = np.lexsort((values["robot"], values["time"], values["run_id"]))
    run, time, fit = values["run_id"][order], values["time"][order], values["fitness"][order]
    same = (run[1:] == run[:-1]) & (time[1:] == time[:-1])
    differs = same & (fit[1:] != fit[:-1])
    if differs.any():
        i = int(np.flatnonzero(differs)[0])
        problems.add(
            f"column fitness: run {run[i]} at time {time[i]:g} has different values on its robots' rows "
            f"({fit[i].item()!r}, {fit[i + 1].item()!r}); expected the one global fitness F_g(t) of the run "
            "on every row"
        )
    if "action" in values:
        acting = (values["state"] < 0) & (values["action"] >= 0)
        if acting.any():
            i = int(np.flatnonzero(acting)[0])
            problems.add(
                f"column action: data row {i + 1} has action {values['action'][i]} but state -1; a robot "
                "without a state takes no decision (expected action -1 there)"
            )
    problems.raise_if_any()
    return values


def count_decisions(
    run: np.ndarray,
    robot: np.ndarray,
    time: np.ndarray,
    state: np.ndarray,
    action: np.ndarray,
    n_actions: int,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Transitions of the decisions ``(run, robot, time, state, action)`` (any order), counted as the
    simulator counts them (module docstring): ``(run_id, from_state, to_state, action, count)`` arrays in the
    transitions table's order, (run, action with the environment last, from, to), non-zero counts only."""
    keep = state >= 0
    run, robot, time, state, action = run[keep], robot[keep], time[keep], state[keep], action[keep]
    order = np.lexsort((time, robot, run))
    run, robot, state, action = run[order], robot[order], state[order], action[order]
    pair = (run[1:] == run[:-1]) & (robot[1:] == robot[:-1])
    r, f, t = run[:-1][pair], state[:-1][pair], state[1:][pair]
    a = action[:-1][pair]
    a_index = np.where(a < 0, n_actions, a)  # the environment sorts last, as in the simulator's count arrays
    key = np.stack([r, a_index, f, t], axis=1)
    if len(key) == 0:
        empty = np.zeros(0, np.int64)
        return empty, empty, empty, empty, empty
    uniq, counts = np.unique(key, axis=0, return_counts=True)
    act = np.where(uniq[:, 1] == n_actions, -1, uniq[:, 1])
    return uniq[:, 0], uniq[:, 2], uniq[:, 3], act, counts


def dataset_tables(
    log_table: pa.Table,
    *,
    case: str,
    n_states: int,
    n_actions: int,
    dataset: str,
    path: str,
    duration: float | None = None,
    decisions: tuple[pa.Table, str] | None = None,
    counts: tuple[pa.Table, str] | None = None,
) -> ImportResult:
    """The runs, log and transitions tables of an import (nothing written).

    ``log_table`` is the user's table (:data:`LOG_COLUMNS`) read from ``path``; ``decisions`` or ``counts``
    (a table and its path; at most one, and only when the log has no ``action`` column) give the
    transitions instead. Every problem of a file is raised at once, as one SwarmkitError naming the file.
    """
    values = check_log(log_table, n_states=n_states, n_actions=n_actions, path=path, duration=duration)
    if decisions is not None and counts is not None:
        raise SwarmkitError("import: give decisions or transition counts, not both")
    if "action" in values and (decisions is not None or counts is not None):
        raise SwarmkitError(
            f"{path}: has an action column, and transitions were given too ({(decisions or counts)[1]}); "
            "expected one source of transitions"
        )
    order = np.lexsort((values["robot"], values["time"], values["run_id"]))
    v = {k: a[order] for k, a in values.items()}
    run = v["run_id"]
    run_ids, first = np.unique(run, return_index=True)
    last = np.r_[first[1:], len(run)] - 1
    n_runs = len(run_ids)
    robots_per_run = np.array(
        [len(np.unique(v["robot"][a : b + 1])) for a, b in zip(first, last, strict=True)], dtype=np.int64
    )
    run_duration = np.full(n_runs, duration) if duration is not None else v["time"][last]
    nan = np.full(len(run), np.nan, dtype=np.float32)
    log = pa.table(
        {
            "run_id": run.astype(np.int32),
            "time": v["time"].astype(np.float32),
            "robot": v["robot"].astype(np.int16),
            "x": v["x"].astype(np.float32) if "x" in v else nan,
            "y": v["y"].astype(np.float32) if "y" in v else nan,
            "heading": v["heading"].astype(np.float32) if "heading" in v else nan,
            "state": v["state"].astype(np.int8),
            "fitness": v["fitness"],
        }
    )
    runs = pa.table(
        {
            "run_id": run_ids.astype(np.int32),
            "case": pa.array([case] * n_runs, pa.string()),
            "dataset": pa.array([dataset] * n_runs, pa.string()),
            "root_seed": np.zeros(n_runs, dtype=np.int64),
            "n_robots": robots_per_run.astype(np.int16),
            "arena": pa.array([IMPORTED_ARENA] * n_runs, pa.string()),
            "duration": np.asarray(run_duration, dtype=np.float32),
            "policy_source": pa.array([IMPORTED_POLICY_SOURCE] * n_runs, pa.string()),
            "policy": pa.array([[] for _ in range(n_runs)], pa.list_(pa.float64())),
            "fitness": v["fitness"][last],
        }
    )
    source, n_decisions = "none", 0
    trans = {k: np.zeros(0, np.int64) for k in ("run_id", "from_state", "to_state", "action", "count")}
    if "action" in v:
        source = "action"
        n_decisions = int((v["state"] >= 0).sum())
        cols = count_decisions(run, v["robot"], v["time"], v["state"], v["action"], n_actions)
        trans = dict(zip(trans, cols, strict=True))
    elif decisions is not None:
        source = "decisions"
        d = _check_decisions(*decisions, run_ids=run_ids, n_states=n_states, n_actions=n_actions)
        n_decisions = len(d["run_id"])
        cols = count_decisions(d["run_id"], d["robot"], d["time"], d["state"], d["action"], n_actions)
        trans = dict(zip(trans, cols, strict=True))
    elif counts is not None:
        source = "counts"
        trans = _check_counts(*counts, run_ids=run_ids, n_states=n_states, n_actions=n_actions)
    transitions = pa.table(
        {
            "run_id": trans["run_id"].astype(np.int32),
            "from_state": trans["from_state"].astype(np.int16),
            "to_state": trans["to_state"].astype(np.int16),
            "action": trans["action"].astype(np.int8),
            "count": trans["count"].astype(np.int32),
        }
    )
    tables = {"runs": conform("runs", runs), "log": conform("log", log)}
    tables["transitions"] = conform("transitions", transitions)
    return ImportResult(tables, n_runs, n_decisions, source)


def _unknown_runs(ids: np.ndarray, run_ids: np.ndarray, problems: Problems, log_path: str) -> None:
    stray = np.setdiff1d(np.unique(ids), run_ids)
    if len(stray):
        problems.add(
            f"column run_id: run(s) {', '.join(map(str, stray[:5].tolist()))} have no rows in {log_path}; "
            "expected the runs of the imported table"
        )


def _check_decisions(
    table: pa.Table, path: str, *, run_ids: np.ndarray, n_states: int, n_actions: int
) -> dict[str, np.ndarray]:
    problems = Problems(path)
    d = typed_columns(table, DECISION_COLUMNS, problems, role="decisions")
    _decision_ranges(d, n_states, n_actions, problems)
    _check_range(d, "state", 0, n_states - 1, f"0..{n_states - 1} (a decision is taken in a state)", problems)
    if "run_id" in d:
        _unknown_runs(d["run_id"], run_ids, problems, "the imported table")
    if not problems.items:
        key = np.stack([d["run_id"], d["time"], d["robot"]], axis=1).astype(np.float64)
        dup = _first_duplicate(key)
        if dup is not None:
            problems.add(
                f"data row {dup + 1} repeats run {d['run_id'][dup]}, robot {d['robot'][dup]} at time "
                f"{d['time'][dup]:g}; expected one decision per (run, robot, time)"
            )
    problems.raise_if_any()
    return d


def _check_counts(
    table: pa.Table, path: str, *, run_ids: np.ndarray, n_states: int, n_actions: int
) -> dict[str, np.ndarray]:
    problems = Problems(path)
    c = typed_columns(table, COUNT_COLUMNS, problems, role="transition counts")
    _check_range(c, "run_id", 0, _INT32, f"an integer 0..{_INT32}", problems)
    for name in ("from_state", "to_state"):
        _check_range(c, name, 0, n_states - 1, f"0..{n_states - 1}", problems)
    _check_range(c, "action", -1, n_actions - 1, f"-1 (environment) or 0..{n_actions - 1}", problems)
    _check_range(c, "count", 0, _INT32, f"an integer 0..{_INT32}", problems)
    if "run_id" in c:
        _unknown_runs(c["run_id"], run_ids, problems, "the imported table")
    problems.raise_if_any()
    # Summed per (run, action, from, to) and sorted as the simulator's tables are; zero counts dropped.
    n = len(c["run_id"])
    if n == 0:
        return {k: np.zeros(0, np.int64) for k in ("run_id", "from_state", "to_state", "action", "count")}
    a_index = np.where(c["action"] < 0, n_actions, c["action"])
    key = np.stack([c["run_id"], a_index, c["from_state"], c["to_state"]], axis=1)
    uniq, inverse = np.unique(key, axis=0, return_inverse=True)
    total = np.zeros(len(uniq), np.int64)
    np.add.at(total, inverse.reshape(-1), c["count"])
    nz = total > 0
    uniq, total = uniq[nz], total[nz]
    act = np.where(uniq[:, 1] == n_actions, -1, uniq[:, 1])
    return {
        "run_id": uniq[:, 0],
        "from_state": uniq[:, 2],
        "to_state": uniq[:, 3],
        "action": act,
        "count": total,
    }


__all__ = [
    "COUNT_COLUMNS",
    "DECISION_COLUMNS",
    "LOG_COLUMNS",
    "Column",
    "ImportResult",
    "check_log",
    "count_decisions",
    "dataset_tables",
    "no_transitions_warning",
    "read_user_table",
    "table_columns",
    "typed_columns",
]
