"""Job start-up: how many CPU seconds the workflow's jobs spend importing, per rule and at paper scale.

Run: ``python benchmarks/bench_startup.py --results DIR [--repo REPO] [--configfile config/config.yaml]``.

Every job of the workflow is one ``swarmkit`` process, and a process pays for what it imports: Python
modules, torch, pandas, and numba's own set-up when it first loads a compiled function (numba imports its
implementation registries then; they count here, since they are imports). This script takes a job of each
rule from a finished run of the tiny configuration in ``DIR`` (``snakemake -n -p --forceall`` lists the
commands; the first that runs here), reruns it in a scratch copy of ``DIR`` with a ``sitecustomize`` that
sums the CPU time of its top-level imports (CPU time, so a busy machine does not inflate it), and prints it.
The same code path runs at paper scale on more data, so the per-rule import seconds times the rule's job
count in the paper-scale DAG (``snakemake -n`` on ``--configfile``) is the paper-scale start-up.

``--repo`` picks the workflow and the code to measure (the default: this repository), so a baseline is a
checkout of another commit: ``--repo /path/to/old-checkout`` puts its ``src`` first on ``PYTHONPATH`` and uses
its Snakefile. Both runs need the same ``DIR``. It prints one line per rule and the total, and the CPU it ran
on.
"""

from __future__ import annotations

import argparse
import os
import platform
import re
import shutil
import subprocess
import sys
import tempfile
from collections import Counter
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SNAKEMAKE = shutil.which("snakemake", path=str(Path(sys.executable).parent)) or "snakemake"


def cpu_name() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown CPU"


def _env(repo: Path) -> dict[str, str]:
    env = {**os.environ, "PATH": f"{Path(sys.executable).parent}{os.pathsep}{os.environ.get('PATH', '')}"}
    env["PYTHONPATH"] = os.pathsep.join([str(repo / "src"), *filter(None, [os.environ.get("PYTHONPATH")])])
    return env


def dry_run(repo: Path, workdir: Path, *args: str) -> str:
    res = subprocess.run(
        [SNAKEMAKE, "-s", str(repo / "Snakefile"), "--directory", str(workdir), "-n", *args],
        capture_output=True,
        text=True,
        env=_env(repo),
        check=True,
    )
    return res.stdout + res.stderr


def job_counts(repo: Path, configfile: Path) -> Counter[str]:
    """Jobs per rule in the DAG of ``reproduce-paper`` for ``configfile``, from an empty folder."""
    with tempfile.TemporaryDirectory() as empty:
        out = dry_run(repo, Path(empty), "reproduce-paper", "--configfile", str(configfile))
    counts: Counter[str] = Counter()
    table = out.split("Job stats:", 1)[1]
    for line in table.splitlines()[3:]:
        m = re.match(r"^(\w+)\s+(\d+)$", line.strip())
        if not m:
            break
        if m.group(1) != "total":
            counts[m.group(1)] = int(m.group(2))
    return counts


def commands_per_rule(repo: Path, results: Path) -> dict[str, list[str]]:
    """Every rule's jobs' shell commands, in order, as a forced dry run of the tiny config prints them."""
    out = dry_run(
        repo, results, "-p", "--forceall", "reproduce-paper", "--configfile", str(repo / "config/test.yaml")
    )
    commands: dict[str, list[str]] = {}
    rule = None
    for line in out.splitlines():
        m = re.match(r"^(?:local)?rule (\w+):$", line)
        if m:
            rule = m.group(1)
            continue
        if rule and line.startswith("Shell command: ") and "swarmkit " in line:
            commands.setdefault(rule, []).append(line.removeprefix("Shell command: "))
            rule = None
    return commands


#: Put first on PYTHONPATH as ``sitecustomize``: sums the CPU time (``time.process_time``) spent in top-level
#: ``import`` statements of the process, wherever they run (numba's registries load inside its first
#: compilation or cache load), and prints it at exit. CPU time, not wall time: other processes on a busy
#: machine do not inflate it.
SITECUSTOMIZE = """
import atexit, builtins, sys, time
_real, _depth, _spent = builtins.__import__, [0], [0.0]
def _timed(*args, **kw):
    if _depth[0]:
        return _real(*args, **kw)
    _depth[0] += 1
    t0 = time.process_time()
    try:
        return _real(*args, **kw)
    finally:
        _spent[0] += time.process_time() - t0
        _depth[0] -= 1
builtins.__import__ = _timed
atexit.register(lambda: sys.stderr.write(f"\\nbench_startup: import cpu seconds {_spent[0]:.4f}\\n"))
"""


def import_seconds(repo: Path, workdir: Path, command: str, hook: Path) -> float | None:
    """CPU seconds ``command`` (run in ``workdir``) spends importing, or None if it fails here."""
    command = re.sub(r"\s2>\s*\S+", "", command)  # its stderr is where the figure is printed
    env = _env(repo)
    env["PYTHONPATH"] = os.pathsep.join([str(hook), env["PYTHONPATH"]])
    res = subprocess.run(
        command, shell=True, cwd=workdir, capture_output=True, text=True, env=env, check=False
    )
    if res.returncode != 0:  # e.g. a job of another DAG whose inputs this results folder lacks
        return None
    found = re.findall(r"bench_startup: import cpu seconds ([0-9.]+)", res.stderr)
    return float(found[-1]) if found else None


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--results", type=Path, required=True, help="a finished run of config/test.yaml")
    parser.add_argument(
        "--repo", type=Path, default=ROOT, help="the checkout whose code and workflow to measure"
    )
    parser.add_argument(
        "--configfile", type=Path, default=None, help="the DAG to price (default: paper scale)"
    )
    args = parser.parse_args()
    repo = args.repo.resolve()
    configfile = (args.configfile or repo / "config/config.yaml").resolve()
    counts = job_counts(repo, configfile)
    commands = commands_per_rule(repo, args.results.resolve())
    total = 0.0
    load = ", ".join(f"{x:.2f}" for x in os.getloadavg())
    print(f"job start-up (CPU seconds importing) of {repo} on {os.cpu_count()} x {cpu_name()}, load {load}")
    with tempfile.TemporaryDirectory() as scratch:
        work = Path(scratch) / "run"
        shutil.copytree(args.results, work, symlinks=True)
        hook = Path(scratch) / "hook"
        hook.mkdir()
        (hook / "sitecustomize.py").write_text(SITECUSTOMIZE)
        for rule in sorted(commands, key=lambda r: -counts.get(r, 0)):
            if counts.get(rule, 0) == 0:
                continue
            tried = (import_seconds(repo, work, cmd, hook) for cmd in commands[rule][:5])
            seconds = next((t for t in tried if t is not None), None)
            if seconds is None:
                print(f"{rule:24s} {counts[rule]:4d} jobs: none of its first commands ran here (not priced)")
                continue
            total += seconds * counts[rule]
            print(f"{rule:24s} {counts[rule]:4d} jobs x {seconds:5.2f} s = {seconds * counts[rule]:7.1f} s")
    unpriced = sorted(r for r in counts if r not in commands)
    jobs = sum(counts[r] for r in commands)
    print(f"total: {jobs} jobs, {total:.0f} CPU seconds of imports ({configfile.name})")
    if unpriced:
        print(f"not priced (no swarmkit command): {', '.join(unpriced)}")


if __name__ == "__main__":
    main()
