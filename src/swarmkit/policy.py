"""Policy files: a human-readable YAML format for the policy of one case study (docs/formats.md).

Why a format of our own: the original wrote policies as space-separated ``%.3f`` numbers (one row, or the
transposed column for one-action cases), which loses precision, cannot be checked against the case it was
meant for, and says nothing to a reader. A swarmkit policy file names its case and kind, labels every state
and action, keeps full float precision (Python's shortest round-tripping ``repr``), and is validated on
reading, so a policy of the wrong case or shape never reaches the simulator.

Format (version 1)::

    format: swarmkit-policy
    version: 1
    case: A
    kind: bernoulli            # bernoulli: p = P(action | state); categorical: a distribution per state
    actions: [move]
    states:
    - {state: 0, label: 0 neighbours, p: [0.93]}
    - ...
    metadata: {...}            # optional, free-form (who produced it, fitness...)
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from swarmkit.atomic import atomic_path
from swarmkit.cases import CASES, CaseStudy, get_case
from swarmkit.errors import SwarmkitError

FORMAT_TAG = "swarmkit-policy"
FORMAT_VERSION = 1
#: Tolerance on the row sums of a categorical policy.
ROW_SUM_TOL = 1e-6


@dataclass(frozen=True, eq=False)
class Policy:
    """The policy of one case study: ``matrix[s, a]`` as in docs/architecture.md.

    Attributes:
        case: the case-study name.
        matrix: float64 ``(n_states, n_actions)``; bernoulli: probability of the single action per state;
            categorical: each row a distribution over the actions.
        metadata: free-form information stored with the file (e.g. how the policy was obtained).
    """

    case: str
    matrix: np.ndarray
    metadata: Mapping[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        object.__setattr__(self, "matrix", validate_policy(self.matrix, get_case(self.case)))

    @property
    def case_study(self) -> CaseStudy:
        return get_case(self.case)

    @property
    def state_labels(self) -> tuple[str, ...]:
        return self.case_study.state_labels

    @property
    def action_labels(self) -> tuple[str, ...]:
        return self.case_study.action_labels

    @property
    def labels(self) -> tuple[tuple[str, ...], tuple[str, ...]]:
        """(state labels, action labels): the row and column labels of :attr:`matrix`."""
        return self.state_labels, self.action_labels

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Policy):
            return NotImplemented
        return (
            self.case == other.case
            and np.array_equal(self.matrix, other.matrix)
            and dict(self.metadata) == dict(other.metadata)
        )

    __hash__ = None  # type: ignore[assignment]


def _where(source: str | None) -> str:
    return f"{source}: " if source else ""


def validate_policy(matrix: Any, case: CaseStudy, *, source: str | None = None) -> np.ndarray:
    """The policy as a float64 array of ``case.policy_shape``, or a SwarmkitError naming the row at fault.

    Checks: shape, finite, non-negative, at most 1 (bernoulli), rows summing to 1 within
    :data:`ROW_SUM_TOL` (categorical). ``source`` (a file name) prefixes the message.
    """
    where = _where(source)
    try:
        arr = np.array(matrix, dtype=np.float64)
    except (TypeError, ValueError):
        raise SwarmkitError(f"{where}policy entries must be numbers (case {case.name})") from None
    if arr.shape != case.policy_shape:
        raise SwarmkitError(
            f"{where}policy has shape {arr.shape}; case {case.name} expects {case.policy_shape} "
            f"({case.n_states} states x {case.n_actions} actions)"
        )
    for s in range(case.n_states):
        row = arr[s]
        label = f"state {s} ({case.state_labels[s]})"
        if not np.all(np.isfinite(row)):
            raise SwarmkitError(f"{where}{label}: policy entries must be finite numbers, got {row.tolist()}")
        if np.any(row < 0):
            raise SwarmkitError(f"{where}{label}: policy entries must be >= 0, got {row.tolist()}")
        if case.policy_kind == "bernoulli" and np.any(row > 1):
            raise SwarmkitError(f"{where}{label}: a probability must be <= 1, got {row.tolist()}")
        if case.policy_kind == "categorical" and abs(row.sum() - 1.0) > ROW_SUM_TOL:
            raise SwarmkitError(
                f"{where}{label}: probabilities over the {case.n_actions} actions must sum to 1, "
                f"got {row.sum():.9g}"
            )
    return arr


def policy_document(policy: Policy, metadata: Mapping[str, Any] | None = None) -> dict[str, Any]:
    """The YAML document of a policy (plain Python types; floats at full precision)."""
    case = policy.case_study
    doc: dict[str, Any] = {
        "format": FORMAT_TAG,
        "version": FORMAT_VERSION,
        "case": case.name,
        "kind": case.policy_kind,
        "actions": list(case.action_labels),
        "states": [
            {"state": s, "label": case.state_labels[s], "p": [float(v) for v in policy.matrix[s]]}
            for s in range(case.n_states)
        ],
    }
    meta = {**dict(policy.metadata), **dict(metadata or {})}
    if meta:
        doc["metadata"] = _plain(meta, f"case {case.name}")
    return doc


def _plain(value: Any, where: str) -> Any:
    """Metadata as plain YAML types: numpy scalars and arrays, tuples and paths are converted."""
    if isinstance(value, Mapping):
        return {str(k): _plain(v, where) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_plain(v, where) for v in value]
    if isinstance(value, np.ndarray):
        return _plain(value.tolist(), where)
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, os.PathLike):
        return os.fspath(value)
    if value is None or isinstance(value, bool | int | float | str):
        return value
    raise SwarmkitError(
        f"{where}: policy metadata value {value!r} is not plain data (number, text, list, map)"
    )


def _dump(data: Any, *, flow: bool | None) -> str:
    return yaml.safe_dump(data, sort_keys=False, allow_unicode=True, default_flow_style=flow, width=10_000)


def write_policy(
    path: str | os.PathLike[str], policy: Policy, *, metadata: Mapping[str, Any] | None = None
) -> None:
    """Write a policy file atomically (full float precision; ``metadata`` is merged into the policy's).

    One line per state (a flow mapping), so the file reads as a table and diffs line by line.
    """
    doc = policy_document(policy, metadata)
    states = doc.pop("states")
    meta = doc.pop("metadata", None)
    parts = [_dump(doc, flow=None), "states:\n"]
    parts += [f"- {_dump(entry, flow=True).strip()}\n" for entry in states]
    if meta is not None:
        parts.append(_dump({"metadata": meta}, flow=False))
    with atomic_path(path) as tmp:
        tmp.write_text("".join(parts), encoding="utf-8")


def _number(value: Any, where: str) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise SwarmkitError(f"{where}: expected a number, got {value!r}")
    return float(value)


def read_policy(path: str | os.PathLike[str], case: str | CaseStudy | None = None) -> Policy:
    """Read and validate a policy file; every error names the file (and the state at fault).

    ``case``, when given, is the case the caller expects: a file for another case is rejected.
    """
    p = Path(path)
    if not p.is_file():
        raise SwarmkitError(f"{p}: no such policy file")
    try:
        doc = yaml.safe_load(p.read_text(encoding="utf-8"))
    except (yaml.YAMLError, UnicodeDecodeError) as exc:
        first = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise SwarmkitError(f"{p}: not a valid YAML policy file ({first})") from None
    if not isinstance(doc, dict) or doc.get("format") != FORMAT_TAG:
        raise SwarmkitError(f"{p}: not a swarmkit policy file (expected 'format: {FORMAT_TAG}')")
    if doc.get("version") != FORMAT_VERSION:
        raise SwarmkitError(f"{p}: policy format version {doc.get('version')!r}; expected {FORMAT_VERSION}")
    name = doc.get("case")
    if name not in CASES:
        raise SwarmkitError(f"{p}: unknown case {name!r}; expected one of {', '.join(CASES)}")
    study = get_case(name)
    if case is not None:
        expected = case.name if isinstance(case, CaseStudy) else case
        if expected != study.name:
            raise SwarmkitError(
                f"{p}: policy is for case {study.name}; expected a policy for case {expected}"
            )
    if doc.get("kind") != study.policy_kind:
        raise SwarmkitError(
            f"{p}: kind {doc.get('kind')!r} does not match case {study.name}; expected {study.policy_kind!r}"
        )
    actions = doc.get("actions")
    if actions is not None and (not isinstance(actions, list) or len(actions) != study.n_actions):
        raise SwarmkitError(
            f"{p}: 'actions' must list the {study.n_actions} action label(s) of case {study.name}"
        )
    states = doc.get("states")
    if not isinstance(states, list):
        raise SwarmkitError(f"{p}: 'states' must be a list with one entry per state")
    matrix = np.full(study.policy_shape, np.nan)
    seen: set[int] = set()
    for i, entry in enumerate(states):
        if not isinstance(entry, dict) or "p" not in entry:
            raise SwarmkitError(f"{p}: states entry {i} must be a mapping with 'state' and 'p'")
        s = entry.get("state", i)
        if isinstance(s, bool) or not isinstance(s, int) or not 0 <= s < study.n_states:
            raise SwarmkitError(f"{p}: states entry {i}: state {s!r} is not in 0..{study.n_states - 1}")
        if s in seen:
            raise SwarmkitError(f"{p}: state {s} is listed twice")
        seen.add(s)
        row = entry["p"]
        if not isinstance(row, list):
            row = [row]
        if len(row) != study.n_actions:
            raise SwarmkitError(
                f"{p}: state {s} ({study.state_labels[s]}): {len(row)} probabilities; "
                f"case {study.name} has {study.n_actions} action(s)"
            )
        matrix[s] = [_number(v, f"{p}: state {s} ({study.state_labels[s]})") for v in row]
    missing = sorted(set(range(study.n_states)) - seen)
    if missing:
        raise SwarmkitError(
            f"{p}: policy has {len(seen)} states; case {study.name} expects {study.n_states} "
            f"(missing state(s) {', '.join(map(str, missing[:8]))})"
        )
    matrix = validate_policy(matrix, study, source=str(p))
    meta = doc.get("metadata") or {}
    if not isinstance(meta, dict):
        raise SwarmkitError(f"{p}: 'metadata' must be a mapping")
    return Policy(study.name, matrix, meta)


#: What a mark in ``policy show``'s note column means (why the row is not an optimised choice).
NOTES = {
    "unobserved": "never seen in the training data (Model 2 has no information): the training policy's row, "
    "not optimised",
    "blind spot": "Model 2 has no evidence that the actions differ here: pinned to the training policy",
}


def _state_list(meta: Mapping[str, Any], key: str, n_states: int) -> list[int] | None:
    """``metadata[key]`` as state ids (None when the file does not record it); a bad entry is ignored only
    if it is not a list of ids in range, so a file of another producer never breaks ``policy show``."""
    value = meta.get(key)
    if not isinstance(value, list):
        return None
    ids = [v for v in value if isinstance(v, int) and not isinstance(v, bool) and 0 <= v < n_states]
    return ids if len(ids) == len(value) else None


def state_notes(
    policy: Policy, unobserved: Sequence[int] | None = None
) -> tuple[dict[int, list[str]], list[str]]:
    """(state -> its marks, the marks nothing records: ``"unobserved"``, ``"blind spot"``).

    The marks come from what the optimize step records in the policy's metadata (``unobserved``,
    ``blind_spots``) and from ``unobserved`` (a Model 2's :attr:`~TransitionModel.unobserved`), so that a
    row that is the training policy (often a plain 0.500) is not read as an optimised choice.
    """
    n = policy.case_study.n_states
    recorded_unobs = _state_list(policy.metadata, "unobserved", n)
    blind = _state_list(policy.metadata, "blind_spots", n)
    unobs = set(recorded_unobs or ()) | set(unobserved or ())
    notes: dict[int, list[str]] = {}
    for s in sorted(unobs):
        notes.setdefault(s, []).append("unobserved")
    for s in blind or ():
        notes.setdefault(s, []).append("blind spot")
    unknown = [] if recorded_unobs is not None or unobserved is not None else ["unobserved"]
    return notes, unknown + ([] if blind is not None else ["blind spot"])


def format_policy(policy: Policy, decimals: int = 3, *, unobserved: Sequence[int] | None = None) -> str:
    """A labelled text table: one row per state (index and label), one column per action (its label), and a
    note column marking unobserved and blind-spot states (:func:`state_notes`; ``unobserved``: a Model 2's
    unobserved states), with what each mark means below the table."""
    notes, unknown = state_notes(policy, unobserved)
    states, actions = policy.labels
    cells = [[f"{v:.{decimals}f}" for v in row] for row in policy.matrix]
    idx_w = max(1, len(str(len(states) - 1)))
    lab_w = max(len("state"), *(len(lab) for lab in states))
    widths = [max(len(a), *(len(c[j]) for c in cells)) for j, a in enumerate(actions)]
    case = policy.case_study

    def line(idx: str, label: str, values: list[str], note: str = "") -> str:
        cols = [
            idx.rjust(idx_w),
            label.ljust(lab_w),
            *(v.rjust(w) for v, w in zip(values, widths, strict=True)),
            note,
        ]
        return "  ".join(cols).rstrip()

    head, rule = ("note", "----") if notes else ("", "")
    lines = [
        f"policy for case {case.name} ({case.title}); kind {case.policy_kind}",
        line("s", "state", list(actions), head),
        line("-" * idx_w, "-" * lab_w, ["-" * w for w in widths], rule),
    ]
    lines += [
        line(str(s), label, row, ", ".join(notes.get(s, [])))
        for s, (label, row) in enumerate(zip(states, cells, strict=True))
    ]
    lines += [f"{mark}: {text}" for mark, text in NOTES.items() if any(mark in v for v in notes.values())]
    if "blind_spot_delta" in policy.metadata and policy.metadata["blind_spot_delta"] is None:
        lines.append(
            "(its optimiser looked for no blind spots (blind_spot_delta: null), so none is marked: "
            "every observed row was optimised)"
        )
    if unknown:
        what = " or ".join({"unobserved": "unobserved", "blind spot": "blind spots"}[m] for m in unknown)
        hint = "; --model2 FILE marks the unobserved ones" if "unobserved" in unknown else ""
        lines.append(f"(this file does not record which states are {what}{hint})")
    return "\n".join(lines)
