"""The seeding contract's child streams: each is the child numpy's ``spawn`` gives a fresh sequence."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from swarmkit import seeding


@settings(max_examples=50, deadline=None)
@given(
    root=st.integers(0, 2**40),
    run=st.integers(0, 10**6),
    spawned=st.integers(0, 3),
    role=st.sampled_from(seeding.STREAMS),
)
def test_one_stream_is_the_child_run_streams_gives(root: int, run: int, spawned: int, role: str) -> None:
    fresh = seeding.run_seed(root, "B1", "train", run)
    expected = fresh.spawn(len(seeding.STREAMS))[seeding.STREAMS.index(role)].generate_state(8)
    used = seeding.run_seed(root, "B1", "train", run)
    used.spawn(spawned)  # a sequence that has spawned already: stream() does not depend on it
    got = seeding.stream(used, role)
    assert np.array_equal(got.generate_state(8), expected)
    assert used.n_children_spawned == spawned  # and it spawns nothing itself


def test_an_unknown_stream_is_named() -> None:
    with pytest.raises(ValueError, match="unknown stream 'spwan'; expected one of policy, arena"):
        seeding.stream(seeding.run_seed(0, "A", "train", 0), "spwan")
