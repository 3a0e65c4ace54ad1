"""The verdict rules of the reproduction report: how a claim's verdict follows from the numbers.

Verdicts: ``reproduced``, ``partly`` (the direction holds but not the size, or most but not all parts),
``not reproduced``, and ``not run`` (the results needed are absent — e.g. the evolutions after
``snakemake standalone``). Each rule is a small pure function of :class:`Sample` statistics or sets that
returns a :class:`Judgement`: the verdict and, for any verdict short of ``reproduced``, a one-line reason
with the numbers (the report's summary lists them). The thresholds are stated in :data:`RULES`, printed
under the report. The claims that use them are :mod:`swarmkit.report.claims`.

The rules:

- **beats** (``a`` outperforms ``b``): reproduced if mean(a) > mean(b) with Welch's t > 2; partly if
  mean(a) > mean(b) only; else not reproduced.
- **approximately** (``a ≈ b``): one tolerance rule for every "≈" of the paper, both a policy that
  "matches" another (:func:`matches`, ``b`` = the other policy's mean) and a level the paper states
  (:func:`reaches`, ``b`` = the paper's number, e.g. "F_g ≈ 3.0 at t = 200 s"). Reproduced if mean(a) is
  within ±10 % of b (|mean(a) − b| ≤ 0.1·|b|). Outside that band it is judged by the side: **above** it,
  partly (the direction of the claim holds — ours is not worse — but "≈" does not: a PR-based policy 30 %
  above a weak evolved one does not *match* it); **below** it, partly down to 25 % under b, not reproduced
  further down. Why 10 %: it is the band the one-sided rules used before, and it is about one run-to-run
  standard deviation of a policy's F_g(T) (std/mean 10–15 % for A's and B1's PR-based and evolved
  policies over 100 runs), so a difference inside it would hardly show in the paper's box plots (Fig. 7),
  while one of 30 % would.
- **sets** (S_des, S_static): reproduced if equal; partly if the Jaccard index |ours ∩ paper| /
  |ours ∪ paper| is ≥ 0.7; else not reproduced. The rule is by Jaccard, not by inclusion: a superset
  is judged as any other overlap (ours {1–5} against the paper's {1–4}: 4/5 = 0.8, partly).
- **at least** (a correlation "almost maximized"): reproduced if ≥ 0.9; partly if ≥ 0.7.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import numpy as np

REPRODUCED, PARTLY, NOT, NOT_RUN = "reproduced", "partly", "not reproduced", "not run"
VERDICTS = (REPRODUCED, PARTLY, NOT, NOT_RUN)

#: The tolerance of "≈" (matches, a level of the paper): reproduced within ±CLOSE of the reference; below
#: it, partly down to −FAR.
CLOSE, FAR = 0.10, 0.25
#: The Jaccard index from which two different sets are "partly" the same.
JACCARD_PARTLY = 0.7

#: How the verdicts are decided (printed under the table).
RULES = (
    "a beats b: reproduced if mean(a) > mean(b) with Welch's t > 2; partly if mean(a) > mean(b) only",
    "a ≈ b (a policy that matches another, or reaches a level the paper states): reproduced if mean(a) is "
    "within ±10 % of b; partly if above that band (ours is not worse, but not ≈) or at most 25 % below b; "
    "else not reproduced",
    "sets (S_des, S_static): reproduced if equal; partly if the Jaccard index is ≥ 0.7",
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


@dataclass(frozen=True)
class Judgement:
    """A verdict and why (one line; empty for ``reproduced`` and ``not run``)."""

    verdict: str
    reason: str = ""

    def __post_init__(self) -> None:
        if self.verdict not in VERDICTS:
            raise ValueError(f"unknown verdict {self.verdict!r}")
        if self.verdict in (PARTLY, NOT) and not self.reason:
            raise ValueError(f"a verdict {self.verdict!r} needs a reason")


def welch_t(a: Sample, b: Sample) -> float:
    """Welch's t of mean(a) − mean(b) (inf when both spreads are zero and the means differ)."""
    se = math.sqrt((a.std**2) / max(a.n, 1) + (b.std**2) / max(b.n, 1))
    diff = a.mean - b.mean
    if se == 0:
        return math.copysign(math.inf, diff) if diff else 0.0
    return diff / se


def beats(a: Sample, b: Sample, names: tuple[str, str] = ("a", "b")) -> Judgement:
    """``a`` outperforms ``b``: above it, and significantly (Welch's t > 2)."""
    t = welch_t(a, b)
    nums = f"{a.mean:.3g} vs {b.mean:.3g}"
    if a.mean > b.mean and t > 2.0:
        return Judgement(REPRODUCED)
    if a.mean > b.mean:
        return Judgement(PARTLY, f"{names[0]} above {names[1]} ({nums}) but not significantly (t = {t:.2g})")
    return Judgement(NOT, f"{names[0]} not above {names[1]} ({nums})")


def approximately(a: Sample, ref: float, names: tuple[str, str] = ("ours", "the reference")) -> Judgement:
    """``a ≈ ref``: the tolerance rule of the module docstring (±10 %; above it: partly; below it: partly
    down to −25 %, then not reproduced)."""
    scale = abs(ref)
    diff = a.mean - ref
    pct = 100.0 * abs(diff) / scale if scale else math.inf
    nums = f"{a.mean:.3g} vs {ref:.3g}"
    if abs(diff) <= CLOSE * scale:
        return Judgement(REPRODUCED)
    band = f"beyond the ±{CLOSE * 100:.0f} % of ≈"
    if diff > 0:
        return Judgement(PARTLY, f"{names[0]} {pct:.0f} % above {names[1]} ({nums}): {band}")
    if diff >= -FAR * scale:
        return Judgement(PARTLY, f"{names[0]} {pct:.0f} % below {names[1]} ({nums}): {band}")
    far = f"more than {FAR * 100:.0f} % under"
    return Judgement(NOT, f"{names[0]} {pct:.0f} % below {names[1]} ({nums}): {far}")


def matches(a: Sample, b: Sample, names: tuple[str, str] = ("a", "b")) -> Judgement:
    """``a`` matches ``b``: mean(a) ≈ mean(b), judged both ways (:func:`approximately`)."""
    return approximately(a, b.mean, names)


def reaches(a: Sample, level: float, name: str = "ours") -> Judgement:
    """``a`` reaches a level the paper states ("F_g ≈ level"): :func:`approximately`."""
    return approximately(a, level, (name, f"the paper's {level:g}"))


def at_least(value: float, high: float, low: float, name: str = "ours") -> Judgement:
    """Reproduced if ``value ≥ high``; partly if ``≥ low``."""
    if value >= high:
        return Judgement(REPRODUCED)
    if value >= low:
        return Judgement(PARTLY, f"{name} {value:.3g} < {high:g}")
    return Judgement(NOT, f"{name} {value:.3g} < {low:g}")


def same_set(ours: Sequence[int], paper: Sequence[int]) -> Judgement:
    """Sets: equal, or partly by the Jaccard index (≥ 0.7); a superset is judged as any other overlap."""
    from swarmkit.verify.propositions import format_ids

    a, b = set(ours), set(paper)
    if a == b:
        return Judgement(REPRODUCED)
    jaccard = len(a & b) / len(a | b)
    parts = [f"Jaccard {jaccard:.2g}"]
    if a - b:
        parts.append(f"ours adds {format_ids(sorted(a - b))}")
    if b - a:
        parts.append(f"ours lacks {format_ids(sorted(b - a))}")
    return Judgement(PARTLY if jaccard >= JACCARD_PARTLY else NOT, "; ".join(parts))
