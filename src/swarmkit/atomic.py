"""Atomic writes: a reader sees the old file or the whole new one, never a part; a failed write loses nothing.

Every file swarmkit writes goes through :func:`atomic_path` (a temporary file beside the target, moved onto it
with :func:`os.replace` only once complete). This module needs nothing but the standard library, so the light
modules (policies, reports, Model 2's JSON) write through it without loading pandas or pyarrow.
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from collections.abc import Iterator
from pathlib import Path

_UMASK = os.umask(0o022)
os.umask(_UMASK)


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike[str]) -> Iterator[Path]:
    """Yield a temporary path beside ``path``; on success move it onto ``path``, on error remove it.

    The temporary file is in the same folder, so :func:`os.replace` is atomic (same file system): readers
    see either the old file or the complete new one, never a partial one.
    """
    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp_name = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=target.parent)
    os.close(fd)
    tmp = Path(tmp_name)
    os.chmod(tmp, 0o666 & ~_UMASK)  # mkstemp makes 0600; a result file should be as readable as any other
    try:
        yield tmp
        os.replace(tmp, target)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            tmp.unlink()
        raise


def atomic_write_bytes(path: str | os.PathLike[str], data: bytes) -> None:
    """Write ``data`` to ``path`` atomically."""
    with atomic_path(path) as tmp:
        tmp.write_bytes(data)


def atomic_write_text(path: str | os.PathLike[str], text: str) -> None:
    """Write a UTF-8 text file atomically: readers see the old file or the whole new one."""
    atomic_write_bytes(path, text.encode("utf-8"))
