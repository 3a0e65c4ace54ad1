"""A long job's own progress record: a small JSON file beside its log, rewritten atomically as it works.

Why a file of its own: Snakemake's progress line counts jobs, not work, and an evolution's log said nothing
until it ended. A job that writes ``done``/``total`` units with timestamps lets ``swarmkit progress`` (which
reads only files, so it works for a run someone else started, and under SLURM) weight the run by work and
tell a healthy job from one that stopped. The record is never an input of anything: no result's bytes
depend on it (docs/formats.md, "Progress records").

Where it goes (:func:`progress_path`): ``$SWARMKIT_PROGRESS_FILE`` if set (empty or ``off``: none); else, when
the process's stderr is a regular file named ``*.log`` -- every workflow rule runs ``swarmkit ... 2> {log}``
-- ``<that log without .log>.progress.json`` beside it (``results/A/logs/evolve_standard_0.log`` ->
``results/A/logs/evolve_standard_0.progress.json``); else none (a command run by hand in a terminal writes no
record: its progress bar is on the screen). Deriving the place from stderr keeps the rules' shell commands
as they were, so an existing ``results/`` is not rerun for "code has changed".

This module needs only the standard library (a command imports it before its heavy modules).
"""

from __future__ import annotations

import json
import os
import socket
import stat
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

from swarmkit.atomic import atomic_write_text

#: The ``format`` field of every progress record, and its version.
FORMAT = "swarmkit.progress"
VERSION = 1
#: Overrides where a command writes its record (empty or "off": none).
ENV = "SWARMKIT_PROGRESS_FILE"
#: A record's suffix, replacing the log's ``.log``.
SUFFIX = ".progress.json"
STATES = ("running", "done", "failed")


def record_path_for_log(log: str | os.PathLike[str]) -> Path:
    """Where the job whose stderr is ``log`` writes its record: ``x.log`` -> ``x.progress.json``."""
    p = Path(log)
    return p.with_name((p.name[: -len(".log")] if p.name.endswith(".log") else p.name) + SUFFIX)


def _stderr_log() -> Path | None:
    """The file stderr is redirected to, when it is a regular file named ``*.log`` (Linux: /proc)."""
    try:
        st = os.fstat(2)
    except OSError:
        return None
    if not stat.S_ISREG(st.st_mode):
        return None
    try:
        target = Path(os.readlink("/proc/self/fd/2"))
    except OSError:  # no /proc (macOS): no record unless $SWARMKIT_PROGRESS_FILE says where
        return None
    if not target.name.endswith(".log") or not target.is_absolute():
        return None
    try:
        same = os.stat(target).st_ino == st.st_ino
    except OSError:  # deleted, or renamed since
        return None
    return target if same else None


def progress_path() -> Path | None:
    """Where this process's job writes its progress record (see the module docstring), or None."""
    value = os.environ.get(ENV)
    if value is not None:
        return Path(value) if value.strip() and value.strip().lower() not in ("off", "none", "0") else None
    log = _stderr_log()
    return None if log is None else record_path_for_log(log)


class JobProgress:
    """The progress record of one job: ``done`` of ``total`` units (generations, runs...), rewritten
    atomically at most every ``min_interval`` seconds and whenever the job starts, ends or fails.

    Without a path (no log to write beside) every method does nothing, so a command can always use one.
    ``done_at_start`` is what was already done when the rate starts to be measured, at ``since`` (a
    resumed evolution's generations, once its checkpoint is read: :meth:`rebase`): the rate, and the
    expected end, count only what this process did after that.
    """

    def __init__(
        self,
        path: str | os.PathLike[str] | None,
        *,
        command: str,
        job: str,
        unit: str,
        total: int,
        done: int = 0,
        min_interval: float = 1.0,
        clock: Callable[[], float] = time.time,
    ) -> None:
        self.path = None if path is None else Path(path)
        self.command = command
        self.job = job
        self.unit = unit
        self.total = max(int(total), 0)
        self.done = int(done)
        self.done_at_start = int(done)
        self.min_interval = float(min_interval)
        self._clock = clock
        self.started = clock()
        self.since = self.started
        self.updated = self.started
        self.state = "running"
        self._written = float("-inf")
        self.write()

    # ------------------------------------------------------------------------------------------ state
    @property
    def seconds_per_unit(self) -> float | None:
        """Seconds per unit done by this process (None before its first unit)."""
        n = self.done - self.done_at_start
        return (self.updated - self.since) / n if n > 0 else None

    @property
    def expected_end(self) -> float | None:
        """When the job should end at this process's rate so far (Unix time), or None before a unit."""
        if self.state == "done":
            return self.updated
        rate = self.seconds_per_unit
        return None if rate is None else self.updated + rate * max(self.total - self.done, 0)

    def as_dict(self) -> dict[str, Any]:
        return {
            "format": FORMAT,
            "version": VERSION,
            "command": self.command,
            "job": self.job,
            "unit": self.unit,
            "done": self.done,
            "total": self.total,
            "done_at_start": self.done_at_start,
            "started": round(self.started, 3),
            "since": round(self.since, 3),
            "updated": round(self.updated, 3),
            "expected_end": None if self.expected_end is None else round(self.expected_end, 3),
            "state": self.state,
            "pid": os.getpid(),
            "host": socket.gethostname(),
        }

    # ------------------------------------------------------------------------------------------ writes
    def write(self) -> None:
        if self.path is None:
            return
        try:
            atomic_write_text(self.path, json.dumps(self.as_dict(), indent=1) + "\n")
        except OSError as exc:  # progress is a courtesy: never fail the job for it
            print(f"swarmkit: progress record {self.path} not written: {exc}", file=sys.stderr)
            self.path = None
        self._written = self._clock()

    def update(self, done: int, total: int | None = None, *, force: bool = False) -> None:
        """``done`` units of ``total`` (unchanged if None) are done now."""
        self.done = int(done)
        if total is not None:
            self.total = int(total)
        self.updated = self._clock()
        if force or self.done >= self.total or self.updated - self._written >= self.min_interval:
            self.write()

    def rebase(self, done: int, total: int | None = None) -> None:
        """``done`` units are done now and the rate is measured from here (e.g. after a resumed
        evolution's checkpoint is read, or its initial population evaluated)."""
        self.done = self.done_at_start = int(done)
        if total is not None:
            self.total = int(total)
        self.since = self.updated = self._clock()
        self.write()

    def callback(self, then: Callable[[int, int, bool], None] | None = None) -> Callable[[int, int], None]:
        """``on_progress(done, total)`` for a step: its first call is the baseline (:meth:`rebase`: the
        work starts, or resumes, there), every later one an :meth:`update`; each then ``then(done, total,
        first)``."""
        first = [True]

        def on_progress(done: int, total: int) -> None:
            (self.rebase if first[0] else self.update)(done, total)
            if then is not None:
                then(done, total, first[0])
            first[0] = False

        return on_progress

    def advance(self, n: int = 1) -> None:
        self.update(self.done + n)

    def finish(self, ok: bool = True) -> None:
        """The job ended (``ok``) or failed: the record says so."""
        self.updated = self._clock()
        self.state = "done" if ok else "failed"
        if ok:
            self.done = max(self.done, self.total)
        self.write()

    def __enter__(self) -> JobProgress:
        return self

    def __exit__(self, exc_type, exc, tb) -> None:
        self.finish(ok=exc_type is None)


def job_progress(command: str, job: str, unit: str, total: int, done: int = 0) -> JobProgress:
    """This process's :class:`JobProgress`, at :func:`progress_path` (none: a record that writes nothing)."""
    return JobProgress(progress_path(), command=command, job=job, unit=unit, total=total, done=done)


def generation_reporter(
    command: str, name: str, generations: int, *, log_lines: bool
) -> tuple[JobProgress, Callable[[int, int], None]]:
    """An evolution's progress record and its ``on_progress``; with ``log_lines`` (no progress bar) also one
    line on stderr (the job's log) per generation at most every 10 s: its generation and its expected end."""
    record = job_progress(command, name, "generation", generations)
    last_line = [float("-inf")]

    def log(done: int, total: int, first: bool) -> None:
        now = time.time()
        if not log_lines:
            return
        if first:  # the initial population evaluated (or the checkpoint read): rates count from here
            what = "resumed at" if done else "initial population evaluated,"
            print(f"{name}: {what} generation {done}/{total}", file=sys.stderr, flush=True)
            return
        if now - last_line[0] < 10.0 and done < total:
            return
        last_line[0] = now
        rate, end = record.seconds_per_unit, record.expected_end
        line = f"{name}: generation {done}/{total}"
        if rate is not None and end is not None:
            line += (
                f", {rate:.2f} s per generation, expected end {format_clock(end)} "
                f"(in {format_duration(end - now)})"
            )
        print(line, file=sys.stderr, flush=True)

    return record, record.callback(log)


def seconds_per_unit(record: dict[str, Any]) -> float | None:
    """A record's time per unit since its baseline (``since``), or None before its first unit."""
    n = record["done"] - int(record.get("done_at_start", 0))
    since = float(record.get("since", record["started"]))
    return (record["updated"] - since) / n if n > 0 else None


def read_record(path: str | os.PathLike[str]) -> dict[str, Any] | None:
    """A progress record as a dict, or None when it is missing, unreadable or not one (never raises)."""
    try:
        data = json.loads(Path(path).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    if not isinstance(data, dict) or data.get("format") != FORMAT:
        return None
    try:
        data["done"] = int(data["done"])
        data["total"] = int(data["total"])
        data["started"] = float(data["started"])
        data["updated"] = float(data["updated"])
    except (KeyError, TypeError, ValueError):
        return None
    return data


#: The run's own record, under its results folder: what ``swarmkit progress`` reads the run's target, -j and
#: config from (written by the workflow when its jobs start: workflow/rules/common.smk's ``onstart``).
RUN_RECORD = "logs/run.json"
RUN_FORMAT = "swarmkit.run"


def write_run_record(results: str | os.PathLike[str], workflow: Any, config: dict) -> Path | None:
    """Write ``results/logs/run.json`` for the Snakemake ``workflow`` starting its jobs: its targets (the
    default rule when none was given), its cores, the config files it layered, and ``config`` (as Snakemake
    merged the files, before validation filled the defaults in, so that a dry run given it builds the same
    DAG), with the time, host and process; atomically. None when it cannot be written (a courtesy: the run
    goes on)."""
    dag = getattr(workflow, "dag_settings", None)
    targets = sorted(getattr(dag, "targets", None) or []) or [getattr(workflow, "default_target", "all")]
    settings = getattr(workflow, "config_settings", None)
    record = {
        "format": RUN_FORMAT,
        "version": VERSION,
        "targets": [str(t) for t in targets],
        "cores": getattr(getattr(workflow, "resource_settings", None), "cores", None),
        "configfiles": [str(f) for f in getattr(settings, "configfiles", None) or []],
        "config": config,
        "directory": os.getcwd(),
        "started": round(time.time(), 3),
        "host": socket.gethostname(),
        "pid": os.getpid(),
    }
    path = Path(results) / RUN_RECORD
    try:
        atomic_write_text(path, json.dumps(record, indent=1, default=str) + "\n")
    except OSError as exc:
        print(f"swarmkit: run record {path} not written: {exc}", file=sys.stderr)
        return None
    return path


def read_run_record(results: str | os.PathLike[str]) -> dict[str, Any] | None:
    """The run record of the results folder ``results`` (:func:`write_run_record`), or None (missing,
    unreadable, not one)."""
    try:
        data = json.loads((Path(results) / RUN_RECORD).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    ok = isinstance(data, dict) and data.get("format") == RUN_FORMAT and isinstance(data.get("targets"), list)
    return data if ok and isinstance(data.get("config"), dict) else None


def format_duration(seconds: float) -> str:
    """``1 h 05 min``, ``4 min 33 s``, ``12 s``."""
    s = max(int(round(seconds)), 0)
    if s >= 3600:
        return f"{s // 3600} h {s % 3600 // 60:02d} min"
    if s >= 60:
        return f"{s // 60} min {s % 60:02d} s"
    return f"{s} s"


def format_clock(when: float) -> str:
    """A Unix time as local ``HH:MM:SS`` (with the date when it is not today)."""
    t = time.localtime(when)
    today = time.localtime()
    if (t.tm_year, t.tm_yday) == (today.tm_year, today.tm_yday):
        return time.strftime("%H:%M:%S", t)
    return time.strftime("%Y-%m-%d %H:%M:%S", t)


__all__ = [
    "ENV",
    "FORMAT",
    "RUN_RECORD",
    "SUFFIX",
    "VERSION",
    "JobProgress",
    "format_clock",
    "generation_reporter",
    "format_duration",
    "job_progress",
    "progress_path",
    "read_record",
    "read_run_record",
    "record_path_for_log",
    "seconds_per_unit",
    "write_run_record",
]
