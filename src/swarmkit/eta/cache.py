"""Where swarmkit keeps what it measured about this machine (calibrations, DAGs), the machine's CPU and
cores, and the code's hash.

Standard library only: :mod:`swarmkit.eta.schedule` and :mod:`swarmkit.eta.calibrate` both key their cache
files with it.
"""

from __future__ import annotations

import contextlib
import functools
import hashlib
import os
import platform
from pathlib import Path

#: Relocates the cache (calibrations, DAGs).
ENV_CACHE = "SWARMKIT_CACHE_DIR"


def cache_dir() -> Path:
    """``$SWARMKIT_CACHE_DIR``, else ``$XDG_CACHE_HOME/swarmkit``, else ``~/.cache/swarmkit``."""
    value = os.environ.get(ENV_CACHE)
    if value:
        return Path(value)
    xdg = os.environ.get("XDG_CACHE_HOME")
    return (Path(xdg) if xdg else Path.home() / ".cache") / "swarmkit"


def cpu_model() -> str:
    """The CPU's model name (Linux: /proc/cpuinfo), else what the platform says."""
    with contextlib.suppress(OSError):
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.lower().startswith("model name"):
                return line.split(":", 1)[1].strip()
    return platform.processor() or platform.machine() or "unknown CPU"


def core_count() -> int:
    """The cores this process may run on (its affinity: a SLURM allocation's, a container's)."""
    with contextlib.suppress(AttributeError, OSError):
        return len(os.sched_getaffinity(0))
    return os.cpu_count() or 1


@functools.cache
def source_digest() -> str:
    """A hash of the package's Python source (paths and bytes): changed code calibrates again."""
    root = Path(__file__).resolve().parents[1]
    h = hashlib.sha256()
    for p in sorted(root.rglob("*.py")):
        h.update(str(p.relative_to(root)).encode())
        h.update(p.read_bytes())
    return h.hexdigest()[:16]


__all__ = ["ENV_CACHE", "cache_dir", "core_count", "cpu_model", "source_digest"]
