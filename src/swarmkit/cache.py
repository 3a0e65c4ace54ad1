"""What swarmkit keeps outside a checkout between runs, and a bound on it (``swarmkit cache``).

Two caches grow with use and are shared by every checkout (and every user's case module) on a machine:

* **compiled kernels** (:func:`swarmkit.sim.compose.kernel_dir`): one copy of the step loop per
  (controller, fitness, hash of their sources), and what Python and numba write for it:
  ``__pycache__/<name>.cpython-*.pyc``, numba's index ``<name>.<function>-<line>.pyXY.nbi`` and machine code
  ``....nbc``, in ``__pycache__`` beside the copy or, when numba's cache is redirected (``$NUMBA_CACHE_DIR``),
  in numba's folder for the kernel folder. Every edit of a controller's source makes a new kernel; an old one
  is never used again by that checkout, but may be the live kernel of another checkout with the old source.
* **the ETA's measurements** (:func:`swarmkit.eta.cache.cache_dir`): ``calibration-<key>.json`` per machine
  and code version (``swarmkit estimate``, ``swarmkit progress``) and ``dags/<target>-j<N>-<key>.json`` (the
  jobs of a dry run).

Why :func:`prune` goes by age and not by "what this checkout would not produce": a checkout cannot know the
sources of the others, so the only safe sign that nobody needs an entry is that nobody has used it for a
while. An entry's last use is the latest access or modification time of any of its files (numba reads the
index on every load, Python reads the copy; :func:`mark_used` records a use explicitly). Reads are seen to
within a day: Linux's default ``relatime`` mount records an access only when the last one is older than the
file's change or than 24 hours, and ``noatime`` never does (then only :func:`mark_used` counts), so ``prune``
counts in days. Removing an entry is never wrong, only costly: the next run recompiles the kernel (tens
of seconds) or measures the machine again (about a minute). Looking is not using: reading a calibration for
the listing puts its access time back.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import re
import time
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

from swarmkit.errors import SwarmkitError
from swarmkit.sim.compose import mark_used

#: A kernel's module name: a step loop per (controller, fitness) (swarmkit.sim.compose.kernel_name), a
#: behaviour's generated controller or a fitness bound to one (swarmkit.sim.codegen): the names, then 16 hex
#: digits of its sources' hash; every file of the kernel starts with it, followed by ``.`` (``.py``,
#: ``.cpython-311.pyc``, ``.run_steps-127.py311.nbi``...).
KERNEL_NAME = re.compile(
    r"^(?P<name>swarmkit_(?:kernel|behaviour|fitness)_(?P<pair>\w+?)_(?P<hash>[0-9a-f]{16}))\."
)
#: Default of ``swarmkit cache prune --older-than``.
DEFAULT_DAYS = 30.0
DAY = 86400.0


@dataclass(frozen=True)
class Entry:
    """One thing a cache holds: a kernel (all its files) or one ETA file.

    Attributes:
        kind: ``"kernel"``, ``"calibration"`` or ``"dag"``.
        name: what a reader recognises (the kernel's pair and hash, the calibration's CPU...).
        files: every file that belongs to it.
        size: their total size [bytes].
        last_used: the latest access or modification time of its files [s since the epoch].
        detail: a short description (the kernel's files, the calibration's cases and code version).
    """

    kind: str
    name: str
    files: tuple[Path, ...]
    size: int
    last_used: float
    detail: str = ""


def _stamp(files: Iterable[Path]) -> tuple[int, float]:
    """(total size, latest access or modification time) of ``files`` (those that vanished count nothing)."""
    size, last = 0, 0.0
    for f in files:
        with contextlib.suppress(OSError):
            st = f.stat()
            size += st.st_size
            last = max(last, st.st_atime, st.st_mtime)
    return size, last


def _read_json_unseen(path: Path) -> object:
    """A JSON file's content, its access time put back (listing a cache is not a use of it); None if
    unreadable."""
    try:
        st = path.stat()
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    with contextlib.suppress(OSError):
        os.utime(path, ns=(st.st_atime_ns, st.st_mtime_ns))
    return data


# ---------------------------------------------------------------------------------------------- kernels
def numba_dirs(kernels: Path) -> list[Path]:
    """The folders numba writes the kernels' index and machine code to: ``__pycache__`` beside them, and
    with ``$NUMBA_CACHE_DIR`` its folder for ``kernels`` (named as numba's ``UserProvidedCacheLocator``
    names it: the folder's name and the SHA-1 of its absolute path)."""
    dirs = [kernels / "__pycache__"]
    redirected = os.environ.get("NUMBA_CACHE_DIR")
    if redirected:
        parent = os.path.abspath(kernels)
        sub = f"{os.path.basename(parent)}_{hashlib.sha1(parent.encode()).hexdigest()}"
        dirs.append(Path(redirected) / sub)
    return dirs


def kernel_entries(kernels: str | os.PathLike[str] | None = None) -> list[Entry]:
    """Every kernel in ``kernels`` (default :func:`swarmkit.sim.compose.kernel_dir`) with all its files,
    also a kernel whose copy is gone but whose compiled files are left; oldest use first."""
    if kernels is None:
        from swarmkit.sim.compose import kernel_dir

        kernels = kernel_dir()
    root = Path(kernels)
    groups: dict[str, list[Path]] = {}
    pairs: dict[str, tuple[str, str]] = {}
    for folder in (root, *numba_dirs(root)):
        with contextlib.suppress(OSError):
            for f in folder.iterdir():
                m = KERNEL_NAME.match(f.name)
                if m and f.is_file():
                    groups.setdefault(m["name"], []).append(f)
                    pairs[m["name"]] = (m["pair"], m["hash"])
    out = []
    for name, files in groups.items():
        size, last = _stamp(files)
        pair, digest = pairs[name]
        has_copy = (root / f"{name}.py") in files
        compiled = sum(f.suffix == ".nbc" for f in files)
        detail = f"{compiled} compiled function(s)" + ("" if has_copy else "; its loop copy is gone")
        out.append(Entry("kernel", f"{pair} {digest}", tuple(sorted(files)), size, last, detail))
    return sorted(out, key=lambda e: e.last_used)


# ---------------------------------------------------------------------------------------------- the ETA's
def eta_entries(cache: str | os.PathLike[str] | None = None) -> list[Entry]:
    """The calibrations and cached dry runs in ``cache`` (default :func:`swarmkit.eta.cache.cache_dir`);
    oldest use first. Only those files: the default kernel folder lies inside the same folder."""
    if cache is None:
        from swarmkit.eta.cache import cache_dir

        cache = cache_dir()
    root = Path(cache)
    out = []
    for f in sorted(root.glob("calibration-*.json")):
        size, last = _stamp([f])
        data = _read_json_unseen(f)
        key = data.get("key", {}) if isinstance(data, dict) else {}
        if isinstance(data, dict) and isinstance(key, dict):
            cases = ", ".join(data.get("cases", {}) or ()) or "no cases"
            name = f"{key.get('cpu', '?')}, {key.get('cores', '?')} cores"
            detail = (
                f"cases {cases}; swarmkit {key.get('swarmkit', '?')} source {key.get('source', '?')}; "
                f"measured {data.get('when', '?')}"
            )
        else:
            name, detail = f.name, "unreadable"
        out.append(Entry("calibration", name, (f,), size, last, detail))
    for f in sorted((root / "dags").glob("*.json")):
        size, last = _stamp([f])
        out.append(Entry("dag", f.stem, (f,), size, last, "the jobs of one dry run"))
    return sorted(out, key=lambda e: e.last_used)


# ---------------------------------------------------------------------------------------------- pruning
def check_days(days: float) -> float:
    """``days`` as a float >= 0, else a SwarmkitError naming the value."""
    try:
        value = float(days)
    except (TypeError, ValueError):
        raise SwarmkitError(f"--older-than {days!r}: expected a number of days (>= 0)") from None
    if not (value >= 0.0 and value != float("inf")):
        raise SwarmkitError(f"--older-than {days!r}: expected a number of days (>= 0)")
    return value


def stale(entries: Iterable[Entry], days: float, *, now: float | None = None) -> list[Entry]:
    """The entries nobody has used for more than ``days`` days."""
    cutoff = (time.time() if now is None else now) - check_days(days) * DAY
    return [e for e in entries if e.last_used < cutoff]


def remove(entries: Iterable[Entry]) -> int:
    """Delete the entries' files (one that is already gone is skipped); the bytes freed."""
    freed = 0
    for e in entries:
        for f in e.files:
            with contextlib.suppress(FileNotFoundError):
                size = f.stat().st_size
                f.unlink()
                freed += size
    return freed


def human_size(n: float) -> str:
    """``"12.3 MB"``: bytes for a reader (powers of 1000, as ``du --si``)."""
    for unit in ("B", "kB", "MB", "GB"):
        if n < 1000 or unit == "GB":
            return f"{n:.0f} {unit}" if unit == "B" else f"{n:.1f} {unit}"
        n /= 1000
    raise AssertionError("unreachable")


def human_age(seconds: float) -> str:
    """``"3.2 days"``, ``"5 h"``, ``"2 min"``: how long ago."""
    if seconds >= DAY:
        return f"{seconds / DAY:.1f} days"
    if seconds >= 3600:
        return f"{seconds / 3600:.0f} h"
    return f"{max(seconds, 0) / 60:.0f} min"


__all__ = [
    "DEFAULT_DAYS",
    "Entry",
    "check_days",
    "eta_entries",
    "human_age",
    "human_size",
    "kernel_entries",
    "mark_used",
    "numba_dirs",
    "remove",
    "stale",
]
