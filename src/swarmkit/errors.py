"""One exception type for every user-facing error.

The CLI catches :class:`SwarmkitError` and prints its message as a single line (exit status 2), so a message
must name the file, key or value at fault and say what was expected. Estimators (Model 1, Model 2) check
that they are fitted with :func:`check_is_fitted`, which raises :class:`NotFittedError`, one of them.
"""

from __future__ import annotations

from collections.abc import Sequence


class SwarmkitError(ValueError):
    """Bad input from a user: a file, key or value that is not what swarmkit expects."""


class NotFittedError(SwarmkitError, AttributeError):
    """An estimator asked for what it learns before it has learned it (scikit-learn's ``NotFittedError``)."""


def is_fitted(estimator: object, attributes: str | Sequence[str] | None = None) -> bool:
    """Whether ``estimator`` has been fitted (or loaded).

    Fitted means, in this order: the named learned ``attributes`` all exist; else the estimator's own
    ``__is_fitted__()`` says so (wrappers that delegate to the models they hold); else every attribute of its
    class's ``FITTED_ATTRIBUTES`` exists; else it has any learned attribute (a public name ending in ``_``,
    scikit-learn's convention).
    """
    if attributes is not None:
        names = [attributes] if isinstance(attributes, str) else list(attributes)
        return all(hasattr(estimator, name) for name in names)
    own = getattr(estimator, "__is_fitted__", None)
    if callable(own):
        return bool(own())
    declared = getattr(type(estimator), "FITTED_ATTRIBUTES", None)
    if declared:
        return all(hasattr(estimator, name) for name in declared)
    return any(k.endswith("_") and not k.startswith("_") for k in vars(estimator))


def check_is_fitted(
    estimator: object, attributes: str | Sequence[str] | None = None, *, msg: str | None = None
) -> None:
    """Raise :class:`NotFittedError` unless ``estimator`` is fitted (see :func:`is_fitted`).

    The one check every estimator, wrapper and caller uses before reading learned state, so that "not fitted"
    reads the same everywhere: ``msg`` (default: the estimator's ``NOT_FITTED`` text, or a generic one).
    """
    if not is_fitted(estimator, attributes):
        text = msg or getattr(estimator, "NOT_FITTED", None)
        raise NotFittedError(text or f"{type(estimator).__name__} is not fitted yet: call fit() first")
