"""The seeding contract.

Every run's randomness derives from ``(root_seed, case, dataset, run_index)`` through
:class:`numpy.random.SeedSequence`, so a run's result depends only on those four values: not on how runs
are batched, sharded over jobs, or spread over threads.

A run's sequence is split into independent child streams with fixed roles (:data:`STREAMS`), so that adding
a draw to one stage (say, the arena generator) never shifts the draws of another (say, the spawn positions).
"""

from __future__ import annotations

import zlib

import numpy as np

#: Roles of the child streams of one run, in spawn order. Never reorder: append only.
STREAMS = ("policy", "arena", "spawn", "engine", "swarm_size")


def stable_id(name: str) -> int:
    """A stable 32-bit integer for a name (Python's ``hash`` is salted per process)."""
    return zlib.crc32(name.encode("utf-8"))


def run_seed(root_seed: int, case: str, dataset: str, run_index: int) -> np.random.SeedSequence:
    """The seed sequence of one run of one dataset of one case."""
    if root_seed < 0:
        raise ValueError(f"root seed must be a non-negative integer, got {root_seed}")
    return np.random.SeedSequence(root_seed, spawn_key=(stable_id(case), stable_id(dataset), int(run_index)))


def step_seed(root_seed: int, case: str, step: str, *extra: int) -> np.random.SeedSequence:
    """The seed sequence of one pipeline step of one case (an optimiser, a bootstrap, a network).

    Distinct steps and cases get independent streams, so two optimisers never share a seed by accident.
    """
    if root_seed < 0:
        raise ValueError(f"root seed must be a non-negative integer, got {root_seed}")
    return np.random.SeedSequence(root_seed, spawn_key=(stable_id(case), stable_id(step), *map(int, extra)))


def int_seed(seq: np.random.SeedSequence) -> int:
    """A non-negative integer seed drawn from a seed sequence, for libraries that take an int (DEAP's
    ``random.seed``): 256 bits of the sequence's state, so distinct sequences give distinct seeds."""
    return int.from_bytes(seq.generate_state(4, dtype=np.uint64).tobytes(), "little")


def run_streams(seq: np.random.SeedSequence) -> dict[str, np.random.SeedSequence]:
    """The named child streams of a run's seed sequence (see :data:`STREAMS` and :func:`stream`)."""
    return {role: stream(seq, role) for role in STREAMS}


def stream(seq: np.random.SeedSequence, role: str) -> np.random.SeedSequence:
    """The child stream ``role`` of a run's seed sequence: the child ``seq.spawn`` gives in that role's
    place on a sequence that has spawned nothing yet (the same entropy, the spawn key extended by the
    role's index, the same pool size), whatever ``seq`` has spawned, and without spawning.

    Why stateless: ``spawn`` counts its children, so a second split of the same object would give other
    streams; a run's streams must be a function of its seed alone. Why one at a time: every
    :class:`numpy.random.SeedSequence` costs a hash of its pool, and the planner and the engine need two or
    three of a run's five streams (500 runs in every generation of an evolution)."""
    try:
        k = STREAMS.index(role)
    except ValueError:
        raise ValueError(f"unknown stream {role!r}; expected one of {', '.join(STREAMS)}") from None
    return np.random.SeedSequence(seq.entropy, spawn_key=(*seq.spawn_key, k), pool_size=seq.pool_size)


def rng(seq: np.random.SeedSequence) -> np.random.Generator:
    """A numpy Generator (PCG64) on a seed sequence."""
    return np.random.Generator(np.random.PCG64(seq))


def engine_state(seq: np.random.SeedSequence) -> np.ndarray:
    """Initial state (4 x uint64, never all zero) of the engine's in-kernel xoshiro256** generator."""
    state = seq.generate_state(4, dtype=np.uint64)
    if not state.any():
        state[0] = np.uint64(0x9E3779B97F4A7C15)
    return state
