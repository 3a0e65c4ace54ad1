"""The lanes engine (swarmkit.sim.loop_lanes): a run's result depends only on its seed, the scalar engine's
results where the summation order cannot differ, the statistics elsewhere, vector code, the fallback."""

from __future__ import annotations

import re
import warnings

import numba
import numpy as np
import pytest
from test_engine import assert_same_run, specs

from swarmkit.cases import get_case
from swarmkit.errors import SwarmkitError
from swarmkit.sim import lanes
from swarmkit.sim.arenas import random_rooms, square
from swarmkit.sim.compose import kernel
from swarmkit.sim.engine import Batch, BatchResult

SQ20 = square(20.0, "square20")
CASES = ("A", "B1", "B2", "C")


def run(case_name: str, runs, duration: float, engine: str, **kw) -> BatchResult:
    b = Batch(get_case(case_name), runs, duration, engine=engine, **kw)
    b.advance()
    return b.result()


@pytest.mark.parametrize("case_name", CASES)
def test_two_robot_runs_equal_the_scalar_engine_bit_for_bit(case_name):
    """With two robots a lattice sum has one term, so its order cannot differ: everything else (the
    controller, its draws, motion, walls, items, logs, counts) must be the scalar engine's, exactly."""
    runs = specs(case_name, [2] * 5, dataset="lanes-2")
    a = run(case_name, runs, 30.0, "scalar")
    b = run(case_name, runs, 30.0, "lanes")
    for i in range(len(runs)):
        assert_same_run(a, i, b, i)


def test_rooms_and_probes_equal_the_scalar_engine():
    """Random rooms: wall probes, the look-ahead kill outside and inside the wall grid's cells (B1)."""
    rs = np.random.default_rng(5)
    base = specs("B1", [2] * 4, dataset="lanes-rooms")
    runs = [s.__class__(2, s.policy, random_rooms(rs), s.seed) for s in base]
    a = run("B1", runs, 60.0, "scalar")
    b = run("B1", runs, 60.0, "lanes")
    for i in range(len(runs)):
        assert_same_run(a, i, b, i)


@pytest.mark.parametrize("case_name", ("A", "B1", "C"))
def test_a_runs_result_does_not_depend_on_its_group(case_name):
    """The same runs alone, in groups of other sizes, at another lane count and in another order give the
    same results (the logs included), bit for bit."""
    sizes = [12, 12, 12, 7, 12, 7, 12]
    runs = specs(case_name, sizes, dataset="lanes-groups")
    whole = run(case_name, runs, 20.0, "lanes")
    alone = run(case_name, runs[3:4] + runs[:1], 20.0, "lanes")
    assert_same_run(whole, 3, alone, 0)
    assert_same_run(whole, 0, alone, 1)
    reversed_runs = run(case_name, runs[::-1], 20.0, "lanes")
    for i in range(len(runs)):
        assert_same_run(whole, i, reversed_runs, len(runs) - 1 - i)
    old = lanes.LANES_MAX
    try:
        lanes.LANES_MAX = 2
        small = run(case_name, runs, 20.0, "lanes")
    finally:
        lanes.LANES_MAX = old
    for i in range(len(runs)):
        assert_same_run(whole, i, small, i)


def test_a_runs_result_does_not_depend_on_the_threads():
    """Groups run in parallel (prange over groups): 1 thread and 2 give the same bits."""
    from conftest import numba_threads_at_least

    numba_threads_at_least(2)
    runs = specs("B1", [9, 9, 11, 11, 11, 13], dataset="lanes-threads")
    before = numba.get_num_threads()
    try:
        numba.set_num_threads(1)
        one = run("B1", runs, 20.0, "lanes")
        numba.set_num_threads(2)
        two = run("B1", runs, 20.0, "lanes")
    finally:
        numba.set_num_threads(before)
    for i in range(len(runs)):
        assert_same_run(one, i, two, i)


def test_chunked_advance_equals_one_call():
    runs = specs("C", [11, 11, 9], dataset="lanes-chunks")
    case = get_case("C")
    whole = run("C", runs, 25.0, "lanes")
    b = Batch(case, runs, 25.0, engine="lanes")
    for k in (1, 9, 10, 33, 147):
        b.advance(k)
    b.advance()
    parts = b.result()
    for i in range(len(runs)):
        assert_same_run(whole, i, parts, i)


@pytest.mark.parametrize("case_name", ("A", "B1"))
def test_statistics_equal_the_scalar_engine(case_name):
    """Where sums of three or more neighbours differ in their last bit, runs part ways; the final F_g's
    distribution must not move: 120 runs of U{10..19} robots, means within 3 standard errors."""
    sizes = np.random.default_rng(11).integers(10, 20, 120).tolist()
    runs = specs(case_name, sizes, dataset="lanes-stats")
    case = get_case(case_name)
    duration = min(case.duration, 100.0)
    a = run(case_name, runs, duration, "scalar", log=False).fitness
    b = run(case_name, runs, duration, "lanes", log=False).fitness
    se = np.sqrt(a.var(ddof=1) / len(a) + b.var(ddof=1) / len(b))
    assert abs(a.mean() - b.mean()) <= 3 * se, (a.mean(), b.mean(), se)


def _fresh(fn, args, **drop):
    """A fresh compilation of ``fn`` for ``args``' types (a copy the cache loaded carries no assembly),
    with its own options less ``drop``'s."""
    fn(*args)  # its signature from real arrays
    opts = {k: v for k, v in fn.targetoptions.items() if k not in drop and k != "nopython"}
    fresh = numba.njit(**opts)(fn.py_func)
    fresh.compile(fn.signatures[0])
    return fresh


def _packed_double_ops(fn, args) -> int:
    """512- or 256-bit packed float64 arithmetic and comparisons in ``fn``'s machine code (an operand in
    memory or in a register)."""
    fresh = _fresh(fn, args)
    asm = fresh.inspect_asm(fresh.signatures[0])
    return len(re.findall(r"\bv(?:add|sub|mul|div|sqrt|max|min|cmp[a-z]*)pd\b[^\n]*%[yz]mm", asm))


def _noalias_arguments(fn, args, **drop) -> int:
    """Pointer arguments marked ``noalias`` in the definition of ``fn``'s own LLVM function."""
    fresh = _fresh(fn, args, **drop)
    ir = fresh.inspect_llvm(fresh.signatures[0])
    name = fn.py_func.__name__
    define = next(line for line in ir.splitlines() if line.startswith("define") and name in line)
    return define.count("noalias")


def _lane_loops():
    """The sensing, wall-cell, kinematics and commit lane loops of B1's lanes kernel, with arrays to call
    them on."""
    case = get_case("B1")
    m = kernel(case.controller, case.fitness, lanes=True)
    n, L = 6, 16
    f = lambda *s: np.zeros(s)  # noqa: E731
    i = lambda *s: np.zeros(s, np.int64)  # noqa: E731
    sense = (n, L, f(n, L), f(n, L), i(n, L), f(n, L), f(n, L), i(1, n, L))
    motion = (n, L, *(f(n, L) for _ in range(6)), f(2, n, L), i(2, n, L), f(L), f(7, n, L), i(n, L))
    commit = (n, L, 20, *(f(n, L) for _ in range(7)), i(n, L), f(7, n, L), i(n, L))
    grid = np.ones((5, L))
    cells = (n, L, f(n, L), f(n, L), grid, np.arange(L), np.zeros((L, 3), np.int32), i(2, n, L))
    loops = (m.sense_lanes, m.cells_lanes, m.motion_lanes, m.commit_lanes)
    return list(zip(loops, (sense, cells, motion, commit), strict=True))


@pytest.mark.skipif(not lanes.numba_tested(), reason="the lanes engine falls back on this numba")
def test_lane_loops_compile_to_vector_code():
    """The sensing, the wall cells, the kinematics and the commit must compile to SIMD code: a numba or
    LLVM change that makes them scalar fails here rather than slowing every run down in silence. Their
    arrays' pointers must be marked ``noalias``: without, LLVM vectorises behind run-time overlap checks,
    which measured 1.4-2.2x slower for the sensing (docs/performance.md, "The lanes engine")."""
    for fn, args in _lane_loops():
        assert _packed_double_ops(fn, args) >= 5, fn.__name__
        marked = _noalias_arguments(fn, args)
        assert marked >= 6 and marked > _noalias_arguments(fn, args, _noalias=True), fn.__name__


def test_other_numba_falls_back_to_the_scalar_engine_with_one_warning(monkeypatch):
    monkeypatch.setattr(lanes, "TESTED_NUMBA", ("0.1",))
    monkeypatch.setattr(lanes, "_WARNED", set())
    runs = specs("A", [3])
    with pytest.warns(RuntimeWarning, match="lanes engine is tested with numba"):
        b = Batch(get_case("A"), runs, 1.0, engine="lanes")
    assert b.engine == "scalar"
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert Batch(get_case("A"), runs, 1.0, engine="lanes").engine == "scalar"  # warned once


def test_the_engine_is_chosen_by_the_environment(monkeypatch):
    runs = specs("A", [3])
    monkeypatch.setenv("SWARMKIT_ENGINE", "lanes")
    assert Batch(get_case("A"), runs, 1.0).engine == ("lanes" if lanes.numba_tested() else "scalar")
    monkeypatch.setenv("SWARMKIT_ENGINE", "simd")
    with pytest.raises(SwarmkitError, match=r"\$SWARMKIT_ENGINE='simd': expected one of scalar, lanes"):
        Batch(get_case("A"), runs, 1.0)
    monkeypatch.delenv("SWARMKIT_ENGINE")
    assert Batch(get_case("A"), runs, 1.0).engine == "scalar"


def test_groups_are_one_size_and_cover_every_run_once():
    n = np.array([5, 7, 5, 5, 7, 9, 5])
    order, start, size = lanes.groups(n, lanes_max=2)
    assert sorted(order.tolist()) == list(range(len(n)))
    for g in range(len(size)):
        members = order[start[g] : start[g + 1]]
        assert 1 <= len(members) <= 2
        assert set(n[members].tolist()) == {size[g]}
    assert list(size) == sorted(size, reverse=True)
