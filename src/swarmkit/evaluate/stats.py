"""Two-sample tests for comparing final fitness between engines or policies (no SciPy needed).

- :func:`welch_t`: Welch's unequal-variance t test; the two-sided p value from the Student t distribution
  with Welch-Satterthwaite degrees of freedom, through the regularised incomplete beta function
  (``p = I_{df/(df+t^2)}(df/2, 1/2)``), evaluated by its continued fraction (modified Lentz), accurate to
  ~1e-12 relative.
- :func:`mann_whitney`: the Mann-Whitney U test, two-sided, normal approximation with tie correction and
  continuity correction (the usual large-sample form; fine for n >= 20 per group, which is all we use).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np


def _betacf(a: float, b: float, x: float) -> float:
    """Continued fraction of the incomplete beta function (modified Lentz)."""
    tiny = 1e-300
    qab = a + b
    qap = a + 1.0
    qam = a - 1.0
    c = 1.0
    d = 1.0 - qab * x / qap
    d = tiny if abs(d) < tiny else d
    d = 1.0 / d
    h = d
    for m in range(1, 10_000):
        m2 = 2 * m
        aa = m * (b - m) * x / ((qam + m2) * (a + m2))
        d = 1.0 + aa * d
        d = tiny if abs(d) < tiny else d
        c = 1.0 + aa / c
        c = tiny if abs(c) < tiny else c
        d = 1.0 / d
        h *= d * c
        aa = -(a + m) * (qab + m) * x / ((a + m2) * (qap + m2))
        d = 1.0 + aa * d
        d = tiny if abs(d) < tiny else d
        c = 1.0 + aa / c
        c = tiny if abs(c) < tiny else c
        d = 1.0 / d
        delta = d * c
        h *= delta
        if abs(delta - 1.0) < 1e-15:
            break
    return h


def betainc(a: float, b: float, x: float) -> float:
    """The regularised incomplete beta function I_x(a, b), a, b > 0, 0 <= x <= 1."""
    if x <= 0.0:
        return 0.0
    if x >= 1.0:
        return 1.0
    ln_front = math.lgamma(a + b) - math.lgamma(a) - math.lgamma(b) + a * math.log(x) + b * math.log1p(-x)
    front = math.exp(ln_front)
    if x < (a + 1.0) / (a + b + 2.0):
        return front * _betacf(a, b, x) / a
    return 1.0 - front * _betacf(b, a, 1.0 - x) / b


def t_two_sided_p(t: float, df: float) -> float:
    """Two-sided p value of Student's t distribution with ``df`` degrees of freedom."""
    if not math.isfinite(t):
        return 0.0
    return betainc(0.5 * df, 0.5, df / (df + t * t))


@dataclass(frozen=True)
class TestResult:
    statistic: float
    p: float
    df: float | None = None


def welch_t(a: Sequence[float], b: Sequence[float]) -> TestResult:
    """Welch's t test of mean(a) = mean(b): t, the two-sided p and the Welch-Satterthwaite df."""
    x = np.asarray(a, dtype=np.float64)
    y = np.asarray(b, dtype=np.float64)
    if x.size < 2 or y.size < 2:
        raise ValueError("Welch's t test needs at least 2 values per sample")
    vx = x.var(ddof=1) / x.size
    vy = y.var(ddof=1) / y.size
    diff = x.mean() - y.mean()
    if vx + vy == 0.0:
        if diff == 0.0:
            return TestResult(0.0, 1.0, None)
        return TestResult(math.copysign(math.inf, diff), 0.0, None)
    t = diff / math.sqrt(vx + vy)
    df = (vx + vy) ** 2 / (vx**2 / (x.size - 1) + vy**2 / (y.size - 1))
    return TestResult(float(t), float(t_two_sided_p(t, df)), float(df))


def paired_t(a: Sequence[float], b: Sequence[float]) -> TestResult:
    """The paired t test of mean(b − a) = 0 (``a[j]`` and ``b[j]``: one pair, e.g. two policies from the
    same start): t, the two-sided p and n − 1 degrees of freedom; ±inf (p 0) for a constant non-zero
    difference, 0 (p 1) for none at all."""
    x = np.asarray(a, dtype=np.float64)
    y = np.asarray(b, dtype=np.float64)
    if x.shape != y.shape or x.ndim != 1 or x.size < 2:
        raise ValueError(
            f"paired scores of shapes {x.shape} and {y.shape}: a paired t test needs two equal 1-D samples of"
            " at least 2"
        )
    d = y - x
    mean, sd = float(d.mean()), float(d.std(ddof=1))
    df = float(d.size - 1)
    if sd == 0.0:
        return TestResult(0.0, 1.0, df) if mean == 0.0 else TestResult(math.copysign(math.inf, mean), 0.0, df)
    t = mean / (sd / math.sqrt(d.size))
    return TestResult(float(t), float(t_two_sided_p(t, df)), df)


def _rank(values: np.ndarray) -> np.ndarray:
    """Ranks 1..n with ties given their average rank."""
    order = np.argsort(values, kind="mergesort")
    ranks = np.empty(values.size, dtype=np.float64)
    sorted_v = values[order]
    i = 0
    while i < values.size:
        j = i
        while j + 1 < values.size and sorted_v[j + 1] == sorted_v[i]:
            j += 1
        ranks[order[i : j + 1]] = 0.5 * (i + j) + 1.0
        i = j + 1
    return ranks


def mann_whitney(a: Sequence[float], b: Sequence[float]) -> TestResult:
    """Mann-Whitney U of a against b (U = pairs with a > b, ties counted half) and its two-sided p
    (normal approximation, tie and continuity corrected)."""
    x = np.asarray(a, dtype=np.float64)
    y = np.asarray(b, dtype=np.float64)
    n1, n2 = x.size, y.size
    if n1 < 1 or n2 < 1:
        raise ValueError("the Mann-Whitney test needs values in both samples")
    both = np.concatenate([x, y])
    ranks = _rank(both)
    u = float(ranks[:n1].sum() - n1 * (n1 + 1) / 2.0)
    n = n1 + n2
    _, counts = np.unique(both, return_counts=True)
    tie = float(((counts**3) - counts).sum())
    var = n1 * n2 / 12.0 * ((n + 1) - tie / (n * (n - 1))) if n > 1 else 0.0
    mu = n1 * n2 / 2.0
    if var <= 0.0:
        return TestResult(u, 1.0)
    z = (abs(u - mu) - 0.5) / math.sqrt(var)
    z = max(z, 0.0)
    return TestResult(u, float(math.erfc(z / math.sqrt(2.0))))
