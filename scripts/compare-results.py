#!/usr/bin/env python3
"""Compare two results/ trees of the same configuration, e.g. a local run and a SLURM run.

    python scripts/compare-results.py results-a results-b

Every file must exist in both trees. Files that must be deterministic (datasets, models, policies,
reports, tables) must be byte-identical. Two kinds record measured wall-clock times next to deterministic
content, and are compared without those times: the evolution logbooks (CSV with a `wall_s` column: every
other column must match exactly) and the evolution checkpoints (.ckpt zip archives: every member must be
byte-identical except state.json, which must match once its `wall_s` and `seconds` entries are dropped).
The reproduction reports (reproduction*.md) are compared without their `- command: ...` header line, which
records how each run was started (`snakemake -j2 ...` locally, `--workflow-profile profiles/slurm` on SLURM).
Figures (PNG/PDF/GIF/SVG) only have to exist in both: they carry metadata such as creation dates. Logs
(the rules' *.log files, the jobs' *.progress.json progress records beside them, the run's record
logs/run.json, SLURM's logs) and
Snakemake's markers are not compared. Prints what was compared
per kind and every difference; exit status 0 when the trees agree, 1 when they do not, 2 on a usage error.
"""

from __future__ import annotations

import argparse
import csv
import hashlib
import io
import json
import sys
import zipfile
from collections import Counter
from pathlib import Path

FIGURES = {".png", ".pdf", ".gif", ".svg"}
SKIPPED_NAMES = {".snakemake_timestamp"}
SKIPPED_DIRS = {"slurm-logs", ".snakemake"}
TIMING_KEYS = {"wall_s", "seconds"}  # measured wall-clock times (CSV columns, JSON keys)
COMMAND_LINE = b"- command: "  # the reproduction report's header line naming the command that ran


def kind(path: Path) -> str | None:
    """'figure', 'skip' or the file's suffix (a kind that is byte-compared)."""
    skipped = path.name in SKIPPED_NAMES or path.suffix == ".log" or path.name.endswith(".progress.json")
    skipped = skipped or path.parts[-2:] == ("logs", "run.json")  # the run's own record: its time, -j, config
    if skipped or SKIPPED_DIRS & set(path.parts):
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


def without_timing_csv(data: bytes) -> list[list[str]] | None:
    """The CSV's rows without its timing columns; None when it has none (then compare bytes)."""
    rows = list(csv.reader(io.StringIO(data.decode())))
    if not rows or not TIMING_KEYS & set(rows[0]):
        return None
    keep = [i for i, name in enumerate(rows[0]) if name not in TIMING_KEYS]
    return [[row[i] for i in keep if i < len(row)] for row in rows]


def without_timing_json(obj):
    if isinstance(obj, dict):
        return {k: without_timing_json(v) for k, v in obj.items() if k not in TIMING_KEYS}
    if isinstance(obj, list):
        return [without_timing_json(v) for v in obj]
    return obj


def canonical_json(data: bytes) -> str:
    # json.dumps writes NaN as NaN, so equal NaNs compare equal here (NaN != NaN as floats)
    return json.dumps(without_timing_json(json.loads(data)), sort_keys=True)


def same(a: Path, b: Path) -> tuple[bool, bool]:
    """(equal, equal only once measured times are dropped)."""
    if digest(a) == digest(b):
        return True, False
    if a.name.startswith("reproduction") and a.suffix.lower() == ".md":
        la, lb = (
            [line for line in p.read_bytes().splitlines() if not line.startswith(COMMAND_LINE)]
            for p in (a, b)
        )
        return la == lb, True
    if a.suffix.lower() == ".csv":
        ra, rb = without_timing_csv(a.read_bytes()), without_timing_csv(b.read_bytes())
        if ra is None:
            return False, False
        return ra == rb, True
    if zipfile.is_zipfile(a) and zipfile.is_zipfile(b):
        with zipfile.ZipFile(a) as za, zipfile.ZipFile(b) as zb:
            if za.namelist() != zb.namelist():
                return False, True
            for name in za.namelist():
                da, db = za.read(name), zb.read(name)
                if da == db:
                    continue
                if not name.endswith(".json") or canonical_json(da) != canonical_json(db):
                    return False, True
        return True, True
    return False, False


def files(root: Path) -> set[Path]:
    return {p.relative_to(root) for p in root.rglob("*") if p.is_file()}


def summary(counts: Counter[str]) -> str:
    return ", ".join(f"{n} {k}" for k, n in sorted(counts.items())) or "none"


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
    untimed: Counter[str] = Counter()
    present: Counter[str] = Counter()
    for rel in sorted(in_a & in_b):
        k = kind(rel)
        if k == "skip":
            continue
        if k == "figure":
            present[rel.suffix.lower()] += 1
            continue
        equal, without_times = same(args.a / rel, args.b / rel)
        if not equal:
            problems.append(f"differs: {rel}" + (" (not only its measured times)" if without_times else ""))
        elif without_times:
            untimed[k] += 1
        else:
            identical[k] += 1

    print(f"compare-results: {args.a} vs {args.b}")
    print("  byte-identical: " + summary(identical))
    print("  identical but for measured wall-clock times (reports: the command): " + summary(untimed))
    print("  present in both (not byte-compared): " + summary(present))
    for line in problems:
        print("  " + line)
    if not identical:
        problems.append("nothing was compared")
    print(f"compare-results: {'OK' if not problems else f'{len(problems)} difference(s)'}")
    return 0 if not problems else 1


if __name__ == "__main__":
    sys.exit(main())
