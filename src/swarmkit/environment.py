"""What environment made a results folder: the installed versions and the lock file's hash.

Why: the recorded logbooks and the byte-identity promises (docs/reproduction.md) hold for one set of library
versions; numpy, numba, torch or pyarrow releasing a new version can change a result with no change to our
code. ``make setup`` installs the exact versions of ``requirements.lock``; every results folder gets
``environment.json`` (the workflow's ``environment`` rule) naming the versions it ran with, the lock's sha256,
and every package whose installed version is not the locked one, so a reader can tell a locked run from an
unlocked one.

``python -m swarmkit.environment --lock requirements.lock --out results/environment.json`` writes the record;
``python -m swarmkit.environment --diff requirements.lock`` prints what moved between the lock and this
environment (``make test-latest``). Only the standard library is used (the record costs no import of numpy).
"""

from __future__ import annotations

import argparse
import hashlib
import json
import platform
import re
import sys
from collections.abc import Mapping, Sequence
from importlib import metadata
from pathlib import Path
from typing import Any

from swarmkit.atomic import atomic_write_text
from swarmkit.errors import SwarmkitError

#: Not compared with the lock: swarmkit itself (installed from the tree) and pip (make setup pins it apart).
_NOT_COMPARED = frozenset({"swarmkit", "pip"})

#: A pinned line of a pip-compile lock: ``name==version`` (an environment marker or comment may follow).
_PIN = re.compile(r"^([A-Za-z0-9][A-Za-z0-9._-]*)==([^\s;#]+)")


def canonical(name: str) -> str:
    """A distribution name as PEP 503 compares them: ``PyYAML`` is ``pyyaml``."""
    return re.sub(r"[-_.]+", "-", name).lower()


def read_lock(path: str | Path) -> dict[str, str]:
    """``{name: version}`` of a pip-compile lock; a line that is no pin, option or comment is an error."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise SwarmkitError(f"lock file {path}: cannot read it ({exc.strerror or exc})") from None
    pins: dict[str, str] = {}
    for number, raw in enumerate(text.splitlines(), start=1):
        line = raw.strip()
        if not line or line.startswith(("#", "-")):
            continue
        match = _PIN.match(line)
        if match is None:
            raise SwarmkitError(f"lock file {path}, line {number}: {line!r} is not 'name==version'")
        pins[canonical(match.group(1))] = match.group(2)
    if not pins:
        raise SwarmkitError(f"lock file {path}: no 'name==version' line")
    return pins


def installed() -> dict[str, str]:
    """``{name: version}`` of every distribution this interpreter sees (swarmkit itself included)."""
    out: dict[str, str] = {}
    for dist in metadata.distributions():
        name = dist.metadata["Name"]
        if name:
            out.setdefault(canonical(name), dist.version)
    return dict(sorted(out.items()))


def file_sha256(path: str | Path) -> str:
    """The sha256 of a file's bytes (hex): the lock's identity, as ``sha256sum`` prints it."""
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


Moves = dict[str, list[tuple[str, str | None, str | None]]]


def moved(lock: Mapping[str, str], now: Mapping[str, str]) -> Moves:
    """What differs between a lock and an environment: ``changed`` (name, locked, installed), ``added`` (in
    the environment only) and ``missing`` (locked, not installed); swarmkit and pip are left out."""
    names = (set(lock) | set(now)) - _NOT_COMPARED
    out: Moves = {"changed": [], "added": [], "missing": []}
    for name in sorted(names):
        a, b = lock.get(name), now.get(name)
        if a is None:
            out["added"].append((name, None, b))
        elif b is None:
            out["missing"].append((name, a, None))
        elif a != b:
            out["changed"].append((name, a, b))
    return out


def record(lock_path: str | Path | None) -> dict[str, Any]:
    """This process's environment: Python, platform, installed versions, the lock and its drift."""
    now = installed()
    rec: dict[str, Any] = {
        "python": platform.python_version(),
        "implementation": platform.python_implementation(),
        "platform": platform.platform(),
        "machine": platform.machine(),
        "executable": sys.executable,
        "packages": now,
    }
    if lock_path is None or not Path(lock_path).is_file():
        rec["lock"] = None  # no lock beside the workflow: the versions above are all there is
        return rec
    diff = moved(read_lock(lock_path), now)
    rec["lock"] = {
        "path": Path(lock_path).name,
        "sha256": file_sha256(lock_path),
        # "matches": every locked package installed at its locked version (extra packages are allowed: a
        # user's own case module, an editor's plugins)
        "matches": not diff["changed"] and not diff["missing"],
        "changed": {n: {"locked": a, "installed": b} for n, a, b in diff["changed"]},
        "missing": [n for n, _, _ in diff["missing"]],
    }
    return rec


def write_record(out: str | Path, lock_path: str | Path | None) -> None:
    """Write :func:`record` as JSON, atomically."""
    atomic_write_text(out, json.dumps(record(lock_path), indent=2, sort_keys=True) + "\n")


def drift_summary(path: str | Path) -> str:
    """One line on a written record: the lock it matches, or how far the environment is from it."""
    rec = json.loads(Path(path).read_text(encoding="utf-8"))
    lock = rec.get("lock")
    if lock is None:
        return f"{path}: no lock file; {len(rec['packages'])} packages recorded"
    if lock["matches"]:
        return f"{path}: the environment is {lock['path']}'s (sha256 {lock['sha256'][:12]})"
    return (
        f"{path}: NOT {lock['path']}'s (sha256 {lock['sha256'][:12]}): "
        f"{len(lock['changed'])} other versions, {len(lock['missing'])} missing"
    )


def fingerprint(lock_path: str | Path | None) -> str:
    """A short hash of the installed versions and the lock's bytes: a workflow parameter, so the results'
    ``environment.json`` is rewritten when either changes."""
    h = hashlib.sha256(json.dumps(installed(), sort_keys=True).encode())
    if lock_path is not None and Path(lock_path).is_file():
        h.update(Path(lock_path).read_bytes())
    return h.hexdigest()[:16]


def format_moved(diff: Moves) -> str:
    """``diff`` (:func:`moved`) as lines a person reads: ``numpy 2.4.6 -> 2.5.0``."""
    lines = [f"  {n} {a} -> {b}" for n, a, b in diff["changed"]]
    lines += [f"  {n} (new) {b}" for n, _, b in diff["added"]]
    lines += [f"  {n} {a} (not installed)" for n, a, _ in diff["missing"]]
    return "\n".join(lines) if lines else "  nothing: every locked version is the installed one"


def main(argv: Sequence[str] | None = None) -> int:
    prog = "python -m swarmkit.environment"
    parser = argparse.ArgumentParser(prog=prog, description=__doc__.split("\n")[0])
    parser.add_argument("--lock", type=Path, default=None, help="the lock file (requirements.lock)")
    parser.add_argument("--out", type=Path, default=None, help="write the environment record (JSON) here")
    parser.add_argument("--diff", type=Path, default=None, metavar="LOCK", help="print what moved since LOCK")
    args = parser.parse_args(argv)
    if args.out is None and args.diff is None:
        parser.error("give --out and/or --diff")
    try:
        if args.out is not None:
            write_record(args.out, args.lock)
        if args.diff is not None:
            diff = moved(read_lock(args.diff), installed())
            print(f"what moved since {args.diff} (sha256 {file_sha256(args.diff)[:12]}):")
            print(format_moved(diff))
    except SwarmkitError as exc:
        print(f"{parser.prog}: error: {exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
