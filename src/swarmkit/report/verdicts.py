"""The verdict rules of the reproduction report: how a claim's verdict follows from the numbers.

Verdicts: ``reproduced``, ``partly`` (the direction holds but not the size, or most but not all parts),
``not reproduced``, and ``not run`` (the results needed are absent — e.g. the evolutions after
``snakemake standalone``). Each rule is a small pure function of :class:`Sample` statistics or sets; the
thresholds are stated in :data:`RULES`, printed under the report. The claims that use them are
:mod:`swarmkit.report.claims`.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import numpy as np

REPRODUCED, PARTLY, NOT, NOT_RUN = "reproduced", "partly", "not reproduced", "not run"
VERDICTS = (REPRODUCED, PARTLY, NOT, NOT_RUN)

#: How the verdicts are decided (printed under the table).
RULES = (
    "a beats b: reproduced if mean(a) > mean(b) with Welch's t > 2; partly if mean(a) > mean(b) only",
    "a matches b: reproduced if mean(a) ≥ 0.9 · mean(b); partly if ≥ 0.75 · mean(b)",
    "a reaches x (a number of the paper): reproduced if mean(a) ≥ 0.9 · x; partly if ≥ 0.75 · x",
    "sets: reproduced if equal; partly if the Jaccard index is ≥ 0.7",
    "correlation almost maximal: reproduced if ≥ 0.9 on VS1; partly if ≥ 0.7",
)


@dataclass(frozen=True)
class Sample:
    """mean ± std over n values."""

    mean: float
    std: float
    n: int

    @classmethod
    def of(cls, values: Iterable[float]) -> Sample:
        v = np.asarray(list(values), dtype=np.float64)
        if v.size == 0:
            raise ValueError("no values")
        return cls(float(v.mean()), float(v.std(ddof=1)) if v.size > 1 else 0.0, int(v.size))

    def __str__(self) -> str:
        return f"{self.mean:.3g} ± {self.std:.2g} (n = {self.n})"


def welch_t(a: Sample, b: Sample) -> float:
    """Welch's t of mean(a) − mean(b) (inf when both spreads are zero and the means differ)."""
    se = math.sqrt((a.std**2) / max(a.n, 1) + (b.std**2) / max(b.n, 1))
    diff = a.mean - b.mean
    if se == 0:
        return math.copysign(math.inf, diff) if diff else 0.0
    return diff / se


def beats(a: Sample, b: Sample) -> str:
    if a.mean > b.mean and welch_t(a, b) > 2.0:
        return REPRODUCED
    return PARTLY if a.mean > b.mean else NOT


def matches(a: Sample, b: Sample) -> str:
    ref = abs(b.mean)
    if a.mean >= b.mean - 0.1 * ref:
        return REPRODUCED
    return PARTLY if a.mean >= b.mean - 0.25 * ref else NOT


def reaches(a: Sample, target: float) -> str:
    if a.mean >= 0.9 * target:
        return REPRODUCED
    return PARTLY if a.mean >= 0.75 * target else NOT


def same_set(ours: Sequence[int], paper: Sequence[int]) -> str:
    a, b = set(ours), set(paper)
    if a == b:
        return REPRODUCED
    jaccard = len(a & b) / len(a | b) if a | b else 1.0
    return PARTLY if jaccard >= 0.7 else NOT
