#!/usr/bin/env python3
"""Compare two results/ trees of the same configuration, e.g. a local run and a SLURM run.

    python scripts/compare-results.py results-a results-b

Every file must exist in both trees. Files that must be deterministic (datasets, models, checkpoints,
policies, reports, tables) must be byte-identical. Figures (PNG/PDF/GIF/SVG) only have to exist in both:
they carry metadata such as creation dates. Logs (the rules' *.log files, SLURM's logs) and Snakemake's
markers are not compared. Prints what was compared per kind and every difference; exit status 0 when the
trees agree, 1 when they do not, 2 on a usage error.
"""

from __future__ import annotations

import argparse
import hashlib
import sys
from collections import Counter
from pathlib import Path

FIGURES = {".png", ".pdf", ".gif", ".svg"}
SKIPPED_NAMES = {".snakemake_timestamp"}
SKIPPED_DIRS = {"slurm-logs", ".snakemake"}


def kind(path: Path) -> str | None:
    """'figure', 'skip' or the file's suffix (a kind that is byte-compared)."""
    if path.name in SKIPPED_NAMES or path.suffix == ".log" or SKIPPED_DIRS & set(path.parts):
        return "skip"
    if path.suffix.lower() in FIGURES:
        return "figure"
    return path.suffix.lower() or "(none)"


def digest(path: Path) -> str:
    h = hashlib.sha256()
    with path.open("rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def files(root: Path) -> set[Path]:
    return {p.relative_to(root) for p in root.rglob("*") if p.is_file()}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("a", type=Path, help="first results directory")
    parser.add_argument("b", type=Path, help="second results directory")
    args = parser.parse_args(argv)
    for root in (args.a, args.b):
        if not root.is_dir():
            print(f"compare-results: error: {root} is not a directory", file=sys.stderr)
            return 2

    in_a, in_b = files(args.a), files(args.b)
    problems: list[str] = []
    for rel in sorted(in_a - in_b):
        if kind(rel) != "skip":
            problems.append(f"only in {args.a}: {rel}")
    for rel in sorted(in_b - in_a):
        if kind(rel) != "skip":
            problems.append(f"only in {args.b}: {rel}")

    identical: Counter[str] = Counter()
    present: Counter[str] = Counter()
    for rel in sorted(in_a & in_b):
        k = kind(rel)
        if k == "skip":
            continue
        if k == "figure":
            present[rel.suffix.lower()] += 1
            continue
        if digest(args.a / rel) == digest(args.b / rel):
            identical[k] += 1
        else:
            problems.append(f"differs: {rel}")

    print(f"compare-results: {args.a} vs {args.b}")
    print("  byte-identical: " + (", ".join(f"{n} {k}" for k, n in sorted(identical.items())) or "none"))
    print("  present in both (not byte-compared): " + (", ".join(f"{n} {k}" for k, n in sorted(present.items())) or "none"))
    for line in problems:
        print("  " + line)
    if not identical:
        problems.append("nothing was compared")
    print(f"compare-results: {'OK' if not problems else f'{len(problems)} difference(s)'}")
    return 0 if not problems else 1


if __name__ == "__main__":
    sys.exit(main())
