"""The model-based hybrid's models: a cumulative Model 2, a persistent Model 1, the states observed so far.

After every batch of runs (a generation's offspring, the model-based individual), :meth:`HybridModels.add`
updates, never recomputes:

- Model 2 (:class:`swarmkit.model2.estimator.TransitionModel`) by ``partial_fit`` of the batch's transition
  counts;
- Model 1 (:class:`swarmkit.model1.estimator.MicroMacroModel`) by ``partial_fit`` of the batch's (P_s, F_g)
  samples: one more pass (``model1_epochs``) over them, shuffled across the batch, in mini-batches of
  ``model1_batch_size``, at most ``model1_max_samples`` per pass, with the hand-written gradient. The target
  scaling is fixed by the first batch (the initial population's runs), so later batches refine the network;
- the states some robot held at some logged instant.

:meth:`HybridModels.policy` then extracts S_des from Model 1 over the observed states
(:func:`swarmkit.desired.search.desired_states`) and optimises a policy for it on Model 2
(:func:`swarmkit.optimize.optimizer.optimize_policy`, ``pr_method``: the exact optimiser or the original's
GA)."""

from __future__ import annotations

import time
from collections.abc import Mapping
from typing import Any

import numpy as np

from swarmkit.cases.base import CaseStudy
from swarmkit.errors import SwarmkitError, is_fitted
from swarmkit.evolution.evaluation import Evaluation
from swarmkit.evolution.settings import EvolutionSettings

#: Most observed states for which ``desired_method="auto"`` searches S_des exhaustively in the hybrid (2^16
#: sets: 0.02 s; the standalone step's limit, 20, costs about 1 s, every generation).
HYBRID_EXHAUSTIVE_MAX = 16

#: Version of the hybrid's part of a checkpoint (1: Model1Stream, autograd, before partial_fit).
HYBRID_STATE_FORMAT = 2


class HybridModels:
    """The hybrid's cumulative Model 2, persistent Model 1 and the local states observed so far."""

    def __init__(self, case: CaseStudy, settings: EvolutionSettings, rng: np.random.Generator) -> None:
        from swarmkit.model1.estimator import MicroMacroModel
        from swarmkit.model2.estimator import TransitionModel

        self.case = case
        self.settings = settings
        lr = settings.model1_lr if settings.model1_lr is not None else case.model1_lr
        self.model1 = MicroMacroModel(
            case.n_states,
            hidden=case.model1_hidden,
            lr=float(lr),
            batch_size=settings.model1_batch_size,
            epochs=settings.model1_epochs,
            seed=int(rng.integers(2**31)),
            case=case.name,
            keep_snapshots=False,
        )
        self.model2 = TransitionModel(case=case.name)
        self.observed = np.zeros(case.n_states, dtype=bool)
        self.n_samples = 0
        self.seconds = {"model1": 0.0, "model2": 0.0, "desired": 0.0, "optimize": 0.0}

    @property
    def counts(self) -> np.ndarray:
        """The cumulative transition counts (M + 1, N, N), environment last (zeros before any run)."""
        m2 = self.model2
        if not is_fitted(m2):
            n, m = self.case.n_states, self.case.n_actions
            return np.zeros((m + 1, n, n), dtype=np.int64)
        return np.concatenate([m2.counts_actions_, m2.counts_env_[None]])

    @property
    def n_runs(self) -> int:
        return int(getattr(self.model2, "n_runs_", 0))

    def add(self, ev: Evaluation) -> None:
        """A batch of runs: counts to Model 2, samples to Model 1 (one more pass), observed states."""
        if ev.counts is None or ev.samples is None or ev.observed is None:
            raise ValueError("the hybrid needs the runs' counts and logs (evaluate with models=True)")
        t0 = time.perf_counter()
        self.model2.partial_fit(ev.counts)
        if ev.observed is not None:
            self.observed |= ev.observed
        t1 = time.perf_counter()
        self.model1.partial_fit(ev.samples, max_samples=self.settings.model1_max_samples)
        self.n_samples += sum(len(run.F_g) for run in ev.samples)
        self.seconds["model2"] += t1 - t0
        self.seconds["model1"] += time.perf_counter() - t1

    def policy(self, rng: np.random.Generator) -> tuple[np.ndarray, dict[str, Any]]:
        """The PR-optimised policy of the current models: S_des from Model 1, then the PageRank optimiser.

        S_des is searched over the states observed in the logs so far (as the standalone pipeline does over
        its training data). Without any information yet (no state logged, no transition counted: only in
        degenerate tiny settings) the policy is the mean random policy, and ``info["fallback"]`` says so.
        """
        from swarmkit.desired.search import desired_states
        from swarmkit.model2.estimator import mean_random_policy
        from swarmkit.optimize.optimizer import optimize_policy

        des_seed = int(rng.integers(2**63))
        pr_seed = int(rng.integers(2**63))
        fitted = is_fitted(self.model2)
        usable = self.observed & self.model2.observed_ if fitted else self.observed & False
        if not usable.any() or self.n_samples == 0:
            policy = mean_random_policy(self.case.n_states, self.case.n_actions)
            return policy, {"desired": [], "fpr": float("nan"), "fallback": "no information yet"}
        s = self.settings
        t0 = time.perf_counter()
        observed = np.flatnonzero(self.observed)
        method = s.desired_method
        if method == "auto":
            method = "exhaustive" if observed.size <= HYBRID_EXHAUSTIVE_MAX else "ga"
        des = desired_states(
            self.model1,
            observed,
            method=method,
            seed=des_seed,
            ga_settings={"generations": s.desired_generations},
        )
        t1 = time.perf_counter()
        result = optimize_policy(
            self.model2,
            des.desired,
            seed=pr_seed,
            population=s.pr_population,
            generations=s.pr_generations,
            method=s.pr_method,
            progress=False,
        )
        t2 = time.perf_counter()
        self.seconds["desired"] += t1 - t0
        self.seconds["optimize"] += t2 - t1
        info = {
            "desired": [int(x) for x in des.desired],
            "predicted_fitness": float(des.predicted_fitness),
            "fpr": float(result.fitness),
            "pr_method": s.pr_method,
            "pr_caveats": len(result.caveats),
        }
        return np.asarray(result.policy, dtype=np.float64), info

    # -------------------------------------------------------------- checkpoint
    def state(self) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
        """JSON scalars and arrays that :meth:`load_state` restores exactly."""
        meta: dict[str, Any] = {
            "format": HYBRID_STATE_FORMAT,
            "n_runs": self.n_runs,
            "n_samples": self.n_samples,
            "observed": self.observed.tolist(),
            "seconds": self.seconds,
        }
        arrays: dict[str, np.ndarray] = {}
        if is_fitted(self.model2):
            arrays["hybrid/counts"] = self.counts
        if is_fitted(self.model1, "opt_"):  # trained here (partial_fit), not only loaded
            m1_meta, m1_arrays = self.model1.training_state()
            meta["model1"] = m1_meta
            arrays.update({f"model1/{k}": v for k, v in m1_arrays.items()})
        return meta, arrays

    def load_state(self, meta: Mapping[str, Any], arrays: Mapping[str, np.ndarray]) -> None:
        if meta.get("format") != HYBRID_STATE_FORMAT:
            raise SwarmkitError(
                f"checkpoint: the hybrid's models are in format {meta.get('format', 1)!r}, expected "
                f"{HYBRID_STATE_FORMAT} (written before Model 1 was trained by partial_fit); start a new "
                "checkpoint"
            )
        if "hybrid/counts" in arrays:
            self.model2.fit(np.asarray(arrays["hybrid/counts"]))
            self.model2.n_runs_ = int(meta["n_runs"])
        self.n_samples = int(meta["n_samples"])
        self.observed = np.asarray(meta["observed"], dtype=bool)
        self.seconds = {**self.seconds, **{k: float(v) for k, v in meta.get("seconds", {}).items()}}
        if "model1" in meta:
            prefix = "model1/"
            self.model1.set_training_state(
                meta["model1"], {k[len(prefix) :]: v for k, v in arrays.items() if k.startswith(prefix)}
            )


__all__ = ["HybridModels"]
