"""The paper's figures 4–12 from swarmkit's result tables, plus the summary page of a results folder.

One function per figure, ``plot_<name>(data, *, case, out) -> [png, pdf]``; ``data`` is a pandas DataFrame
or the path of a CSV or Parquet file with the columns documented in each module. Every figure is written as
``out.png`` (150 dpi) and ``out.pdf``, atomically, in one house style (:mod:`swarmkit.plots._common`).

The names below are imported on first use (PEP 562), so that ``swarmkit --help`` and the registry
(:mod:`swarmkit.plots.registry`) do not load matplotlib.
"""

from __future__ import annotations

import importlib
from typing import Any

from swarmkit.plots import registry as _registry

_WHERE = {
    # The plotting functions: derived from the registry (one entry per figure is the only list of figures).
    **{spec.target.split(":")[1]: spec.target.split(":")[0] for spec in _registry.FIGURES.values()},
    "write_index": "summary",
    "FIGURES": "registry",
    "FigureSpec": "registry",
}

__all__ = sorted(_WHERE)


def __getattr__(name: str) -> Any:
    if name in _WHERE:
        return getattr(importlib.import_module(f"{__name__}.{_WHERE[name]}"), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted([*globals(), *_WHERE])
