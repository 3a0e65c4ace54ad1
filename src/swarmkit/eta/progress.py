"""A running workflow's progress, weighted by work, read only from the files its jobs write.

``swarmkit progress results/`` takes the DAG's jobs from the config (:func:`swarmkit.eta.schedule.dag_jobs`,
forced: every job of the target, as from an empty ``results/``), prices each with the costing of
``swarmkit estimate`` (:mod:`swarmkit.eta.cost`), and reads, per job:

- its outputs: all present (a folder output non-empty), the job is **done**;
- else its progress record (:mod:`swarmkit.eta.record`, beside its log): ``done``/``total`` units, the
  time of its last update, its process and host. A record that stopped updating is **stalled** (no update
  for :func:`stall_after`: ten minutes, or five times the job's own time per unit if longer), or
  **stopped** at once when its process is gone from this host (the job was killed); ``failed`` when the job
  said so;
- else its log: present, the job has **started** (a job without a record: a figure, a report); an old log
  with no outputs is stalled too;
- else it is **pending**.

Snakemake's own verdict comes first where it is given (``todo``: the jobs a dry run *not* forced would run
now, each with its reason, :func:`jobs_to_run`): a job it would not run is **done** (a target rule with no
output, such as ``case_A``, included); one it would rerun although its outputs are there is **outdated**
(made with other parameters or code, or from inputs made since), and counted as work still to do. Without
it, a job with no output is done once the jobs it waits for are.

The run's fraction done is each job's fraction (1, done/total units, or 0) weighted by its projected cost.
The ETA schedules what is left (:func:`swarmkit.eta.schedule.schedule`) on the run's cores: the running
jobs first, each for its own remaining time at its own rate (a job without a record: its projected cost);
every other job for its projected cost times the run's **speed**: the time the run was at work (from the
first file its jobs wrote to the last, or to now while it runs, less every pause of over ten minutes with
nothing written, such as a killed run's before its restart) over the time the projected schedule takes to do
the work done so far (so a machine busy with other work, or slower than the calibration, shows). Nothing here
reads Snakemake's own state, so it works for a run started by someone else, on another host, or under
SLURM.
"""

from __future__ import annotations

import os
import socket
import time
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from swarmkit.errors import SwarmkitError
from swarmkit.eta.record import (
    format_clock,
    format_duration,
    read_record,
    record_path_for_log,
    seconds_per_unit,
)
from swarmkit.eta.schedule import Job, schedule

#: A record older than this (seconds) with no output is stalled, unless the job's own time per unit is longer.
STALL_MIN_S = 600.0
#: ... or than this many times its time per unit.
STALL_UNITS = 5.0
#: The run's speed is measured once it has run this long (seconds) and done this many projected seconds.
SPEED_ELAPSED_S = 30.0
SPEED_EVIDENCE_S = 10.0
SPEED_RANGE = (0.1, 10.0)
RESULTS = "results"  # the workflow's results folder (workflow/rules/common.smk)

STATES = ("done", "running", "started", "stalled", "stopped", "failed", "outdated", "pending")
#: Snakemake's reasons that say only that a job has not run (yet) to the end: any other reason for a job whose
#: outputs are there says they were made otherwise (other parameters or code, or older inputs).
NOT_RUN = ("Missing output files", "Incomplete output files")


@dataclass
class JobState:
    """One job as its files show it."""

    job: Job
    cost: float  # projected seconds on its threads
    state: str = "pending"
    fraction: float = 0.0
    record: dict[str, Any] | None = None
    remaining: float = 0.0  # seconds left, as the ETA counts them
    note: str = ""

    @property
    def name(self) -> str:
        if self.record and self.record.get("job"):
            return str(self.record["job"])
        wild = " ".join(self.job.wildcards.values())
        return f"{self.job.rule} {wild}".strip()


@dataclass
class RunProgress:
    """The run: its jobs' states, the fraction of its work done, its speed and its ETA."""

    jobs: list[JobState]
    now: float
    cores: int
    fraction: float
    speed: float
    speed_from: float  # projected seconds of work the speed was measured on (0: none, speed 1 assumed)
    eta: float  # seconds from now to the end, if every job not done runs (stalled ones rerun)
    started: float | None = None  # the earliest record's start
    counts: dict[str, int] = field(default_factory=dict)
    #: a snakemake holds the workflow folder's lock (``.snakemake/locks/``): the run may only be waiting,
    #: e.g. for a cluster's queue, when no job is running
    locked: bool = False
    #: whether snakemake's dry run said which jobs it would run (``todo``)
    checked: bool = False

    @property
    def active(self) -> bool:
        """Whether any job is running (by its record, or a recent log)."""
        return any(j.state in ("running", "started") for j in self.jobs)

    @property
    def complete(self) -> bool:
        return all(j.state == "done" for j in self.jobs)


def job_key(job: Job) -> tuple:
    """What identifies a job across dry runs (their job ids differ): its rule and outputs, or wildcards."""
    return (job.rule, tuple(job.outputs) or tuple(sorted(job.wildcards.items())))


def jobs_to_run(jobs: list[Job]) -> dict[tuple, str]:
    """{:func:`job_key`: snakemake's reason} of a dry run's jobs (not forced: those it would run now)."""
    return {job_key(j): j.reason for j in jobs}


def run_path(results: Path, path: str) -> Path:
    """Where a DAG path (relative to the workflow's folder, e.g. ``results/A/...``) is for this run."""
    if path == RESULTS or path.startswith(RESULTS + "/"):
        return results / path[len(RESULTS) + 1 :]
    return results.parent / path


def _present(p: Path) -> bool:
    if p.is_dir():
        return any(not c.name.startswith(".") for c in p.iterdir())
    return p.is_file()


def _process_gone(record: dict[str, Any]) -> bool:
    """Whether the record's process ran on this host and is no longer there."""
    if record.get("host") != socket.gethostname():
        return False
    try:
        pid = int(record.get("pid", 0))
    except (TypeError, ValueError):
        return False
    if pid <= 0:
        return False
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return True
    except PermissionError:  # another user's process: alive
        return False
    cmdline = Path(f"/proc/{pid}/cmdline")
    if cmdline.exists():  # a pid reused by another program is not our job
        try:
            return b"swarmkit" not in cmdline.read_bytes()
        except OSError:
            return False
    return False


def stall_after(record: dict[str, Any] | None, per_unit: float | None) -> float:
    """Seconds without an update after which a job with no output counts as stalled."""
    rate = seconds_per_unit(record) if record else None
    rate = rate if rate is not None else per_unit
    return max(STALL_MIN_S, STALL_UNITS * rate) if rate else STALL_MIN_S


def read_run(
    results: str | os.PathLike[str],
    jobs: list[Job],
    costs: dict[int, float],
    *,
    cores: int,
    now: float | None = None,
    todo: dict[tuple, str] | None = None,
) -> RunProgress:
    """The progress of the run whose results folder is ``results`` (see the module docstring); ``costs``:
    each job's projected seconds; ``todo``: :func:`jobs_to_run` of snakemake's dry run, if any."""
    res = check_results_folder(results)
    now = time.time() if now is None else now
    states: list[JobState] = []
    seen_any = False
    # when the run was at work: each record's span (started to updated), each log and output written
    spans: list[tuple[float, float]] = []
    for j in jobs:
        cost = float(costs.get(j.jobid, 0.0))
        st = JobState(j, cost)
        outputs = [run_path(res, o) for o in j.outputs]
        present = bool(outputs) and all(_present(p) for p in outputs)
        reason = None if todo is None else todo.get(job_key(j))
        done = present if todo is None else reason is None
        redo = present and reason is not None and not reason.startswith(NOT_RUN)
        logs = [run_path(res, p) for p in j.logs]
        record = read_record(record_path_for_log(logs[0])) if logs else None
        seen_any = seen_any or done or any(p.exists() for p in logs) or any(p.exists() for p in outputs)
        st.record = record
        if record is not None:
            spans.append((record["started"], max(record["updated"], record["started"])))
        spans += [
            (t, t) for p in [*logs, *(outputs if done else [])] if p.exists() for t in [p.stat().st_mtime]
        ]
        rerunning = record is not None and record.get("state") == "running"
        if done and (not rerunning or _process_gone(record)):
            st.state, st.fraction = "done", 1.0
        elif redo and not rerunning:
            said = reason.split(" since last execution")[0]  # its list of params is long
            st.state, st.note = "outdated", f"snakemake reruns it: {said[:100]}"
        elif record is not None and record.get("state") == "done" and not done:
            st.state = "pending"  # it ended, its outputs have gone since (removed to rerun)
        elif record is not None:
            total = max(record["total"], 1)
            st.fraction = min(max(record["done"] / total, 0.0), 1.0)
            per_unit = cost / total if cost else None
            quiet = now - record["updated"]
            if record.get("state") == "failed":
                st.state, st.note = "failed", "the job reported an error (see its log)"
            elif _process_gone(record):
                st.state = "stopped"
                st.note = f"its process {record.get('pid')} is gone from this host (killed?)"
            elif quiet > stall_after(record, per_unit):
                st.state = "stalled"
                st.note = f"no update for {quiet / 60:.0f} min"
            else:
                st.state = "running"
        elif any(p.exists() for p in logs):
            quiet = now - max(p.stat().st_mtime for p in logs if p.exists())
            if quiet > max(STALL_MIN_S, STALL_UNITS * cost):
                st.state, st.note = "stalled", f"its log is {quiet / 60:.0f} min old and it has no output"
            else:
                st.state = "started"
        states.append(st)
    by_id = {s.job.jobid: s for s in states}
    waiting = [s for s in states if todo is None and not s.job.outputs and s.state == "pending"]
    while ready := [s for s in waiting if all(by_id[d].state == "done" for d in s.job.deps if d in by_id)]:
        for s in ready:  # a target rule with no output (case_A) is done once the jobs it waits for are
            s.state, s.fraction = "done", 1.0
            waiting.remove(s)
    if jobs and not seen_any:
        raise SwarmkitError(
            f"results folder {res}: holds no output or log of any of the {len(jobs)} jobs of this "
            "workflow; expected the results/ folder of a run (of this config: pass the run's --configfile)"
        )
    total_cost = sum(s.cost for s in states) or 1.0
    fraction = sum(s.cost * s.fraction for s in states) / total_cost
    timeline = projected_timeline(jobs, costs, cores)
    active = any(s.state in ("running", "started") for s in states)
    elapsed = active_time(spans + ([(now, now)] if active else []))
    speed, evidence = _speed(
        states, timeline, {j.jobid: float(costs.get(j.jobid, 0.0)) for j in jobs}, elapsed
    )
    eta = _eta(states, cores, speed, now)
    first = min((s.record["started"] for s in states if s.record is not None), default=None)
    counts = {k: sum(1 for s in states if s.state == k) for k in STATES}
    locked = any((res.parent / ".snakemake" / "locks").glob("*.lock"))
    run = RunProgress(states, now, cores, fraction, speed, evidence, eta, first, counts, locked)
    run.checked = todo is not None
    return run


def projected_timeline(
    jobs: list[Job], costs: dict[int, float], cores: int
) -> dict[int, tuple[float, float]]:
    """{jobid: (start, end)} of each job in the projected schedule (seconds from the run's start)."""
    copies = [
        replace(j, inputs=[], outputs=[], deps=set(j.deps), seconds=float(costs.get(j.jobid, 0.0)))
        for j in jobs
    ]
    finish: dict[int, float] = {}
    schedule(copies, cores, finish=finish)
    return {c.jobid: (finish[c.jobid] - c.seconds, finish[c.jobid]) for c in copies}


def projected_time_of(
    work: float, timeline: dict[int, tuple[float, float]], costs: dict[int, float]
) -> float:
    """When the projected schedule has done ``work`` (cost-weighted, as the run's fraction is): the point of
    the projection the run has reached."""

    def done_by(t: float) -> float:
        total = 0.0
        for i, (a, b) in timeline.items():
            c = costs.get(i, 0.0)
            total += c if t >= b else (c * (t - a) / (b - a) if t > a and b > a else 0.0)
        return total

    lo, hi = 0.0, max((b for _, b in timeline.values()), default=0.0)
    for _ in range(60):
        mid = (lo + hi) / 2
        lo, hi = (mid, hi) if done_by(mid) < work else (lo, mid)
    return hi


def active_time(spans: list[tuple[float, float]], pause: float | None = None) -> float:
    """Seconds the run was at work: the union of ``spans`` (start, end), each gap of at most ``pause``
    (default :data:`STALL_MIN_S`) between them counted as work too; a longer one, nothing written for that
    long (a killed run before its restart), is a pause."""
    pause = STALL_MIN_S if pause is None else pause
    total = 0.0
    cur: list[float] | None = None
    for a, b in sorted(spans):
        if cur is not None and a - cur[1] <= pause:
            cur[1] = max(cur[1], b)
            continue
        if cur is not None:
            total += cur[1] - cur[0]
        cur = [a, b]
    return total + (cur[1] - cur[0] if cur is not None else 0.0)


def _speed(
    states: list[JobState], timeline: dict[int, tuple[float, float]], costs: dict[int, float], elapsed: float
) -> tuple[float, float]:
    """(The run's speed: the time it was at work over the projected time of the work it has done, the
    projected seconds that rests on); 1 before it has worked :data:`SPEED_ELAPSED_S` and done
    :data:`SPEED_EVIDENCE_S` projected seconds."""
    work = sum(s.cost * s.fraction for s in states)
    projected = projected_time_of(work, timeline, costs)
    if projected < SPEED_EVIDENCE_S or elapsed < SPEED_ELAPSED_S:
        return 1.0, 0.0
    lo, hi = SPEED_RANGE
    return min(max(elapsed / projected, lo), hi), projected


def _eta(states: list[JobState], cores: int, speed: float, now: float) -> float:
    """Seconds from now until every job not done has run (see the module docstring)."""
    left = {s.job.jobid: s for s in states if s.state != "done"}
    jobs: list[Job] = []
    for s in left.values():
        j = s.job
        if s.state == "running" and s.record is not None:
            rate = seconds_per_unit(s.record)
            units = max(s.record["total"] - s.record["done"], 0)
            if rate is not None:  # its own rate, from its last update on
                s.remaining = max(rate * units - max(now - s.record["updated"], 0.0), 0.0)
            else:
                s.remaining = s.cost * (1 - s.fraction) * speed
        elif s.state in ("stalled", "stopped", "failed") and j.rule == "evolve":
            s.remaining = s.cost * (1 - s.fraction) * speed  # resumes from its checkpoint
        else:
            s.remaining = s.cost * speed
        running = s.state in ("running", "started")
        jobs.append(
            replace(
                j,
                inputs=[],
                outputs=[],
                priority=j.priority + (1e12 if running else 0.0),
                deps={d for d in j.deps if d in left} if not running else set(),
                seconds=s.remaining,
            )
        )
    return schedule(jobs, cores) if jobs else 0.0


def bar(fraction: float, width: int = 40) -> str:
    n = int(round(min(max(fraction, 0.0), 1.0) * width))
    return "[" + "#" * n + "-" * (width - n) + "]"


def render(p: RunProgress, *, target: str, results: str, detail: bool = False) -> list[str]:
    """The printed report of :func:`read_run` (lines)."""
    c = p.counts
    lines = [
        f"{target} in {results}, read {format_clock(p.now)}: {100 * p.fraction:.1f} % of the work done "
        f"(weighted by projected cost; jobs: {c['done']} of {len(p.jobs)} done, "
        f"{c['running'] + c['started']} running)",
        f"{bar(p.fraction)} {100 * p.fraction:5.1f} %",
    ]
    if p.started is not None:
        lines.append(
            f"first job record started {format_clock(p.started)} ({format_duration(p.now - p.started)} ago)"
        )
    if p.complete:
        checked = " (and snakemake's dry run has nothing to do)" if p.checked else ""
        lines.append(f"complete: every job of {target} is done{checked}")
        return lines
    speed = (
        f"running at x{p.speed:.2f} the projected time"
        if p.speed_from > 0
        else "speed: as projected (too little done yet to measure it)"
    )
    trouble = [s for s in p.jobs if s.state in ("stalled", "stopped", "failed")]
    outdated = [s for s in p.jobs if s.state == "outdated"]
    if outdated:
        lines.append(
            f"{len(outdated)} job(s) have outputs made with other parameters or code, or from older inputs: "
            "snakemake reruns them, and the ETA counts them as to do"
        )
        lines += [_job_line(s, p.now) for s in outdated[:8]]
        lines += [f"  ... and {len(outdated) - 8} more"] if len(outdated) > 8 else []
    end = f"{format_clock(p.now + p.eta)} (in {format_duration(p.eta)})"
    if p.active:
        lines.append(f"ETA {end} at -j {p.cores}; {speed}")
    elif p.locked:
        lines.append(
            "no job is running now, but a snakemake holds the workflow's lock (.snakemake/locks/): its jobs "
            "may be waiting in a cluster's queue (or a killed snakemake left the lock: then "
            f"`snakemake --unlock`). Run from now at -j {p.cores}, it would end about {end}; {speed}"
        )
    else:
        lines.append(
            f"nothing is running: the run has stopped. Restarted now at -j {p.cores} it would end about "
            f"{end}; {speed}"
        )
    if trouble and p.active:
        lines.append(f"  (the ETA counts the {len(trouble)} stalled/stopped job(s) below as rerun)")
    running = [s for s in p.jobs if s.state in ("running", "started")]
    if running:
        lines.append("running:")
        lines += [_job_line(s, p.now) for s in sorted(running, key=lambda s: -s.remaining)]
    if trouble:
        lines.append(
            "stalled, stopped or failed (rerun the workflow: finished jobs are kept, evolutions resume):"
        )
        lines += [_job_line(s, p.now) for s in trouble]
    if detail:
        pending = [s for s in p.jobs if s.state == "pending"]
        lines.append(
            f"pending: {len(pending)} jobs, {sum(s.cost for s in pending) / 60:.1f} projected minutes"
        )
    return lines


def _job_line(s: JobState, now: float) -> str:
    r = None if s.state == "outdated" else s.record  # its record is the earlier run's
    text = f"  {s.name}"
    if r is not None and r["total"] <= 0:
        text += ": starting"
    elif r is not None:
        text += f": {r.get('unit', 'unit')} {r['done']}/{r['total']}"
        if s.state == "running" and r.get("expected_end"):
            end = float(r["expected_end"])
            text += f", expected end {format_clock(end)} (in {format_duration(end - now)})"
    elif s.state == "started":
        text += ": started (this job writes no progress record)"
    if s.note:
        text += f" -- {s.state}: {s.note}"
    return text


def check_results_folder(results: str | os.PathLike[str]) -> Path:
    """``results`` as a Path, if it is a folder (a clear error otherwise)."""
    res = Path(results)
    if not res.exists():
        raise SwarmkitError(f"results folder {res}: does not exist; expected the results/ folder of a run")
    if not res.is_dir():
        raise SwarmkitError(f"results folder {res}: is not a folder; expected the results/ folder of a run")
    return res


__all__ = [
    "JobState",
    "RunProgress",
    "bar",
    "check_results_folder",
    "active_time",
    "projected_time_of",
    "projected_timeline",
    "read_run",
    "render",
    "run_path",
    "stall_after",
]
