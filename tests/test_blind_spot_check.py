"""check-blind-spots (swarmkit.steps.blind_spot_check): the runs' choice between the pinned and the unpinned
optimum, on real simulations of B1 at a small scale, and its decision rule."""

from __future__ import annotations

import math

import numpy as np
import pytest

from swarmkit.cases import get_case
from swarmkit.errors import SwarmkitError
from swarmkit.evaluate.stats import paired_t
from swarmkit.model2.estimator import mean_random_policy
from swarmkit.policy import Policy, read_policy, write_policy
from swarmkit.steps import blind_spot_check as bsc


def test_paired_t_and_the_choice():
    rng = np.random.default_rng(0)
    base = rng.normal(1.0, 0.3, size=30)
    better = base + 0.2 + rng.normal(0, 0.05, size=30)  # the same starts, a clear gain: unpin
    assert bsc.choose(base, better, 2.0)[0] == "unpinned" and bsc.choose(base, better, 2.0)[1] > 10
    assert bsc.choose(better, base, 2.0)[0] == "pinned"  # a clear loss: keep the pins
    noise = base + rng.normal(0, 0.05, size=30)  # no gain: the pins stay (the safe default)
    chosen, t = bsc.choose(base, noise, 2.0)
    assert chosen == "pinned" and abs(t) < 2.5
    zero = np.zeros(5)
    assert paired_t(zero, zero).statistic == 0.0
    assert (
        paired_t(zero, zero + 0.1).statistic == math.inf and paired_t(zero, zero - 0.1).statistic == -math.inf
    )
    with pytest.raises(ValueError, match="paired scores"):
        bsc.choose(base, base[:3], 2.0)


def _files(tmp_path, spots):
    """A B1 'pinned' file (the training row in state 0, the rest: always +1.0 rad/s) and its 'unpinned'
    twin (state 0 too turns at +1.0 rad/s: lone robots circle on the spot)."""
    case = get_case("B1")
    n, m = case.n_states, case.n_actions
    pinned = np.zeros((n, m))
    pinned[:, 3] = 1.0  # turn -0.1 rad/s: drive almost straight
    pinned[0] = mean_random_policy(n, m)[0]
    unpinned = pinned.copy()
    unpinned[0] = 0.0
    unpinned[0, 7] = 1.0
    meta = {"blind_spots": spots, "blind_spot_delta": 0.05}
    write_policy(tmp_path / "pinned.yaml", Policy("B1", pinned, meta))
    write_policy(
        tmp_path / "unpinned.yaml", Policy("B1", unpinned, {"blind_spots": [], "blind_spot_delta": None})
    )
    return case


def _run(tmp_path, case, out, **kw):
    settings = bsc.Settings(**({"runs": 3, "robots": 6, "duration": 10.0, "seed": 5, "progress": False} | kw))
    inputs = bsc.Inputs(case=case, pinned=tmp_path / "pinned.yaml", unpinned=tmp_path / "unpinned.yaml")
    return bsc.run(settings, inputs, bsc.Outputs(policy=tmp_path / out))


def test_the_check_simulates_both_and_records_its_choice(tmp_path):
    case = _files(tmp_path, [0])
    policy = _run(tmp_path, case, "a.yaml")
    check = policy.metadata["blind_spot_check"]
    assert check["one_step_blind_spots"] == [0] and check["pinned"]["n"] == check["unpinned"]["n"] == 3
    assert check["chosen"] in ("pinned", "unpinned") and check["series"] == bsc.CHECK_SERIES
    expected = read_policy(tmp_path / f"{check['chosen']}.yaml", case="B1")
    np.testing.assert_array_equal(policy.matrix, expected.matrix)
    assert policy.metadata["blind_spots"] == ([0] if check["chosen"] == "pinned" else [])
    assert policy.metadata["blind_spot_delta"] == 0.05  # the one-step test looked, either way
    again = _run(tmp_path, case, "b.yaml")  # a run's result depends only on its seed
    assert (tmp_path / "a.yaml").read_bytes() == (tmp_path / "b.yaml").read_bytes()
    assert again.metadata == policy.metadata
    # t_min decides: an unreachable bar keeps the pins whatever the runs said
    kept = _run(tmp_path, case, "c.yaml", t_min=1e9)
    assert kept.metadata["blind_spot_check"]["chosen"] == "pinned" and kept.metadata["blind_spots"] == [0]


def test_nothing_to_check_simulates_nothing(tmp_path):
    case = _files(tmp_path, [])
    policy = _run(tmp_path, case, "a.yaml", duration=1e9)  # a run this long would never end
    assert policy.metadata["blind_spot_check"]["reason"].startswith("no one-step blind spot")
    case = _files(tmp_path, [0])
    policy = _run(tmp_path, case, "b.yaml", runs=0, duration=1e9)
    assert policy.metadata["blind_spot_check"]["reason"].startswith("check_runs 0")
    assert policy.metadata["blind_spots"] == [0]


def test_an_unpinned_file_that_pins_is_refused(tmp_path):
    case = _files(tmp_path, [0])
    p = read_policy(tmp_path / "pinned.yaml", case="B1")
    write_policy(tmp_path / "unpinned.yaml", p)
    with pytest.raises(SwarmkitError, match="unpinned.yaml pins states \\[0\\]"):
        _run(tmp_path, case, "a.yaml")
