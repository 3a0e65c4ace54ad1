"""The two-sample tests of swarmkit.evaluate.stats against closed forms and textbook values."""

from __future__ import annotations

import math

import numpy as np
import pytest

from swarmkit.evaluate.stats import betainc, mann_whitney, paired_t, t_two_sided_p, welch_t


def test_t_distribution_closed_forms() -> None:
    assert t_two_sided_p(1.0, 1.0) == pytest.approx(0.5, abs=1e-12)  # Cauchy
    for t in (0.3, 2.0, 7.5):  # df = 2: P(|T| > t) = 1 - t / sqrt(2 + t^2)
        assert t_two_sided_p(t, 2.0) == pytest.approx(1 - t / math.sqrt(2 + t * t), rel=1e-10)
    assert t_two_sided_p(2.228138851986, 10.0) == pytest.approx(0.05, rel=1e-8)  # table value
    assert t_two_sided_p(1.959963984540, 1e7) == pytest.approx(0.05, rel=1e-5)  # the normal limit
    assert t_two_sided_p(0.0, 5.0) == pytest.approx(1.0)


def test_betainc_symmetry_and_uniform() -> None:
    assert betainc(1.0, 1.0, 0.37) == pytest.approx(0.37)
    assert betainc(2.5, 4.0, 0.3) == pytest.approx(1.0 - betainc(4.0, 2.5, 0.7), rel=1e-12)


def test_welch_by_hand() -> None:
    a = np.array([1.0, 2.0, 3.0, 4.0, 5.0])
    b = np.array([2.0, 4.0, 6.0, 8.0, 10.0, 12.0])
    va, vb = a.var(ddof=1) / 5, b.var(ddof=1) / 6
    res = welch_t(a, b)
    assert res.statistic == pytest.approx((3.0 - 7.0) / math.sqrt(va + vb))
    assert res.df == pytest.approx((va + vb) ** 2 / (va**2 / 4 + vb**2 / 5))
    assert res.p == pytest.approx(t_two_sided_p(res.statistic, res.df))
    assert 0.02 < res.p < 0.06


def test_paired_t_by_hand() -> None:
    """The differences' one-sample t: pairing removes what both members of a pair share."""
    a = np.array([1.0, 5.0, 2.0, 8.0, 4.0])
    d = np.array([0.3, 0.1, 0.4, 0.2, 0.5])
    res = paired_t(a, a + d)
    assert res.statistic == pytest.approx(d.mean() / (d.std(ddof=1) / math.sqrt(5)))
    assert res.df == 4 and res.p == pytest.approx(t_two_sided_p(res.statistic, 4))
    assert abs(welch_t(a + d, a).statistic) < 0.2 < 4.0 < res.statistic  # unpaired, the shift is lost
    with pytest.raises(ValueError, match="paired scores"):
        paired_t(a, a[:3])


def test_mann_whitney() -> None:
    res = mann_whitney([1.0, 2.0, 3.0], [4.0, 5.0, 6.0])
    assert res.statistic == 0.0
    assert res.p == pytest.approx(0.0808556, rel=1e-4)  # asymptotic, continuity corrected
    tied = mann_whitney([1.0, 1.0, 2.0, 3.0], [1.0, 2.0, 2.0, 4.0])
    assert tied.statistic == pytest.approx(6.0) and 0.3 < tied.p <= 1.0
    assert mann_whitney([3.0] * 5, [3.0] * 5).p == 1.0
