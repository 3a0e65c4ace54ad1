"""Registry of case studies.

Every module of this package that defines a module-level ``CASE`` (a :class:`CaseStudy`) is registered
under ``CASE.name`` at import time, so adding a case study is adding one file here.
"""

from __future__ import annotations

import importlib
import pkgutil

from swarmkit.cases.base import CaseStudy
from swarmkit.errors import SwarmkitError

CASES: dict[str, CaseStudy] = {}


def _discover() -> None:
    for info in sorted(pkgutil.iter_modules(__path__), key=lambda m: m.name):
        if info.name.startswith("_") or info.name == "base":
            continue
        module = importlib.import_module(f"{__name__}.{info.name}")
        case = getattr(module, "CASE", None)
        if isinstance(case, CaseStudy):
            if case.name in CASES:
                raise RuntimeError(f"two case modules define case {case.name!r}")
            CASES[case.name] = case


def get_case(name: str) -> CaseStudy:
    """The registered case study called ``name``; a clear error for an unknown name."""
    try:
        return CASES[name]
    except KeyError:
        raise SwarmkitError(f"unknown case {name!r}; expected one of {', '.join(CASES)}") from None


_discover()

__all__ = ["CASES", "CaseStudy", "get_case"]
