"""Turn dataset tables into the arrays the framework learns from.

* :func:`state_fractions`: Model 1's samples, P_s(t) (fraction of robots per local state) and F_g(t), per run.
* :func:`count_arrays`: Model 2's per-run transition counts as dense arrays ``C[run, action, from, to]``.

Both are vectorised over the whole table (no Python loop over rows or samples): a training set has millions
of log rows, and these run every time a model is (re)built, also inside the hybrid evolution loop.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any, NamedTuple

import numba as nb
import numpy as np
import pandas as pd
import pyarrow as pa

from swarmkit.errors import SwarmkitError


class RunSamples(NamedTuple):
    """Model 1's samples of one run, in time order."""

    run_id: int
    times: np.ndarray  # (n_samples,) float64 [s]
    P_s: np.ndarray  # (n_samples, n_states) float64, rows sum to 1
    F_g: np.ndarray  # (n_samples,) float64


def _column(table: Any, name: str) -> np.ndarray:
    """A column of a pandas DataFrame or a pyarrow Table as a numpy array; a clear error if it is absent."""
    if isinstance(table, pd.DataFrame):
        if name not in table.columns:
            raise SwarmkitError(f"table has no column {name!r}; expected the columns of docs/formats.md")
        return table[name].to_numpy()
    if isinstance(table, pa.Table):
        if name not in table.column_names:
            raise SwarmkitError(f"table has no column {name!r}; expected the columns of docs/formats.md")
        return table.column(name).to_numpy()
    raise TypeError(f"expected a pandas DataFrame or a pyarrow Table, got {type(table)}")


@nb.njit(cache=True)
def _count_states(
    run: np.ndarray, time: np.ndarray, state: np.ndarray, n_states: int
) -> tuple[np.ndarray, np.ndarray, bool]:
    """One pass over the log rows: per sample (a run of equal (run, time)), the robots in each state.

    Returns the counts (n_samples, n_states), each sample's first row, and whether the rows were in
    (run, time) order (if not, the caller sorts and calls again). A single compiled pass: the numpy version
    needed five temporaries of the table's length and took ~1 s cold on a training set.
    """
    n = len(run)
    n_samples = 0
    in_order = True
    for i in range(n):
        if i == 0 or run[i] != run[i - 1] or time[i] != time[i - 1]:
            n_samples += 1
            if i > 0 and (run[i] < run[i - 1] or (run[i] == run[i - 1] and time[i] < time[i - 1])):
                in_order = False
    counts = np.zeros((n_samples, n_states), dtype=np.int64)
    first = np.empty(n_samples, dtype=np.int64)
    k = -1
    for i in range(n):
        if i == 0 or run[i] != run[i - 1] or time[i] != time[i - 1]:
            k += 1
            first[k] = i
        s = state[i]
        if s >= 0:
            counts[k, s] += 1
    return counts, first, in_order


def state_fractions(log: pd.DataFrame | pa.Table, n_states: int) -> list[RunSamples]:
    """Per run (ascending run id): the times, P_s (fractions over robots that have a state) and F_g.

    A sample is one (run, time). Robots with state -1 (no decision yet, e.g. a forager that has not reached
    the nest) are left out of the fractions; a sample where no robot has a state is dropped (it carries no
    information about the state distribution). A run whose samples are all dropped is still listed, with
    zero samples, so the list lines up with the runs of the log. F_g is the sample's fitness (the log holds
    it on every robot's row; the first row's value is taken).
    """
    if n_states < 1:
        raise ValueError(f"n_states must be >= 1, got {n_states}")
    run = _column(log, "run_id")
    time = _column(log, "time")
    state = _column(log, "state")
    fitness = _column(log, "fitness")
    if len(run) == 0:
        return []
    lo, hi = int(state.min()), int(state.max())
    if lo < -1 or hi >= n_states:
        bad = lo if lo < -1 else hi
        raise SwarmkitError(f"log: state {bad} out of range; expected -1 (none) or 0..{n_states - 1}")
    # The schema's dtypes (no copy for a table read from disk), so the kernel compiles once.
    run = run.astype(np.int32, copy=False)
    time = time.astype(np.float32, copy=False)
    state = state.astype(np.int8, copy=False)
    counts, first, in_order = _count_states(run, time, state, n_states)
    if not in_order:  # rows of one sample must be contiguous: the writer's (run, time, robot) order, or sort
        order = np.lexsort((time, run))
        run, time, state, fitness = run[order], time[order], state[order], fitness[order]
        counts, first, in_order = _count_states(run, time, state, n_states)
    counts = counts.astype(np.float64)
    totals = counts.sum(axis=1)
    keep = totals > 0

    s_run = run[first].astype(np.int64)
    s_time = time[first].astype(np.float64)
    s_fit = fitness[first].astype(np.float64)
    runs_all = np.unique(s_run)
    k_run, k_time, k_fit = s_run[keep], s_time[keep], s_fit[keep]
    k_p = counts[keep] / totals[keep, None]
    bounds = np.searchsorted(k_run, runs_all, side="left")
    ends = np.searchsorted(k_run, runs_all, side="right")
    return [
        RunSamples(int(r), k_time[a:b], k_p[a:b], k_fit[a:b])
        for r, a, b in zip(runs_all.tolist(), bounds.tolist(), ends.tolist(), strict=True)
    ]


def count_arrays(
    transitions: pd.DataFrame | pa.Table,
    n_states: int,
    n_actions: int,
    run_ids: int | Sequence[int] | np.ndarray | None = None,
) -> np.ndarray:
    """Dense per-run transition counts: int64 ``(n_runs, n_actions + 1, n_states, n_states)``, C[from, to].

    Index ``n_actions`` of the second axis is the environment (``action == -1`` in the table). ``run_ids``
    fixes the runs and their order: an int n means runs 0..n-1, a sequence gives the ids (runs without any
    transition then get an all-zero array); None takes the distinct run ids of the table, ascending (which
    misses runs that had no transition: pass the runs table's ids when that matters).
    """
    run = _column(transitions, "run_id").astype(np.int64, copy=False)
    src = _column(transitions, "from_state").astype(np.int64, copy=False)
    dst = _column(transitions, "to_state").astype(np.int64, copy=False)
    act = _column(transitions, "action").astype(np.int64, copy=False)
    cnt = _column(transitions, "count").astype(np.int64, copy=False)
    if run_ids is None:
        ids = np.unique(run)
    elif isinstance(run_ids, int | np.integer):
        ids = np.arange(int(run_ids), dtype=np.int64)
    else:
        ids = np.asarray(run_ids, dtype=np.int64)
        if len(np.unique(ids)) != len(ids):
            raise ValueError("run_ids must be distinct")
    for name, values, lo, hi in (
        ("from_state", src, 0, n_states - 1),
        ("to_state", dst, 0, n_states - 1),
        ("action", act, -1, n_actions - 1),
    ):
        bad = (values < lo) | (values > hi)
        if bad.any():
            raise SwarmkitError(
                f"transitions: {name} {int(values[bad][0])} out of range; expected {lo}..{hi}"
            )
    if (cnt < 0).any():
        raise SwarmkitError(f"transitions: negative count {int(cnt[cnt < 0][0])}; expected counts >= 0")
    shape = (len(ids), n_actions + 1, n_states, n_states)
    if len(ids) == 0:
        if len(run):
            raise SwarmkitError(f"transitions: run id {int(run[0])} is not among the requested run ids")
        return np.zeros(shape, dtype=np.int64)
    order = np.argsort(ids, kind="stable")
    sorted_ids = ids[order]
    pos = np.minimum(np.searchsorted(sorted_ids, run), len(ids) - 1)
    found = sorted_ids[pos] == run
    if not np.all(found):
        raise SwarmkitError(f"transitions: run id {int(run[~found][0])} is not among the requested run ids")
    row = order[pos]
    action_index = np.where(act < 0, n_actions, act)
    flat = ((row * (n_actions + 1) + action_index) * n_states + src) * n_states + dst
    out = np.zeros(int(np.prod(shape)), dtype=np.int64)
    np.add.at(out, flat, cnt)
    return out.reshape(shape)
