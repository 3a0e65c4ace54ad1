"""Shared test helpers: minimal datasets (runs, log, transitions) written with the real table writer.

Why here: two test modules wrote datasets and transition tables with helpers of the same names and different
signatures. These are the one version; the tables go through :func:`swarmkit.data.io.write_table`, so their
schemas are the pipeline's.
"""

from __future__ import annotations

import contextlib
import os
from collections.abc import Iterable, Iterator, Mapping
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import pytest

#: The thread-determinism tests compare 1 numba thread with 2. numba sizes its pool from NUMBA_NUM_THREADS (by
#: default the CPU count) when it is first imported, which is after this file: on a one-core machine the pool
#: gets 2 threads here, so those tests compare 1 with 2 rather than 1 with 1. A NUMBA_NUM_THREADS of 1 set by
#: hand is kept, and those tests then fail saying so (numba_threads_at_least).
if "NUMBA_NUM_THREADS" not in os.environ and (os.cpu_count() or 1) < 2:
    os.environ["NUMBA_NUM_THREADS"] = "2"


def numba_threads_at_least(n: int) -> None:
    """Fail (never skip) a test that needs ``n`` numba threads when the pool has fewer."""
    import numba

    if numba.config.NUMBA_NUM_THREADS < n:
        pytest.fail(
            f"this test compares 1 numba thread with {n}, but NUMBA_NUM_THREADS="
            f"{numba.config.NUMBA_NUM_THREADS}: unset it or set it to {n} or more (tests/conftest.py)"
        )


TRANSITION_COLUMNS = ["run_id", "from_state", "to_state", "action", "count"]


def transitions_table(rows: Iterable[tuple[int, int, int, int, int]]) -> pd.DataFrame:
    """A transitions table from ``(run_id, from_state, to_state, action, count)`` rows (-1: environment)."""
    return pd.DataFrame(list(rows), columns=TRANSITION_COLUMNS)


def transitions_from_counts(counts: np.ndarray) -> pd.DataFrame:
    """The transitions table of count arrays ``(n_runs, M + 1, N, N)`` (the environment's at index M)."""
    r, a, i, j = np.nonzero(counts)
    m1 = counts.shape[1]
    return pd.DataFrame(
        {
            "run_id": r.astype(np.int32),
            "from_state": i.astype(np.int16),
            "to_state": j.astype(np.int16),
            "action": np.where(a == m1 - 1, -1, a).astype(np.int8),
            "count": counts[r, a, i, j].astype(np.int32),
        }
    )


def write_tables(
    folder: Path,
    *,
    runs: Any,
    log: Any,
    transitions: Any,
    config: Mapping[str, Any],
) -> Path:
    """Write the three tables of a dataset into ``folder`` (created), each with ``config`` as its metadata."""
    from swarmkit.data.io import write_table

    folder.mkdir(parents=True, exist_ok=True)
    write_table(folder / "runs.parquet", "runs", runs, config=dict(config))
    write_table(folder / "log.parquet", "log", log, config=dict(config))
    write_table(folder / "transitions.parquet", "transitions", transitions, config=dict(config))
    return folder


def counts_dataset(folder: Path, case: str, counts: np.ndarray) -> Path:
    """A minimal dataset of ``case`` whose transitions are ``counts`` (n_runs, M+1, N, N)."""
    from swarmkit.cases import get_case

    study = get_case(case)
    n_runs = counts.shape[0]
    runs = pd.DataFrame(
        {
            "run_id": np.arange(n_runs, dtype=np.int32),
            "case": case,
            "dataset": "train",
            "root_seed": 0,
            "n_robots": 3,
            "arena": "square20",
            "duration": 10.0,
            "policy_source": "random",
            "policy": [list(np.full(study.n_states * study.n_actions, 0.5)) for _ in range(n_runs)],
            "fitness": 1.0,
        }
    )
    log = pd.DataFrame(
        {
            "run_id": np.arange(n_runs, dtype=np.int32),
            "time": 0.5,
            "robot": 0,
            "x": 0.0,
            "y": 0.0,
            "heading": 0.0,
            "state": 0,
            "fitness": 1.0,
        }
    )
    config = {"case": case, "dataset": "train"}
    transitions = transitions_from_counts(counts)
    return write_tables(folder, runs=runs, log=log, transitions=transitions, config=config)


# --- Long subprocesses: a bound against hangs, not a stopwatch ---

#: Multiplies every budget below (``SWARMKIT_TEST_TIME_SCALE=3`` on a host slower than any seen so far).
TIME_SCALE = float(__import__("os").environ.get("SWARMKIT_TEST_TIME_SCALE", "1"))


class Watched:
    """The outcome of :func:`run_watched`: exit status, output, and the seconds it took."""

    def __init__(self, returncode: int, stdout: str, stderr: str, elapsed: float) -> None:
        self.returncode, self.stdout, self.stderr, self.elapsed = returncode, stdout, stderr, elapsed


def scaled(seconds: float) -> float:
    """A subprocess timeout of ``seconds`` on the slowest host seen, times ``SWARMKIT_TEST_TIME_SCALE``: every
    ``timeout=`` in the tests goes through this (tests/test_timeouts.py), so one variable loosens them all."""
    return seconds * TIME_SCALE


def run_watched(
    cmd: list[str], *, budget_s: float, stall_s: float = 900.0, what: str | None = None, **popen: Any
) -> Watched:
    """Run ``cmd`` to its end while it makes progress; fail it only when it hangs.

    Why not ``subprocess.run(timeout=...)``: a wall-clock limit picked on one host failed the end-to-end test
    on a host 2.6x slower per core while the run was still going (issue: CI independent of the host). Here the
    command is stopped only when its output has not grown for ``stall_s`` seconds (it printed nothing: hung),
    or when it passes ``budget_s`` -- a bound set at several times the longest run measured on the slowest
    host seen, never the expected duration. Both scale with ``SWARMKIT_TEST_TIME_SCALE``. The elapsed time is
    printed (``pytest -s`` or ``-rA`` shows it; ``--durations`` lists the slowest tests).
    """
    import subprocess
    import tempfile
    import time

    label = what or Path(cmd[0]).name
    budget, stall = budget_s * TIME_SCALE, stall_s * TIME_SCALE
    with tempfile.TemporaryFile("w+") as out, tempfile.TemporaryFile("w+") as err:
        t0 = last_growth = time.monotonic()
        size = 0
        proc = subprocess.Popen(cmd, stdout=out, stderr=err, text=True, **popen)
        reason = None
        while proc.poll() is None:
            time.sleep(1.0)
            now = time.monotonic()
            grown = out.tell() + err.tell()
            if grown != size:
                size, last_growth = grown, now
            if now - last_growth > stall:
                reason = f"printed nothing for {stall:.0f} s (hung?)"
            elif now - t0 > budget:
                reason = f"ran past its hang bound of {budget:.0f} s"
            if reason:
                proc.kill()
                proc.wait()
                break
        elapsed = time.monotonic() - t0
        out.seek(0)
        err.seek(0)
        stdout, stderr = out.read(), err.read()
    print(f"{label}: {elapsed:.0f} s (hang bound {budget:.0f} s)")
    if reason:
        raise AssertionError(
            f"{label} {reason}, after {elapsed:.0f} s; raise SWARMKIT_TEST_TIME_SCALE on a slower host.\n"
            + stdout[-3000:]
            + stderr[-3000:]
        )
    return Watched(proc.returncode, stdout, stderr, elapsed)


@contextlib.contextmanager
def case_registry_restored() -> Iterator[Any]:
    """swarmkit.cases with its registry and ``SWARMKIT_CASE_MODULES`` as they were, afterwards: a test that
    loads a case module (``load_case_modules``, or the CLI's ``--case-module``, which exports it in the
    environment) leaves no case behind for the next test."""
    import swarmkit.cases as cases

    cases.available_cases()
    live = (cases._registry, cases._origin, cases._source_of, cases._loaded, cases._state)
    saved = [type(part)(part) for part in live]
    env = os.environ.get(cases.ENV_VAR)
    try:
        yield cases
    finally:
        for part, old in zip(live, saved, strict=True):
            part.clear()
            part.update(old)
        if env is None:
            os.environ.pop(cases.ENV_VAR, None)
        else:
            os.environ[cases.ENV_VAR] = env


@pytest.fixture
def registry(monkeypatch):
    """swarmkit.cases with its registry restored afterwards, and SWARMKIT_CASE_MODULES empty."""
    with case_registry_restored() as cases:
        monkeypatch.setenv(cases.ENV_VAR, "")
        cases._state["env"] = ""
        yield cases


#: The longest tests, started first: `make test` runs the suite on two workers (pytest-xdist, --dist
#: worksteal), so the tiny end-to-end run (about 8 minutes of a 20-minute suite on an idle 2-core machine)
#: starts at once on one worker while the other works through the rest, instead of starting last.
LONG_FIRST = ("tests/test_workflow.py::test_tiny_config_end_to_end",)


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    """Move the tests named in :data:`LONG_FIRST` to the front (a stable sort: the rest keep their order)."""
    items.sort(key=lambda item: item.nodeid not in LONG_FIRST)
