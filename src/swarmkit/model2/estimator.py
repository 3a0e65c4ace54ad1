"""Model 2: the local transition model (paper section "Model 2: Transition model").

A robot's local-state transitions are counted per action (``A_k``, the robot took action ``k``) and for the
environment (``E``, the robot took no action of its own). Model 2 turns the per-run counts of the training
data into the maximum-likelihood matrices ``Â_k`` and ``Ê`` and the per-state mixing weight ``α``; with a
policy ``π`` it predicts ``H_π`` (what the robot's own actions do) and the "Google" matrix
``G_π = diag(α) H_π + diag(1 − α) Ê`` that the PageRank optimiser (:mod:`swarmkit.optimize.pagerank`,
:mod:`swarmkit.optimize.optimizer`) and the verification (:mod:`swarmkit.verify.propositions`) work on.

Everything here follows what the original pipeline did (docs/design.md, "Model 2" and "PageRank fitness"):

* counts are summed over runs (no discount);
* ``Â_k`` and ``Ê`` are row-normalised counts; all-zero rows stay zero (nothing is smoothed in);
* ``α_s = h_s / (h_s + e_s)``, with ``h_s`` the number of action transitions and ``e_s`` the number of
  environment transitions out of ``s``; ``α_s = 0`` where both are 0 (the original's ``nan_to_num``);
* ``H_π = Σ_k diag(π[:, k]) Â_k``, row-normalised when there is more than one action, *not* when there is
  one (then row ``s`` of ``H_π`` sums to ``π(s)``, or 0 where ``Â`` has no data for ``s``).

States that never occur in any count carry no information (paper Table 2A: "No information on s6 and s7");
they are reported in :attr:`TransitionModel.observed_` and left out of optimisation and verification.
"""

from __future__ import annotations

import hashlib
import json
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from swarmkit.atomic import atomic_write_bytes, atomic_write_text
from swarmkit.errors import SwarmkitError, check_is_fitted, is_fitted

FORMAT = "swarmkit.model2"
FORMAT_VERSION = 1


def normalize_rows(matrix: np.ndarray) -> np.ndarray:
    """Divide every row of ``matrix`` (last two axes) by its sum; all-zero rows stay zero.

    This is the original's ``normalize_rows``: a state without data keeps an empty row instead of a
    made-up uniform one, so "no data" stays visible to PageRank (mass leaks) and to verification.
    """
    m = np.asarray(matrix, dtype=np.float64)
    sums = m.sum(axis=-1, keepdims=True)
    out = np.zeros_like(m)
    np.divide(m, sums, out=out, where=sums > 0)
    return out


def mean_random_policy(n_states: int, n_actions: int) -> np.ndarray:
    """The policy the training model stands for when the training runs used random policies.

    The training data were generated with a new random policy per run (entries U[0, 1), rows divided by
    their sum when there is more than one action). Its expectation is 0.5 per entry for one action
    (bernoulli) and, by symmetry, the uniform row 1/M for M actions (categorical); that is the policy under
    which the summed counts are (to first order) a model, so it is the "training policy" of Figs. 9-10 and
    the reference against which the optimiser's gain is reported.
    """
    if n_actions == 1:
        return np.full((n_states, 1), 0.5)
    return np.full((n_states, n_actions), 1.0 / n_actions)


def _case_name(case: Any) -> str | None:
    if case is None:
        return None
    return case if isinstance(case, str) else str(case.name)


class TransitionModel:
    """Model 2 estimated from transition counts (scikit-learn style).

    Parameters:
        case: name of the case study the counts belong to (``"A"``, ``"B1"``...). It is checked against the
            count shape when the case is registered, saved with the model, and lets :meth:`load` reject a
            model of another case. ``None`` leaves the model anonymous (tests, synthetic counts).

    Learned attributes (after :meth:`fit`):
        counts_actions_: (M, N, N) summed action counts ``C_k[from, to]``.
        counts_env_: (N, N) summed environment counts ``C_E[from, to]``.
        A_: (M, N, N) row-normalised ``C_k`` (``Â_k``).
        E_: (N, N) row-normalised ``C_E`` (``Ê``).
        alpha_: (N,) ``h_s / (h_s + e_s)``; 0 where the state has no outgoing count at all.
        observed_: (N,) bool, True for states that occur (as origin or destination) in any count.
        n_runs_: number of runs summed.
    """

    #: What :func:`swarmkit.errors.check_is_fitted` looks for, and what it says when it is missing.
    FITTED_ATTRIBUTES = ("A_",)
    NOT_FITTED = "TransitionModel is not fitted yet: call fit(counts) first"

    def __init__(self, case: str | None = None) -> None:
        self.case = _case_name(case)

    # ------------------------------------------------------------------ fitting
    def fit(self, counts: np.ndarray) -> TransitionModel:
        """Estimate the model from per-run counts ``(n_runs, M + 1, N, N)`` (environment last).

        A 3-D array ``(M + 1, N, N)`` is taken as one run. Returns ``self``.
        """
        c = self._check_counts(counts)
        self.n_runs_ = int(c.shape[0])
        total = c.sum(axis=0)
        self.counts_actions_ = total[:-1].copy()
        self.counts_env_ = total[-1].copy()
        self._derive()
        return self

    def partial_fit(self, counts: np.ndarray) -> TransitionModel:
        """Add more runs' counts to a fitted model (cumulative update, as the hybrid evolution needs).

        Equivalent to :meth:`fit` on the concatenation of all counts seen so far.
        """
        if not is_fitted(self):
            return self.fit(counts)
        c = self._check_counts(counts)
        if c.shape[1:] != (self.n_actions_ + 1, self.n_states_, self.n_states_):
            raise SwarmkitError(
                f"counts of shape {c.shape[1:]} cannot update a model of {self.n_actions_} action(s) and "
                f"{self.n_states_} states"
            )
        total = c.sum(axis=0)
        dtype = np.result_type(self.counts_actions_.dtype, total.dtype)
        self.counts_actions_ = self.counts_actions_.astype(dtype) + total[:-1]
        self.counts_env_ = self.counts_env_.astype(dtype) + total[-1]
        self.n_runs_ += int(c.shape[0])
        self._derive()
        return self

    def _check_counts(self, counts: np.ndarray) -> np.ndarray:
        c = np.asarray(counts)
        if c.ndim == 3:
            c = c[None]
        if c.ndim != 4 or c.shape[1] < 2 or c.shape[2] != c.shape[3] or c.shape[2] < 1:
            raise SwarmkitError(
                f"transition counts of shape {np.shape(counts)} are not (n_runs, n_actions + 1, n_states, "
                "n_states)"
            )
        if not (np.issubdtype(c.dtype, np.integer) or np.issubdtype(c.dtype, np.floating)):
            raise SwarmkitError(f"transition counts must be numbers, got dtype {c.dtype}")
        if np.issubdtype(c.dtype, np.floating) and not np.isfinite(c).all():
            raise SwarmkitError("transition counts contain NaN or infinite values")
        if (c < 0).any():
            raise SwarmkitError("transition counts contain negative values")
        if self.case is not None:
            self._check_case_shape(c.shape[1] - 1, c.shape[2])
        if np.issubdtype(c.dtype, np.integer):
            return c.astype(np.int64, copy=False)
        return c.astype(np.float64, copy=False)

    def _check_case_shape(self, n_actions: int, n_states: int) -> None:
        from swarmkit.cases import CASES

        spec = CASES.get(self.case)  # type: ignore[arg-type]
        if spec is not None and (spec.n_actions, spec.n_states) != (n_actions, n_states):
            raise SwarmkitError(
                f"counts have {n_actions} action(s) and {n_states} states, but case {self.case} has "
                f"{spec.n_actions} action(s) and {spec.n_states} states"
            )

    def _derive(self) -> None:
        """Recompute every estimate from the summed counts (the counts are the model's only state)."""
        ca = self.counts_actions_.astype(np.float64)
        ce = self.counts_env_.astype(np.float64)
        self.n_actions_ = int(ca.shape[0])
        self.n_states_ = int(ca.shape[1])
        self.A_ = normalize_rows(ca)
        self.E_ = normalize_rows(ce)
        h = ca.sum(axis=(0, 2))
        e = ce.sum(axis=1)
        alpha = np.zeros(self.n_states_)
        np.divide(h, h + e, out=alpha, where=(h + e) > 0)
        self.alpha_ = alpha
        occurs = ca.sum(axis=(0, 1)) + ca.sum(axis=(0, 2)) + ce.sum(axis=0) + ce.sum(axis=1)
        self.observed_ = occurs > 0
        obs = np.flatnonzero(self.observed_)
        # Restriction to the observed states, used by the PageRank kernels (contiguous for numba).
        self._obs_idx = obs
        self._pos = np.full(self.n_states_, -1, dtype=np.int64)
        self._pos[obs] = np.arange(obs.size)
        self._A_obs = np.ascontiguousarray(self.A_[:, obs][:, :, obs])
        self._E_obs = np.ascontiguousarray(self.E_[obs][:, obs])
        self._alpha_obs = np.ascontiguousarray(self.alpha_[obs])
        # prepared F_pr evaluators (swarmkit.optimize.pagerank.fpr)
        self._fpr_cache: dict[tuple[int, ...], Any] = {}

    # ------------------------------------------------------------------ derived sets
    @property
    def unobserved(self) -> list[int]:
        """States that occur in no count at all ("no information"), as sorted ids."""
        check_is_fitted(self)
        return [int(s) for s in np.flatnonzero(~self.observed_)]

    @property
    def observed_states(self) -> list[int]:
        """States that occur in some count, as sorted ids."""
        check_is_fitted(self)
        return [int(s) for s in self._obs_idx]

    # ------------------------------------------------------------------ policy-conditioned model
    def check_policy(self, policy: np.ndarray) -> np.ndarray:
        """``policy`` as float64 ``(N, M)``; a clear error for a wrong shape or values outside [0, 1]."""
        check_is_fitted(self)
        p = np.asarray(policy, dtype=np.float64)
        if p.ndim == 1 and self.n_actions_ == 1:
            p = p[:, None]
        if p.shape != (self.n_states_, self.n_actions_):
            raise SwarmkitError(
                f"policy of shape {np.shape(policy)} does not fit a model of {self.n_states_} states and "
                f"{self.n_actions_} action(s)"
            )
        # min/max: two reductions instead of four passes; NaN fails both comparisons, inf the second
        if not (p.min() >= 0.0 and p.max() <= 1.0):
            raise SwarmkitError("policy entries must be probabilities in [0, 1]")
        return p

    def H_raw(self, policy: np.ndarray) -> np.ndarray:
        """``Σ_k diag(π[:, k]) Â_k`` before any row normalisation.

        Its row sums say how much of a robot's behaviour in ``s`` is an action with a known outcome;
        verification reads the static states from them (with a tolerance) because after normalisation a
        row that is almost empty looks just like a full one.
        """
        p = self.check_policy(policy)
        return np.einsum("sk,ksj->sj", p, self.A_)

    def H(self, policy: np.ndarray) -> np.ndarray:
        """``H_π`` as the original built it: row-normalised when M > 1, not when M = 1."""
        h = self.H_raw(policy)
        return normalize_rows(h) if self.n_actions_ > 1 else h

    def G(self, policy: np.ndarray) -> np.ndarray:
        """``G_π = diag(α) H_π + diag(1 − α) Ê`` (no teleportation, no damping, as the original)."""
        a = self.alpha_[:, None]
        return a * self.H(policy) + (1.0 - a) * self.E_

    # ------------------------------------------------------------------ persistence
    def _counts_blob(self) -> bytes:
        """The summed counts as npz bytes that depend only on the counts (fixed zip timestamps).

        ``np.savez`` stamps the current time into the archive; a model rebuilt from the same data must be
        byte-identical so that its SHA-256 (and a workflow's "did anything change?") is stable.
        """
        import io
        import zipfile

        buf = io.BytesIO()
        with zipfile.ZipFile(buf, "w", compression=zipfile.ZIP_DEFLATED) as zf:
            for name, arr in (("counts_actions", self.counts_actions_), ("counts_env", self.counts_env_)):
                member = io.BytesIO()
                np.save(member, np.ascontiguousarray(arr), allow_pickle=False)
                info = zipfile.ZipInfo(f"{name}.npy", date_time=(1980, 1, 1, 0, 0, 0))
                info.compress_type = zipfile.ZIP_DEFLATED
                zf.writestr(info, member.getvalue())
        return buf.getvalue()

    def to_dict(self) -> dict[str, Any]:
        """A JSON-ready summary (the counts themselves live in the companion ``.npz``)."""
        check_is_fitted(self)
        return {
            "format": FORMAT,
            "version": FORMAT_VERSION,
            "case": self.case,
            "n_states": self.n_states_,
            "n_actions": self.n_actions_,
            "n_runs": self.n_runs_,
            "n_action_transitions": self.counts_actions_.sum().item(),
            "n_environment_transitions": self.counts_env_.sum().item(),
            "observed": self.observed_states,
            "unobserved": self.unobserved,
            "alpha": [float(a) for a in self.alpha_],
        }

    def save(self, path: str | os.PathLike[str]) -> Path:
        """Write ``path`` (JSON) and its companion ``path.with_suffix('.npz')`` (the summed counts).

        Both writes are atomic; the JSON records the npz's name and SHA-256, so a stale or swapped counts
        file is rejected on load. Returns the npz path.
        """
        check_is_fitted(self)
        path = Path(path)
        npz = path.with_suffix(".npz")
        if npz == path:
            raise SwarmkitError(f"model file {path} must not end in .npz (the counts go there)")
        blob = self._counts_blob()
        meta = self.to_dict()
        meta["counts_file"] = npz.name
        meta["counts_sha256"] = hashlib.sha256(blob).hexdigest()
        atomic_write_bytes(npz, blob)
        atomic_write_text(path, json.dumps(meta, indent=2) + "\n")
        return npz

    @classmethod
    def load(cls, path: str | os.PathLike[str], case: str | None = None) -> TransitionModel:
        """Read a model written by :meth:`save`; with ``case``, reject a model of another case."""
        path = Path(path)
        try:
            meta = json.loads(path.read_text(encoding="utf-8"))
        except FileNotFoundError:
            raise SwarmkitError(f"model file {path} does not exist") from None
        except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
            raise SwarmkitError(f"model file {path} is not readable JSON ({exc})") from None
        if not isinstance(meta, dict) or meta.get("format") != FORMAT:
            raise SwarmkitError(f"model file {path}: key 'format' is not {FORMAT!r}; not a Model 2 file")
        if meta.get("version") != FORMAT_VERSION:
            raise SwarmkitError(
                f"model file {path}: version {meta.get('version')!r} is not supported "
                f"(expected {FORMAT_VERSION})"
            )
        expected = _case_name(case)
        if expected is not None and meta.get("case") != expected:
            raise SwarmkitError(
                f"model file {path} is for case {meta.get('case')!r}, expected case {expected!r}"
            )
        name = meta.get("counts_file")
        if not isinstance(name, str) or Path(name).name != name:
            raise SwarmkitError(f"model file {path}: key 'counts_file' must be a file name beside it")
        npz = path.parent / name
        try:
            blob = npz.read_bytes()
        except OSError:
            raise SwarmkitError(f"model file {path}: its counts file {npz} is missing") from None
        if hashlib.sha256(blob).hexdigest() != meta.get("counts_sha256"):
            raise SwarmkitError(f"counts file {npz} does not match model file {path} (SHA-256 differs)")
        import io

        try:
            with np.load(io.BytesIO(blob), allow_pickle=False) as data:
                ca, ce = data["counts_actions"], data["counts_env"]
        except (OSError, KeyError, ValueError) as exc:
            raise SwarmkitError(f"counts file {npz} is not a Model 2 counts archive ({exc})") from None
        model = cls(case=meta.get("case"))
        n, m = meta.get("n_states"), meta.get("n_actions")
        if ca.shape != (m, n, n) or ce.shape != (n, n):
            raise SwarmkitError(
                f"counts file {npz} has shapes {ca.shape}, {ce.shape}; expected ({m}, {n}, {n})"
            )
        if model.case is not None:
            model._check_case_shape(int(m), int(n))
        model.counts_actions_ = ca
        model.counts_env_ = ce
        model.n_runs_ = int(meta.get("n_runs", 0))
        model._derive()
        return model

    @staticmethod
    def convergence(
        counts: np.ndarray, action: int | None = None, *, environment: bool = False
    ) -> Convergence:
        """Fig. 6 data for per-run ``counts``; see :func:`swarmkit.model2.estimator.convergence`."""
        return convergence(counts, action, environment=environment)

    def __repr__(self) -> str:
        if not is_fitted(self):
            return f"TransitionModel(case={self.case!r})"
        return (
            f"TransitionModel(case={self.case!r}; {self.n_states_} states, {self.n_actions_} action(s), "
            f"{self.n_runs_} runs, unobserved={self.unobserved})"
        )


# ---------------------------------------------------------------------- convergence (Fig. 6)
@dataclass(frozen=True)
class Convergence:
    """How the estimated transition probabilities settle as training runs are added (paper Fig. 6).

    Attributes:
        runs: (n_runs,) 1, 2, ..., n_runs: number of training runs summed.
        diff: (n_runs, n_entries) estimate after ``runs[i]`` runs minus the final estimate.
        entries: (n_entries, 3) int: (action, from, to) of each column; action −1 is the environment.
    """

    runs: np.ndarray
    diff: np.ndarray
    entries: np.ndarray

    def to_frame(self) -> Any:
        """Long table ``runs_seen, action, from_state, to_state, diff`` (one row per run and entry)."""
        import pandas as pd

        n_runs, n_entries = self.diff.shape
        return pd.DataFrame(
            {
                "runs_seen": np.repeat(self.runs.astype(np.int32), n_entries),
                "action": np.tile(self.entries[:, 0].astype(np.int8), n_runs),
                "from_state": np.tile(self.entries[:, 1].astype(np.int16), n_runs),
                "to_state": np.tile(self.entries[:, 2].astype(np.int16), n_runs),
                "diff": self.diff.reshape(-1),
            }
        )


def convergence(counts: np.ndarray, action: int | None = None, *, environment: bool = False) -> Convergence:
    """Every estimated probability of ``Â_k`` after i runs minus its final value (Fig. 6).

    Only entries whose final value is > 0 are reported (as the original plotted them). ``action=None``
    takes every action, as the paper's caption says ("all transition probabilities in the action models");
    ``action=0`` reproduces what the original plotted (the first action only). ``environment=True`` adds
    the entries of ``Ê`` (action −1). Runs are taken in the order given (``count_arrays``: run_id order).
    """
    c = np.asarray(counts)
    if c.ndim != 4 or c.shape[1] < 2 or c.shape[2] != c.shape[3]:
        raise SwarmkitError(f"transition counts of shape {c.shape} are not (n_runs, n_actions + 1, N, N)")
    if c.shape[0] == 0:
        raise SwarmkitError("convergence needs at least one run of transition counts")
    n_actions = c.shape[1] - 1
    if action is None:
        actions = list(range(n_actions))
    else:
        if not 0 <= int(action) < n_actions:
            raise SwarmkitError(f"action {action} is out of range 0..{n_actions - 1}")
        actions = [int(action)]
    slots = actions + ([n_actions] if environment else [])
    running = np.cumsum(c[:, slots].astype(np.float64), axis=0)  # (R, k, N, N)
    est = normalize_rows(running)
    final = est[-1]
    keep = final > 0
    idx = np.argwhere(keep)  # (n_entries, 3): position in `slots`, from, to
    diff = (est - final)[:, keep]
    labels = np.array([a if a < n_actions else -1 for a in slots])
    entries = idx.copy()
    entries[:, 0] = labels[idx[:, 0]]
    return Convergence(runs=np.arange(1, c.shape[0] + 1), diff=diff, entries=entries)
