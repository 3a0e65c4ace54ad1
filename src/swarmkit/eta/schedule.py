"""The workflow's DAG as data, and a list scheduler that projects its wall time on a given number of cores.

Why here and not in a benchmark script: the projection of a run's duration (``benchmarks/bench_reproduce.py``
today, a user's estimate of their own run tomorrow) and the test of the workflow's priorities
(tests/test_scheduling.py) use the same two pieces -- the jobs of a dry run with their dependencies, and the
order snakemake would start them in.
"""

from __future__ import annotations

import collections
import hashlib
import heapq
import json
import os
import re
import shutil
import subprocess
import sys
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

from swarmkit.errors import SwarmkitError


@dataclass
class Job:
    """One job of the DAG: its rule, wildcards, files, threads, priority, the jobs it waits for, its cost,
    and its shell command (what its step's cost declaration reads: :mod:`swarmkit.eta.cost`)."""

    rule: str
    wildcards: dict[str, str]
    inputs: list[str]
    outputs: list[str]
    threads: int
    jobid: int
    priority: float = 0.0
    deps: set[int] = field(default_factory=set)
    seconds: float = 0.0
    measured: bool = True
    logs: list[str] = field(default_factory=list)
    command: str = ""
    #: why snakemake would run it (a dry run's ``reason:``; not kept in the DAG's cache)
    reason: str = ""

    def as_dict(self) -> dict:
        """The job as JSON data (what the forced dry run gave: no cost, no reason)."""
        saved = ("rule", "wildcards", "inputs", "outputs", "threads", "jobid", "priority", "logs", "command")
        return {**{k: getattr(self, k) for k in saved}, "deps": sorted(self.deps)}

    @classmethod
    def from_dict(cls, d: dict) -> Job:
        return cls(**{**d, "deps": set(d.get("deps", ()))})


def _snakemake() -> str:
    """The snakemake beside this interpreter (the venv's), else the one on PATH."""
    here = os.path.join(os.path.dirname(sys.executable), "snakemake")
    return here if os.path.exists(here) else (shutil.which("snakemake") or "snakemake")


def listed(one_or_more):
    """A target or config file, or several, as a list."""
    return [one_or_more] if isinstance(one_or_more, (str, os.PathLike)) else list(one_or_more)


def dag_jobs(
    configfile: str | os.PathLike[str] | Sequence[str | os.PathLike[str]],
    cores: int = 2,
    *,
    workdir: str | os.PathLike[str],
    target: str | Sequence[str] = "reproduce-paper",
    forced: bool = True,
    rundir: str | os.PathLike[str] | None = None,
) -> list[Job]:
    """The jobs of ``target`` (one or several) in the workflow of ``workdir``, from snakemake's dry run with
    ``--cores cores`` (which caps each job's threads) and its shell commands (``-p``); ``configfile`` one file
    or several (layered, as snakemake's ``--configfile a b``). ``forced``: every job, as from an empty
    results/; else the jobs snakemake would run now in ``rundir`` (default ``workdir``), each with its
    ``reason``."""
    files = listed(configfile)
    cmd = [_snakemake(), "-n", "-p", *(["-F"] if forced else []), *listed(target), "--cores", str(cores)]
    cmd += ["--configfile", *map(str, files)]
    where = Path(workdir if rundir is None else rundir)
    if where.resolve() != Path(workdir).resolve():
        cmd += ["--snakefile", str(Path(workdir) / "Snakefile"), "--directory", str(where)]
    try:
        proc = subprocess.run(cmd, cwd=where, capture_output=True, text=True)
    except FileNotFoundError:
        raise SwarmkitError(f"{cmd[0]}: not found; the DAG comes from snakemake's dry run") from None
    if proc.returncode != 0:
        raise SwarmkitError(
            f"snakemake's dry run of {target} failed (in {workdir}):\n"
            + (proc.stderr.strip() + "\n" + proc.stdout.strip()).strip()[-2000:]
        )
    return parse_dry_run(proc.stdout)


def parse_dry_run(text: str) -> list[Job]:
    """The jobs of a ``snakemake -n [-p]`` listing, with their dependencies (and shell commands)."""
    jobs: list[Job] = []
    cur: dict[str, str] | None = None
    shell: list[str] | None = None  # the lines of the shell command being read
    for line in text.splitlines() + ["rule end:"]:
        if shell is not None:
            if line.strip() and not line.startswith(("[", "rule ", "localrule ", "Job stats")):
                shell.append(line.strip())
                continue
            if cur is not None:
                cur["command"] = " ".join(shell)
            shell = None
        if cur is not None and line.startswith("Shell command:"):
            shell = [line[len("Shell command:") :].strip()]
            continue
        m = re.match(r"^(?:local)?rule (\w+):$", line)
        if m or line.startswith("Job stats") or line.startswith("["):
            if cur is not None and "jobid" in cur:
                wild = dict(kv.split("=", 1) for kv in cur.get("wildcards", "").split(", ") if "=" in kv)
                jobs.append(
                    Job(
                        rule=cur["rule"],
                        wildcards=wild,
                        inputs=[p for p in cur.get("input", "").split(", ") if p],
                        outputs=[p for p in cur.get("output", "").split(", ") if p],
                        threads=int(cur.get("threads", "1")),
                        jobid=int(cur["jobid"]),
                        priority=float(cur.get("priority", "0")),
                        logs=[p for p in cur.get("log", "").split(", ") if p],
                        command=cur.get("command", ""),
                        reason=cur.get("reason", ""),
                    )
                )
            cur = {"rule": m.group(1)} if m else None
            continue
        if cur is not None:
            m = re.match(r"^\s+(\w+): (.*)$", line)
            if m:
                cur[m.group(1)] = m.group(2)
    producer = {o: j.jobid for j in jobs for o in j.outputs}
    dirs = sorted(producer, key=len, reverse=True)
    for j in jobs:
        for p in j.inputs:
            if p in producer:
                j.deps.add(producer[p])
            else:
                for o in dirs:
                    if p.startswith(o + "/"):
                        j.deps.add(producer[o])
                        break
    return jobs


#: Version of the cached DAG files (bump when Job's fields change).
DAG_CACHE_VERSION = 2


def _workflow_digest(workdir: Path, files: Sequence[str | os.PathLike[str]], extra: str) -> str:
    """A hash of what the DAG depends on: the Snakefile, the workflow folder's files, the config files."""
    h = hashlib.sha256(f"{DAG_CACHE_VERSION} {extra}".encode())
    paths = [workdir / "Snakefile", *sorted((workdir / "workflow").rglob("*"))]
    paths += [workdir / f if not Path(f).is_absolute() else Path(f) for f in files]
    for p in paths:
        if p.is_file():
            h.update(str(p.relative_to(workdir) if p.is_relative_to(workdir) else p).encode())
            h.update(p.read_bytes())
    return h.hexdigest()[:20]


def cached_dag_jobs(
    configfile: str | os.PathLike[str] | Sequence[str | os.PathLike[str]],
    cores: int = 2,
    *,
    workdir: str | os.PathLike[str],
    target: str | Sequence[str] = "reproduce-paper",
    cache: str | os.PathLike[str] | None = None,
    rundir: str | os.PathLike[str] | None = None,
) -> list[Job]:
    """:func:`dag_jobs` (forced, in ``rundir``), kept in ``cache`` (a folder; None:
    :func:`swarmkit.eta.cache.cache_dir`) under a hash of the workflow's files, the config files, the
    target(s), the cores and the folders, so that reading a run's progress every minute does not repeat the
    dry run (a few seconds)."""
    from swarmkit.eta.cache import cache_dir, source_digest

    files = listed(configfile)
    work = Path(workdir).resolve()
    # the rules read the case modules (swarmkit.cases) too: the package's source is part of the key
    name = "+".join(listed(target))
    where = work if rundir is None else Path(rundir).resolve()
    key = _workflow_digest(work, files, f"{name} {cores} {work} {where} {_snakemake()} {source_digest()}")
    path = Path(cache if cache is not None else cache_dir()) / "dags" / f"{name[:60]}-j{cores}-{key}.json"
    try:
        jobs = [Job.from_dict(d) for d in json.loads(path.read_text())]
    except (OSError, ValueError, TypeError, KeyError):
        pass
    else:
        from swarmkit.cache import mark_used

        mark_used(path)  # swarmkit cache prune keeps what was used lately
        return jobs
    jobs = dag_jobs(files, cores, workdir=work, target=target, rundir=where)
    from swarmkit.atomic import atomic_write_text

    try:
        atomic_write_text(path, json.dumps([j.as_dict() for j in jobs]))
    except OSError:  # a read-only cache only costs the next call its dry run
        pass
    return jobs


def schedule(
    jobs: list[Job], cores: int = 2, priorities: bool = True, finish: dict[int, float] | None = None
) -> float:
    """Makespan of list scheduling on ``cores`` cores: a job takes min(threads, cores) cores; ready jobs
    start by priority (``priorities``: snakemake's rule), then longest remaining path first (snakemake's own
    tie-break differs; this is the projection's). ``finish`` (optional) receives each job's end time."""
    by_id = {j.jobid: j for j in jobs}
    children: dict[int, list[int]] = collections.defaultdict(list)
    for j in jobs:
        for d in j.deps:
            children[d].append(j.jobid)
    rank: dict[int, float] = {}

    def tail(i: int) -> float:
        if i not in rank:
            rank[i] = by_id[i].seconds + max((tail(c) for c in children[i]), default=0.0)
        return rank[i]

    sys.setrecursionlimit(10000)
    waiting = {j.jobid: len(j.deps) for j in jobs}
    ready = [i for i, n in waiting.items() if n == 0]
    running: list[tuple[float, int]] = []
    free = cores
    now = 0.0
    while ready or running:
        # start whatever fits: highest priority, then longest path first
        for i in sorted(ready, key=lambda i: (-by_id[i].priority if priorities else 0.0, -tail(i))):
            need = min(by_id[i].threads, cores)
            if need <= free:
                ready.remove(i)
                free -= need
                heapq.heappush(running, (now + by_id[i].seconds, i))
        now, i = heapq.heappop(running)
        if finish is not None:
            finish[i] = now
        free += min(by_id[i].threads, cores)
        for c in children[i]:
            waiting[c] -= 1
            if waiting[c] == 0:
                ready.append(c)
    return now


def without_evolution(jobs: list[Job]) -> list[Job]:
    """The jobs that wait for no evolve job, directly or through others: the standalone framework's."""
    by_id = {j.jobid: j for j in jobs}
    waits: dict[int, bool] = {}

    def waits_for_evolution(i: int) -> bool:
        if i not in waits:
            j = by_id[i]
            waits[i] = j.rule == "evolve" or any(waits_for_evolution(d) for d in j.deps)
        return waits[i]

    return [j for j in jobs if not waits_for_evolution(j.jobid) and j.rule != "reproduce_paper"]
