"""The engine's side of a generated behaviour module (:mod:`swarmkit.sim.codegen`): the draws, the decision
of the lower level, the items and the probes that rewritten parts call. Compiled, inlined, allocation-free."""

from __future__ import annotations

import numba as nb

from swarmkit.sim import kernels as K
from swarmkit.sim._rng import categorical_row, normal, randint_inclusive, uniform
from swarmkit.sim.geometry import hits_wall, segments_intersect

_JIT = {"cache": True, "error_model": "numpy"}

_hits = hits_wall
_cross = segments_intersect


@nb.njit(inline="always", **_JIT)
def _sk_uniform(rng):
    return uniform(rng)


@nb.njit(inline="always", **_JIT)
def _sk_normal(rng):
    return normal(rng)


@nb.njit(inline="always", **_JIT)
def _sk_randint(rng, k):
    """Uniform on 0..k-1 (the timers' phase draw: ``randint_inclusive(rng, k - 1)``)."""
    return randint_inclusive(rng, int(k) - 1)


@nb.njit(inline="always", **_JIT)
def _sk_draw(rng, policy, i, s):
    """Robot ``i``'s action in state ``s`` from its policy row: one action (bernoulli) -> 0 with probability
    ``policy[i, s, 0]``, else IDLE (-1); several -> categorical. A state out of range draws nothing (the
    transition has already counted it as a fault, which the engine reports after the step call)."""
    if s < 0 or s >= policy.shape[1]:
        return -1
    if policy.shape[2] == 1:
        return 0 if uniform(rng) < policy[i, s, 0] else -1
    return categorical_row(rng, policy, i, s)


@nb.njit(inline="always", **_JIT)
def _sk_decide(i, s, under, I, policy, counts, stats, rcounts, rng):
    """The lower level's decision: count the transition under ``under`` (< 0: the environment), draw."""
    a = under if under >= 0 else policy.shape[2]
    K.transition(i, s, a, I, counts, stats, rcounts)
    return _sk_draw(rng, policy, i, s)


@nb.njit(inline="always", **_JIT)
def _sk_restart(timer, i):
    timer[i] = 1
    return 0


@nb.njit(inline="always", **_JIT)
def _sk_find_item(x, y, radius, world, stepno):
    return K.item_first(
        x, y, world.items, radius * radius, world.taken, stepno, world.fg, world.fhead, world.fnext
    )


@nb.njit(inline="always", **_JIT)
def _sk_take_item(world, f, stepno, rng):
    K.take_item(world, f, stepno, rng)
    return 0


@nb.njit(inline="always", **_JIT)
def _sk_clusters(F, n, parent, order):
    return K.n_clusters(F[K.F_X], F[K.F_Y], n, parent, order)


#: What a generated module imports (names with a leading underscore, kept out of user namespaces).
EXPORTS = {k: v for k, v in dict(globals()).items() if k.startswith(("_sk_", "_hits", "_cross"))}
