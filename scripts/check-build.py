#!/usr/bin/env python3
"""Fail when building a Python project prints a deprecation warning of its own.

Why: setuptools announces what it will stop building months ahead (``project.license`` as a TOML table stops
on 2027-02-18), as a warning in the middle of an install log that nobody reads. This builds the project's
wheel the way ``pip install`` does (an isolated build environment with the newest build backend that
``[build-system] requires`` allows) and fails, naming each warning, when the build prints one. A clean build
of the repository is part of the test suite (tests/test_packaging.py), so a new deprecation is seen the day it
appears.

    python scripts/check-build.py [PROJECT_DIR]        (default: the repository root)
    python scripts/check-build.py --log install.log    check a saved install log instead of building

Exit status: 0 clean, 1 deprecation warnings found (listed on stderr), 2 the build itself failed.
"""

from __future__ import annotations

import argparse
import re
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
#: A warning of the build backend or of the project's metadata. pip's notes about the machine's package
#: index ("Location ... is ignored") are the machine's, not the project's, and do not match.
DEPRECATION = re.compile(r"deprecat|BuildBackendWarning|SetuptoolsWarning", re.IGNORECASE)


def deprecations(log: str) -> list[str]:
    """The lines of a build or install log that announce a deprecation, in order, each once."""
    seen: dict[str, None] = {}
    for line in log.splitlines():
        if DEPRECATION.search(line):
            seen.setdefault(line.strip(), None)
    return list(seen)


def build_log(project: Path) -> tuple[int, str]:
    """Build ``project``'s wheel into a scratch folder with pip (verbose: the backend's own output kept)."""
    with tempfile.TemporaryDirectory(prefix="swarmkit-check-build-") as out:
        res = subprocess.run(
            [sys.executable, "-m", "pip", "wheel", "--no-deps", "-v", "-w", out, str(project)],
            capture_output=True,
            text=True,
            check=False,
        )
    return res.returncode, res.stdout + res.stderr


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("project", nargs="?", type=Path, default=ROOT, help="project folder (pyproject.toml)")
    parser.add_argument("--log", type=Path, help="check this saved log instead of building")
    args = parser.parse_args(argv)
    if args.log is not None:
        code, log, what = 0, args.log.read_text(errors="replace"), str(args.log)
    else:
        code, log, what = *build_log(args.project), f"building {args.project}"
    if code != 0:
        print(f"check-build: {what} failed (exit {code}):\n{log[-3000:]}", file=sys.stderr)
        return 2
    found = deprecations(log)
    if found:
        print(f"check-build: {what} printed {len(found)} deprecation warning(s):", file=sys.stderr)
        for line in found:
            print(f"  {line}", file=sys.stderr)
        return 1
    print(f"check-build: {what}: no deprecation warnings")
    return 0


if __name__ == "__main__":
    sys.exit(main())
