"""Each benchmark runs to its end at its smallest size (``make bench-smoke``; marked ``bench``).

Why: nothing ran the benchmarks, so one could stop working unseen (``make bench`` could not pass as written:
bench_startup.py requires ``--results``). This runs each script as ``make bench`` does, on the smallest work
its options allow: the numbers mean nothing, the exit status and the report line do. Not in ``make test``
nor CI: on a 2-core host under load (2026-12-24) the first three took 42, 105 and 196 s, more than CI's
budget leaves for all ten. Six others' arguments are read from their options; they have not been run at
these sizes yet (their phrase is None below). bench_phases.py's ran in seconds once its kernels were cached.
bench_decisions.py and bench_startup.py are not here: they read a finished run of the tiny configuration
(``make tiny``, then ``make bench``).
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest
from conftest import scaled

ROOT = Path(__file__).resolve().parents[1]

#: (script, its smallest arguments, a phrase its report prints: None where this size's report was not seen
#: yet, 2026-12-24, so that only its exit status and a non-empty report are asked for)
SMALLEST = [
    ("bench_fractions.py", ["--repeat", "1"], "state_fractions"),
    ("bench_framework.py", [], "PR optimisation"),
    ("bench_model1.py", ["--quick"], "Model 1"),
    ("bench_model1_ensemble.py", ["--runs", "2", "--members", "2"], None),
    ("bench_online.py", ["--runs", "1", "--robots", "5", "--duration", "5", "--method", "exact"], None),
    ("bench_rigid.py", ["--repeat", "1", "--skip-vs4"], None),
    (
        "bench_sim.py",
        ["--runs", "1", "--repeat", "1", "--skip-compile", "--cases", "A", "--evo-runs", "1", "--skip-e2e"],
        None,
    ),
    ("bench_evolve.py", ["--cases", "A", "--generations", "1", "--skip-hybrid"], None),
    (
        "bench_generation.py",
        ["--cases", "A", "--generations", "1", "--repeat", "1", "--population", "4"],
        "outside the engine",
    ),
    (
        "bench_phases.py",
        ["--cases", "A", "--runs", "2", "--repeat", "1", "--duration", "5", "--train-runs", "4"],
        "sum of the phases",
    ),
    (
        "bench_lanes.py",
        ["--cases", "A", "--runs", "4", "--repeat", "1", "--lanes", "2", "--train-runs", "4"],
        "the lanes engine, phase by phase",
    ),
    (
        "bench_reproduce.py",
        ["--configfile", str(ROOT / "config" / "test.yaml"), "--cases", "A", "--generations", "1"],
        None,
    ),
]


def test_every_benchmark_is_smoked_or_named_as_needing_a_run() -> None:
    smoked = {s for s, _, _ in SMALLEST} | {"bench_decisions.py", "bench_startup.py"}
    assert {p.name for p in (ROOT / "benchmarks").glob("bench_*.py")} == smoked


@pytest.mark.bench
@pytest.mark.parametrize("script,args,word", SMALLEST, ids=[s for s, _, _ in SMALLEST])
def test_benchmark_runs_at_its_smallest_size(script: str, args: list[str], word: str | None, tmp_path):
    res = subprocess.run(
        [sys.executable, str(ROOT / "benchmarks" / script), *args],
        capture_output=True,
        text=True,
        cwd=tmp_path,
        timeout=scaled(1200),
        check=False,
    )
    assert res.returncode == 0, res.stdout[-3000:] + res.stderr[-3000:]
    assert res.stdout.strip(), res.stderr[-2000:]
    assert word is None or word in res.stdout, res.stdout[-2000:]
