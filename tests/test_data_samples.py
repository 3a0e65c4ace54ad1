"""state_fractions and count_arrays on hand-made tables."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from conftest import transitions_table
from hypothesis import given, settings
from hypothesis import strategies as st

from swarmkit.data.samples import count_arrays, state_fractions
from swarmkit.errors import SwarmkitError


def _log(rows: list[tuple[int, float, int, float]]) -> pd.DataFrame:
    """rows of (run_id, time, state, fitness); robots numbered within each sample."""
    df = pd.DataFrame(rows, columns=["run_id", "time", "state", "fitness"])
    df["robot"] = df.groupby(["run_id", "time"]).cumcount()
    return df


def test_fractions_over_robots_that_have_a_state():
    log = _log(
        [
            # run 0, t=0.5: states 1, 1, -1, 2 -> fractions over the 3 robots with a state
            (0, 0.5, 1, 4.0),
            (0, 0.5, 1, 4.0),
            (0, 0.5, -1, 4.0),
            (0, 0.5, 2, 4.0),
            # run 0, t=1.0: nobody has a state -> dropped
            (0, 1.0, -1, 5.0),
            (0, 1.0, -1, 5.0),
            (0, 1.0, -1, 5.0),
            (0, 1.0, -1, 5.0),
            # run 0, t=1.5: all in state 0
            (0, 1.5, 0, 6.0),
            (0, 1.5, 0, 6.0),
            (0, 1.5, 0, 6.0),
            (0, 1.5, 0, 6.0),
            # run 3 (ids need not be contiguous): one robot, never a state
            (3, 0.5, -1, 1.0),
            # run 2: one robot in state 2
            (2, 0.5, 2, 2.5),
        ]
    )
    out = state_fractions(log, 3)
    assert [r.run_id for r in out] == [0, 2, 3]  # ascending run id, run 3 kept with no samples
    r0 = out[0]
    np.testing.assert_array_equal(r0.times, [0.5, 1.5])
    np.testing.assert_allclose(r0.P_s, [[0, 2 / 3, 1 / 3], [1, 0, 0]])
    np.testing.assert_array_equal(r0.F_g, [4.0, 6.0])
    assert r0.P_s.dtype == np.float64 and r0.F_g.dtype == np.float64
    np.testing.assert_allclose(out[1].P_s, [[0, 0, 1]])
    assert out[2].P_s.shape == (0, 3) and out[2].times.shape == (0,)


def test_fractions_do_not_depend_on_row_order():
    rng = np.random.default_rng(3)
    rows = [
        (r, 0.5 * s, int(rng.integers(-1, 4)), float(r + s))
        for r in range(4)
        for s in range(1, 6)
        for _ in range(3)
    ]
    log = _log(rows)
    shuffled = log.sample(frac=1.0, random_state=1)
    a, b = state_fractions(log, 4), state_fractions(shuffled, 4)
    for x, y in zip(a, b, strict=True):
        assert x.run_id == y.run_id
        np.testing.assert_array_equal(x.times, y.times)
        np.testing.assert_allclose(x.P_s, y.P_s)
        np.testing.assert_array_equal(x.F_g, y.F_g)


def test_fractions_reject_out_of_range_states():
    with pytest.raises(SwarmkitError, match="state 5 out of range"):
        state_fractions(_log([(0, 0.5, 5, 1.0)]), 5)
    with pytest.raises(SwarmkitError, match="state -2 out of range"):
        state_fractions(_log([(0, 0.5, -2, 1.0)]), 5)
    assert state_fractions(_log([]), 3) == []


def test_count_arrays_layout():
    tr = transitions_table([(0, 1, 2, 0, 3), (0, 2, 1, -1, 4), (5, 0, 0, 1, 7), (5, 0, 0, 1, 1)])
    c = count_arrays(tr, 3, 2, run_ids=[5, 0, 9])
    assert c.shape == (3, 3, 3, 3) and c.dtype == np.int64
    assert c[1, 0, 1, 2] == 3  # run 0, action 0, C[from=1, to=2]
    assert c[1, 2, 2, 1] == 4  # run 0, environment at index n_actions
    assert c[0, 1, 0, 0] == 8  # run 5: duplicates summed
    assert c[2].sum() == 0  # run 9: no transitions
    assert c.sum() == 15
    # int -> runs 0..n-1; None -> the table's run ids, ascending
    assert count_arrays(tr, 3, 2, run_ids=6).shape[0] == 6
    np.testing.assert_array_equal(count_arrays(tr, 3, 2)[[1, 0]], c[:2])


def test_count_arrays_errors():
    with pytest.raises(SwarmkitError, match="to_state 3 out of range"):
        count_arrays(transitions_table([(0, 0, 3, 0, 1)]), 3, 1)
    with pytest.raises(SwarmkitError, match="action 1 out of range"):
        count_arrays(transitions_table([(0, 0, 0, 1, 1)]), 3, 1)
    with pytest.raises(SwarmkitError, match="run id 4 is not among"):
        count_arrays(transitions_table([(4, 0, 0, 0, 1)]), 3, 1, run_ids=[0, 1])
    with pytest.raises(SwarmkitError, match="negative count"):
        count_arrays(transitions_table([(0, 0, 0, 0, -1)]), 3, 1)


@settings(max_examples=60, deadline=None)
@given(
    st.integers(1, 5).flatmap(
        lambda n_states: st.tuples(
            st.just(n_states),
            st.integers(1, 3),
            st.lists(
                st.tuples(
                    st.integers(0, 6),
                    st.integers(0, n_states - 1),
                    st.integers(0, n_states - 1),
                    st.integers(-1, 2),
                    st.integers(0, 10_000),
                ),
                max_size=40,
            ),
        )
    )
)
def test_count_arrays_conserve_counts(args):
    n_states, n_actions, rows = args
    rows = [(r, f, t, min(a, n_actions - 1), c) for r, f, t, a, c in rows]
    tr = transitions_table(rows)
    c = count_arrays(tr, n_states, n_actions, run_ids=7)
    assert c.sum() == sum(r[4] for r in rows)
    for run in range(7):
        assert c[run].sum() == sum(r[4] for r in rows if r[0] == run)
    env = sum(r[4] for r in rows if r[3] == -1)
    assert c[:, n_actions].sum() == env
