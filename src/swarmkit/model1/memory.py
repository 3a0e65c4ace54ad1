"""Model 1 with memory: the network's input carries the history of P_s, not only its present value.

Why. The paper's Model 1 maps P_s(t) to F_g(t) at one instant. In foraging (case C) F_g(t) is the nest's food
level, the sum of everything brought in and eaten so far, so it depends on where the robots *were* — the
paper's own diagnosis (§ Discussion, "Difficulties with delayed/temporal effects"), which suggests a recurrent
network. We measured first (docs/optimisation.md, "Model 1 with memory"): on C's datasets a feed-forward
network reaches a VS1 correlation of 0.35; a network that is fed P_s(t) together with exponential moving
averages of P_s over three time-scales reaches 0.82 with the same training loop, as much as the history that
a linear readout of those averages already explains (0.81), and more than a model that predicts the rate
dF_g/dt and integrates it (0.66). A moving average is the simplest memory that can be computed along a run
with no state beyond the run's own samples, trains with the same per-sample mini-batches as the
feed-forward network, and leaves the search for S_des a closed-form question (below).

The input of sample ``i`` is ``[P_s(t_i), m_1(t_i), ..., m_k(t_i)]`` with, per time-scale ``tau_j``,

    m_j(t_0) = P_s(t_0),   m_j(t_i) = m_j(t_{i-1}) + a_ij (P_s(t_i) - m_j(t_{i-1})),
    a_ij = 1 - exp(-(t_i - t_{i-1}) / tau_j),

so the averages start at the first sample (no invented past) and follow irregular sampling exactly.

**What "desired" means for a model with memory.** The S_des search asks the network for the F_g of a swarm
spread over a set of states. With memory the question needs a history; the one that matches the meaning of
S_des — the local states the swarm should *be in* — is a swarm that has held that distribution long enough for
every average to equal it: input ``[P, P, ..., P]`` (:func:`held`). That is what :meth:`predict` answers for a
row of state fractions; the runs' own histories are used wherever a model is judged on runs (correlations,
learning curves).
"""

from __future__ import annotations

from collections.abc import Sequence

import numba as nb
import numpy as np

from swarmkit.errors import SwarmkitError

#: ``model1.architecture``: the paper's network, or the one fed moving averages of P_s as well.
ARCHITECTURES = ("feedforward", "memory")
#: The moving averages' time-scales [s]: a quarter, one and four minutes, spanning C's 500 s runs (a rest
#: period is 10 s, a food trip tens of seconds; measured in docs/optimisation.md, "Model 1 with memory").
MEMORY_TIMESCALES = (15.0, 60.0, 240.0)


def check_timescales(timescales: Sequence[float]) -> tuple[float, ...]:
    """The time-scales as a tuple of positive, finite, increasing seconds (a clear error otherwise)."""
    ts = tuple(float(t) for t in timescales)
    if not ts or any(not np.isfinite(t) or t <= 0 for t in ts) or list(ts) != sorted(set(ts)):
        raise SwarmkitError(
            f"Model 1 memory time-scales {list(timescales)!r}: expected one or more increasing positive "
            "numbers of seconds"
        )
    return ts


def memory_inputs(P_s: np.ndarray, times: np.ndarray, timescales: Sequence[float]) -> np.ndarray:
    """The network input of every sample of one run: ``(n, N * (1 + k))`` float32 (module docstring)."""
    p = np.asarray(P_s, dtype=np.float64)
    t = np.asarray(times, dtype=np.float64)
    if p.ndim != 2 or t.shape != (p.shape[0],):
        raise SwarmkitError(
            f"a run's P_s {p.shape} and times {t.shape} do not match: expected (n, N) and (n,)"
        )
    n, width = p.shape
    out = np.empty((n, width * (1 + len(timescales))), dtype=np.float32)
    out[:, :width] = p
    if n == 0:
        return out
    dt = np.diff(t)
    if (dt < 0).any():
        raise SwarmkitError("a run's sample times decrease: Model 1 with memory needs them in time order")
    for j, tau in enumerate(timescales, start=1):
        a = -np.expm1(-dt / tau)  # 1 - exp(-dt / tau), exact for small dt
        _average(p, a, out[:, j * width : (j + 1) * width])
    return out


@nb.njit(cache=True)
def _average(p, a, out):  # pragma: no cover - compiled
    """``out[i] = m(t_i)``, the moving average of the rows of ``p`` with step weights ``a``."""
    m = p[0].copy()
    out[0] = m
    for i in range(1, p.shape[0]):
        for k in range(p.shape[1]):
            m[k] += a[i - 1] * (p[i, k] - m[k])
        out[i] = m


def held(P_s: np.ndarray, n_timescales: int) -> np.ndarray:
    """The input of a swarm that has held each row of ``P_s`` long enough: ``[P, P, ..., P]`` (float32)."""
    p = np.asarray(P_s, dtype=np.float32)
    return np.ascontiguousarray(np.tile(p, (1, 1 + n_timescales)))
