"""Registry of case studies: one door for the built-in cases and for everyone else's.

A *case module* is a Python module that defines a module-level ``CASE`` (a :class:`CaseStudy`) or ``CASES``
(an iterable of them). Case modules come from, in this order:

1. the entry-point group ``swarmkit.cases`` (:mod:`importlib.metadata`): each entry point names a case
   module (``A = "swarmkit.cases.a"``) or a :class:`CaseStudy` object (``D = "mylab.cases:DISPERSION"``).
   swarmkit's four built-in cases are registered this way (``pyproject.toml``); where the installed metadata
   is stale (a source checkout installed before the entry points existed), the built-in modules that no
   entry point names are loaded as if one did;
2. the modules named by the user: the environment variable :data:`ENV_VAR` (``SWARMKIT_CASE_MODULES``, names
   separated by ``os.pathsep``), which the CLI's ``--case-module`` and the workflow's ``case_modules`` set for
   their child processes, and :func:`load_case_modules`. A name is a dotted module name (``mylab.cases``)
   or the path of a ``.py`` file (absolute, or relative to the working directory).

Loading is lazy and idempotent: nothing is imported until a case is looked up (:func:`get_case`,
:data:`CASES`, :func:`available_cases`), so ``swarmkit --help`` pays nothing; a module already loaded is not
loaded again (a file is known by its resolved path). Every source goes through one function
(:func:`_cases_of`), and a failure raises :class:`~swarmkit.errors.SwarmkitError` naming the module before
any case of that load is registered: a module that fails to import (with the original exception), one with no
``CASE``/``CASES``, two modules that define the same case name.

How to add a case study: docs/design.md ("How to add a case study"); a module's declarations are checked by
``swarmkit check-case NAME``.
"""

from __future__ import annotations

import copyreg
import hashlib
import importlib
import importlib.util
import os
import sys
from collections.abc import Iterable, Iterator, Mapping, Sequence
from pathlib import Path
from types import ModuleType
from typing import Any

from swarmkit.cases.base import CaseStudy
from swarmkit.errors import SwarmkitError

#: The entry-point group of case modules.
ENTRY_POINT_GROUP = "swarmkit.cases"
#: The environment variable naming extra case modules (``os.pathsep``-separated), read on first use.
ENV_VAR = "SWARMKIT_CASE_MODULES"
#: swarmkit's own case modules (also its entry points): the fallback where the metadata lacks them.
BUILTIN_MODULES = ("swarmkit.cases.a", "swarmkit.cases.b1", "swarmkit.cases.b2", "swarmkit.cases.c")
#: What to do about an unknown case, appended to the error.
HOW_TO_ADD = "add its module with --case-module or case_modules"

_registry: dict[str, CaseStudy] = {}
#: case name -> where it came from (``case module 'x'``, ``entry point 'D' of mylab``).
_origin: dict[str, str] = {}
#: case name -> the key of its source module (a module name, or ``file:<resolved path>``).
_source_of: dict[str, str] = {}
#: keys of the sources loaded so far.
_loaded: set[str] = set()
#: whether the entry points are loaded; the value of ENV_VAR last loaded.
_state: dict[str, Any] = {"ready": False, "env": ""}


# ------------------------------------------------------------------------------------------ sources
def _is_path(name: str) -> bool:
    return name.endswith(".py") or os.sep in name or (os.altsep is not None and os.altsep in name)


def _key(name: str) -> str:
    """The identity of a source: a resolved file path, or the module name."""
    return f"file:{Path(name).resolve()}" if _is_path(name) else name


def _import(name: str) -> ModuleType:
    """Import a case module by dotted name or by file path; a SwarmkitError naming it on failure."""
    try:
        if not _is_path(name):
            return importlib.import_module(name)
        path = Path(name).resolve()
        if not path.is_file():
            raise FileNotFoundError(f"no such file: {path}")
        digest = hashlib.sha1(str(path).encode()).hexdigest()[:10]
        mod_name = f"swarmkit_case_module_{path.stem}_{digest}"
        if mod_name in sys.modules:
            return sys.modules[mod_name]
        spec = importlib.util.spec_from_file_location(mod_name, path)
        if spec is None or spec.loader is None:
            raise ImportError(f"cannot load {path} as a Python module")
        module = importlib.util.module_from_spec(spec)
        sys.modules[mod_name] = module
        try:
            spec.loader.exec_module(module)
        except BaseException:
            del sys.modules[mod_name]
            raise
        return module
    except SwarmkitError:
        raise
    except Exception as exc:  # noqa: BLE001 - any import failure is the module's, reported with it
        raise SwarmkitError(f"case module {name!r} failed to import: {type(exc).__name__}: {exc}") from exc


def _cases_of(obj: Any, where: str) -> list[CaseStudy]:
    """The case studies a loaded source holds: a CaseStudy, or a module's ``CASE`` / ``CASES``."""
    if isinstance(obj, CaseStudy):
        return [obj]
    if isinstance(obj, ModuleType):
        found: list[Any] = []
        if hasattr(obj, "CASE"):
            found.append(obj.CASE)
        if hasattr(obj, "CASES"):
            many = obj.CASES
            if isinstance(many, Mapping):
                many = many.values()
            if isinstance(many, CaseStudy | str) or not isinstance(many, Iterable):
                raise SwarmkitError(
                    f"{where}: CASES must be an iterable of CaseStudy, not {type(many).__name__}"
                )
            found.extend(many)
        if not found:
            raise SwarmkitError(
                f"{where} defines no case study: expected a module-level CASE (a CaseStudy) or CASES "
                "(an iterable of CaseStudy)"
            )
        bad = [type(c).__name__ for c in found if not isinstance(c, CaseStudy)]
        if bad:
            raise SwarmkitError(f"{where}: CASE/CASES hold {', '.join(bad)}, not CaseStudy")
        return found
    raise SwarmkitError(f"{where} is a {type(obj).__name__}, neither a case module nor a CaseStudy")


def _entry_point_sources() -> list[tuple[str, str, Any]]:
    """``(key, where, loader)`` of every entry point of the group, then the built-ins no entry point names."""
    from importlib.metadata import entry_points

    out: list[tuple[str, str, Any]] = []
    named: set[str] = set()
    eps = sorted(
        entry_points(group=ENTRY_POINT_GROUP), key=lambda ep: (ep.value not in BUILTIN_MODULES, ep.name)
    )
    seen: set[str] = set()
    for ep in eps:
        if ep.value in seen:  # the same entry point of two copies of one distribution on the path
            continue
        seen.add(ep.value)
        dist = getattr(ep, "dist", None)
        owner = f" of {dist.name}" if dist is not None and getattr(dist, "name", None) else ""
        where = f"case module {ep.value!r} (entry point {ep.name!r}{owner})"
        module, _, attr = ep.value.partition(":")
        named.add(module.strip())
        out.append((ep.value if attr else module.strip(), where, ep))
    for module in BUILTIN_MODULES:
        if module not in named:
            out.append((module, f"case module {module!r}", module))
    return out


def _file_key(obj: Any) -> str | None:
    """The resolved source file of a loaded module (None: not a module, or none)."""
    file = getattr(obj, "__file__", None) if isinstance(obj, ModuleType) else None
    return f"file:{Path(file).resolve()}" if file else None


def _env_names() -> list[str]:
    return [n.strip() for n in os.environ.get(ENV_VAR, "").split(os.pathsep) if n.strip()]


def _load(sources: Sequence[tuple[str, str, Any]]) -> None:
    """Load the sources not loaded yet and register their cases, all or nothing."""
    new: dict[str, tuple[CaseStudy, str, str]] = {}
    keys: list[str] = []
    for key, where, loader in sources:
        if key in _loaded or key in keys:
            continue
        if isinstance(loader, str):
            obj = _import(loader)
        else:  # an entry point
            try:
                obj = loader.load()
            except Exception as exc:  # noqa: BLE001
                raise SwarmkitError(f"{where} failed to import: {type(exc).__name__}: {exc}") from exc
        keys.append(key)
        file_key = _file_key(obj)
        if file_key is not None and file_key != key:
            if file_key in _loaded or file_key in keys:  # one file named two ways (module name, path)
                continue
            keys.append(file_key)
        for case in _cases_of(obj, where):
            name = case.name
            old = new.get(name) or (
                (_registry[name], _origin[name], _source_of[name]) if name in _registry else None
            )
            if old is not None:
                if old[0] is case:  # the same object, re-exported by another module
                    continue
                raise SwarmkitError(f"case {name!r} is defined twice: by {old[1]} and by {where}")
            new[name] = (case, where, key)
    for name, (case, where, key) in new.items():
        _registry[name], _origin[name], _source_of[name] = case, where, key
    _loaded.update(keys)


def _ensure() -> None:
    """Load the built-ins, the entry points and the environment's modules on first use."""
    if not _state["ready"]:
        _load(_entry_point_sources())
        _state["ready"] = True
    env = os.environ.get(ENV_VAR, "")
    if env != _state.get("env", ""):
        _load([(_key(n), f"case module {n!r}", n) for n in _env_names()])
        _state["env"] = env


def _export(names: Iterable[str]) -> None:
    """Add case-module names to :data:`ENV_VAR` (files as absolute paths) for child processes."""
    current = _env_names()
    have = {_key(n) for n in current}
    for name in names:
        if _key(name) not in have:
            current.append(str(Path(name).resolve()) if _is_path(name) else name)
            have.add(_key(name))
    if current:
        os.environ[ENV_VAR] = os.pathsep.join(current)


# ------------------------------------------------------------------------------------------ public API
def export_case_modules(names: Iterable[str]) -> None:
    """Name extra case modules for this process and its children (:data:`ENV_VAR`) without importing them:
    they load on the first case lookup (what ``swarmkit --case-module`` does)."""
    _export(list(names))


def load_case_modules(names: Iterable[str]) -> list[str]:
    """Load case modules now (dotted names or ``.py`` paths), register their cases, and export them in
    :data:`ENV_VAR` for child processes (workflow jobs, the pymunk engine's worker processes); the names
    of the cases they define. Idempotent: a module already loaded is not loaded again."""
    names = [str(n) for n in names]
    _ensure()
    _load([(_key(n), f"case module {n!r}", n) for n in names])
    _export(names)
    keys = {_key(n) for n in names}
    return [c for c, k in _source_of.items() if k in keys]


def available_cases() -> list[str]:
    """The names of every registered case study (built-ins first)."""
    _ensure()
    return list(_registry)


def get_case(name: str) -> CaseStudy:
    """The registered case study called ``name``; a clear error for an unknown name."""
    _ensure()
    try:
        return _registry[name]
    except KeyError:
        raise SwarmkitError(
            f"unknown case {name!r}; expected one of {', '.join(_registry)} ({HOW_TO_ADD})"
        ) from None


def case_origin(name: str) -> str:
    """Where case ``name`` was registered from, in words (``case module 'swarmkit.cases.a' (entry ...)``)."""
    get_case(name)
    return _origin[name]


def is_builtin(name: str) -> bool:
    """Whether ``name`` is one of swarmkit's own case studies (a module of this package)."""
    get_case(name)
    module = _source_of[name].partition(":")[0]
    return module in BUILTIN_MODULES


def rebuild_case(name: str, params: Mapping[str, float]) -> CaseStudy:
    """A case unpickled in another process (the pymunk engine's workers): the registered case ``name`` with
    ``params``. The worker finds the case modules as the parent did, through :data:`ENV_VAR` (exported by
    ``--case-module``, ``case_modules`` and :func:`load_case_modules`)."""
    case = get_case(name)
    return case if dict(case.params) == dict(params) else case.with_params(**params)


def _reduce_case(case: CaseStudy) -> tuple[Any, tuple[str, dict[str, float]]]:
    """Pickle a case by its name and parameters (its compiled controller is no value to send): the case
    must be the registered one up to its parameters, which :func:`rebuild_case` gives back."""
    params = dict(case.params)
    try:
        same = rebuild_case(case.name, params) == case
    except SwarmkitError:
        same = False
    if not same:
        raise SwarmkitError(
            f"case {case.name!r} differs from the registered case of that name by more than its parameters, "
            f"so another process cannot rebuild it; register it in a case module ({HOW_TO_ADD})"
        )
    return rebuild_case, (case.name, params)


copyreg.pickle(CaseStudy, _reduce_case)


class _Cases(Mapping[str, CaseStudy]):
    """The registry as a read-only mapping name -> CaseStudy that loads the case modules on first use."""

    def __getitem__(self, name: str) -> CaseStudy:
        _ensure()
        return _registry[name]

    def __iter__(self) -> Iterator[str]:
        _ensure()
        return iter(list(_registry))

    def __len__(self) -> int:
        _ensure()
        return len(_registry)

    def __repr__(self) -> str:
        return f"CASES({', '.join(self)})"


#: Every registered case study by name (a lazy mapping: see :func:`get_case`).
CASES: Mapping[str, CaseStudy] = _Cases()

__all__ = [
    "BUILTIN_MODULES",
    "CASES",
    "ENTRY_POINT_GROUP",
    "ENV_VAR",
    "CaseStudy",
    "available_cases",
    "case_origin",
    "export_case_modules",
    "get_case",
    "is_builtin",
    "load_case_modules",
    "rebuild_case",
]
