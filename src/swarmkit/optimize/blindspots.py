"""Blind-spot states: local states where Model 2 has no evidence that the robot's choice matters.

Why. Model 2 predicts the *next* local state. In some states every action leads to the same next-state
distribution, as far as the data can tell: in B1 and B2, a robot with no neighbour (state 0) sees nobody
whatever it does, so ``Â_k(0, ·)`` is the same row for all eight actions (P(0 → 0 | a) = 0.88–0.89, within
noise). F_pr is then indifferent to that row and the optimiser picks an arbitrary action — for B1 a turn on
the spot, so lone robots circle forever and never meet anyone, which the one-step model cannot see. The fix
is to keep such rows at the policy the data were collected with (the mean random policy), which is known to
let lone robots explore: the optimiser only decides where the model has evidence.

The statistic. For state ``s`` and the action rows ``Â_k(s, ·)`` the effect size is

    D_s = max_k TV(Â_k(s, ·), pooled),   TV(p, q) = ½ Σ_j |p_j − q_j|,

with ``pooled`` the count-weighted mean of the action rows (the row of the training policy): how far the
most different action moves the next-state distribution from the average one (0: the choice is invisible to
the model; 1: disjoint). TV is bounded, in the units of probability the PageRank model uses, and does not
grow with the sample size the way a χ² statistic does — with hundreds of thousands of decisions a test of
homogeneity rejects differences far too small to matter.

Only cases with several actions have blind spots. With one action (A, C) the policy chooses between acting
and waiting for the environment, and the model separates the two by construction (``Â`` against ``Ê``,
mixed by α); not acting is what Proposition 1's static states are about. Comparing those two rows instead
would be misleading: both are dominated by self-transitions, so in case A the lone robot's rows differ by
a TV of only 0.02 although moving leaves state 0 2.7 times as often as waiting — and pinning that state
drops A's benchmark from 3.1 to 2.2 (docs/optimisation.md).

Noise. A point estimate of ``D_s`` is biased upwards by sampling noise, most for rarely taken actions, so the
decision uses a bootstrap over training runs (runs are the independent units: a run's swarm size and random
policy shape all its counts): ``D_s`` is recomputed on ``n_boot`` resamples of the runs, and ``s`` is a
blind spot when the ``quantile`` (default 95 %) of those values is below ``δ``. A rarely seen state therefore
is *not* pinned (its upper bound is large): pinning asserts that the choice does not matter, and needs
evidence. States with fewer than two actions seen have no statistic (NaN) and are never pinned.
δ = 0.05 separates state 0 (0.02) from every other state (0.35–0.70) in B1 and B2 (docs/fidelity.md).
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from swarmkit.errors import SwarmkitError

#: Default threshold on the bootstrap upper bound of D_s.
DELTA = 0.05
N_BOOT = 200
QUANTILE = 0.95
FORMAT = "swarmkit.action_evidence"
FORMAT_VERSION = 1


def effect_size(actions: np.ndarray) -> np.ndarray:
    """``D_s`` per state from action counts ``(..., M, N, N)``; NaN where fewer than two actions were seen."""
    c = np.asarray(actions, dtype=np.float64)
    n_o = c.sum(axis=-1)  # (..., K, N)
    rows = np.divide(c, n_o[..., None], out=np.zeros_like(c), where=n_o[..., None] > 0)
    total = n_o.sum(axis=-2)  # (..., N)
    pooled = np.divide(
        c.sum(axis=-3),
        total[..., None],
        out=np.zeros(c.shape[:-3] + c.shape[-2:]),
        where=total[..., None] > 0,
    )
    tv = 0.5 * np.abs(rows - pooled[..., None, :, :]).sum(axis=-1)  # (..., K, N)
    tv = np.where(n_o > 0, tv, -np.inf)
    d = tv.max(axis=-2)
    seen = (n_o > 0).sum(axis=-2)
    return np.where(seen >= 2, d, np.nan)


@dataclass(frozen=True)
class ActionEvidence:
    """Per-state evidence that the policy's choice changes Model 2's next-state distribution.

    Attributes:
        case: the case study (None for anonymous counts).
        effect: (N,) ``D_s`` on all training runs (NaN: fewer than two actions seen, or a one-action case).
        upper: (N,) the ``quantile`` of ``D_s`` over ``n_boot`` run resamples (NaN as ``effect``).
        decisions: (N,) action transitions out of each state.
        n_runs, n_boot, quantile, seed: how the bootstrap was made.
    """

    case: str | None
    effect: np.ndarray
    upper: np.ndarray
    decisions: np.ndarray
    n_runs: int
    n_boot: int
    quantile: float
    seed: int

    def blind_spots(self, delta: float = DELTA) -> list[int]:
        """States whose bootstrap upper bound of ``D_s`` is below ``delta`` (sorted ids)."""
        if not (np.isfinite(delta) and 0.0 <= delta <= 1.0):
            raise SwarmkitError(f"blind-spot threshold delta {delta} must be in [0, 1]")
        with np.errstate(invalid="ignore"):
            return [int(s) for s in np.flatnonzero(self.upper < delta)]

    def to_dict(self) -> dict[str, Any]:
        def clean(a: np.ndarray) -> list[float | None]:
            return [None if not np.isfinite(x) else round(float(x), 6) for x in a]

        return {
            "format": FORMAT,
            "version": FORMAT_VERSION,
            "case": self.case,
            "statistic": "max over actions of TV(action row, pooled row); bootstrap over runs",
            "n_runs": self.n_runs,
            "n_boot": self.n_boot,
            "quantile": self.quantile,
            "seed": self.seed,
            "effect": clean(self.effect),
            "upper": clean(self.upper),
            "decisions": [int(x) for x in self.decisions],
        }

    def save(self, path: str | os.PathLike[str]) -> None:
        from swarmkit.atomic import atomic_write_text

        atomic_write_text(path, json.dumps(self.to_dict(), indent=2) + "\n")

    @classmethod
    def load(cls, path: str | os.PathLike[str], case: str | None = None) -> ActionEvidence:
        """Read an evidence file written by :meth:`save`, checking its format and (if given) its case."""
        p = Path(path)
        try:
            doc = json.loads(p.read_text(encoding="utf-8"))
        except FileNotFoundError:
            raise SwarmkitError(f"action-evidence file {p} does not exist") from None
        except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
            raise SwarmkitError(f"action-evidence file {p} is not readable JSON ({exc})") from None
        if not isinstance(doc, dict) or doc.get("format") != FORMAT:
            raise SwarmkitError(f"{p} is not an action-evidence file (expected format {FORMAT!r})")
        if case is not None and doc.get("case") != case:
            raise SwarmkitError(
                f"action-evidence file {p} is for case {doc.get('case')!r}, expected {case!r}"
            )
        try:
            arrays = {
                k: np.array([np.nan if x is None else float(x) for x in doc[k]]) for k in ("effect", "upper")
            }
            decisions = np.asarray(doc["decisions"], dtype=np.int64)
            if not (arrays["effect"].shape == arrays["upper"].shape == decisions.shape):
                raise ValueError("'effect', 'upper' and 'decisions' differ in length")
            return cls(
                case=doc.get("case"),
                effect=arrays["effect"],
                upper=arrays["upper"],
                decisions=decisions,
                n_runs=int(doc["n_runs"]),
                n_boot=int(doc["n_boot"]),
                quantile=float(doc["quantile"]),
                seed=int(doc["seed"]),
            )
        except (KeyError, TypeError, ValueError) as exc:
            raise SwarmkitError(f"action-evidence file {p} is malformed ({exc})") from None


def action_evidence(
    counts: np.ndarray,
    *,
    seed: int | np.random.SeedSequence,
    n_boot: int = N_BOOT,
    quantile: float = QUANTILE,
    case: str | None = None,
) -> ActionEvidence:
    """Effect sizes ``D_s`` and their bootstrap upper bounds from per-run counts ``(R, M + 1, N, N)``."""
    c = np.asarray(counts)
    if c.ndim != 4 or c.shape[1] < 2 or c.shape[2] != c.shape[3]:
        raise SwarmkitError(f"transition counts of shape {c.shape} are not (n_runs, n_actions + 1, N, N)")
    if c.shape[0] == 0:
        raise SwarmkitError("action evidence needs at least one run of transition counts")
    if n_boot < 1:
        raise SwarmkitError(f"n_boot {n_boot} must be >= 1")
    if not 0.0 < quantile < 1.0:
        raise SwarmkitError(f"quantile {quantile} must be in (0, 1)")
    opts = c[:, :-1].astype(np.float64)  # (R, M, N, N): the environment is no choice of the policy
    n_runs = opts.shape[0]
    seq = seed if isinstance(seed, np.random.SeedSequence) else np.random.SeedSequence(int(seed))
    rng = np.random.Generator(np.random.PCG64(seq))
    flat = opts.reshape(n_runs, -1)
    boots = np.empty((n_boot, opts.shape[-1]))
    chunk = 25  # resamples per matrix product: bounds memory at 25 x one count tensor
    for b0 in range(0, n_boot, chunk):
        b1 = min(n_boot, b0 + chunk)
        weights = rng.multinomial(n_runs, np.full(n_runs, 1.0 / n_runs), size=b1 - b0).astype(np.float64)
        boots[b0:b1] = effect_size((weights @ flat).reshape((b1 - b0,) + opts.shape[1:]))
    total = opts.sum(axis=0)
    seed_int = int(seq.entropy) if isinstance(seq.entropy, int) else 0
    return ActionEvidence(
        case=case,
        effect=effect_size(total),
        upper=np.quantile(boots, quantile, axis=0),
        decisions=total.sum(axis=(0, 2)).astype(np.int64),
        n_runs=int(n_runs),
        n_boot=int(n_boot),
        quantile=float(quantile),
        seed=seed_int,
    )
