#!/usr/bin/env python3
"""Record the ranges the tiny run's key numbers are checked against (tests/data/tiny_ranges.json).

    python scripts/record-tiny-ranges.py [--runs 400] [--out tests/data/tiny_ranges.json]

The tiny configuration (config/test.yaml) runs every step on a handful of runs, so its numbers are a few
draws from distributions that do not depend on how many runs are drawn: the random-policy benchmark's
F_g at T, and the random-policy training runs' F_g at T. This script draws the same distributions at paper
scale: it takes the tiny run's own `swarmkit benchmark ... --policy random` and `swarmkit simulate ...
--dataset train` commands from Snakemake's dry run (so every setting comes from the config, declared once),
and reruns each with `--runs` draws (random policies for the benchmark) and another root seed. For each
case it records the mean, standard deviation and n; tests/test_workflow.py's end-to-end test then asserts
that the tiny run's means lie within 4 standard errors of these. A change of the engine, a controller or a
fitness that moves these distributions fails the test; a change that only reshuffles the draws does not.

Rerun it when such a change is meant (it takes about a minute on 2 cores) and commit the file with the
reason.
"""

from __future__ import annotations

import argparse
import json
import os
import shlex
import subprocess
import sys
import tempfile
from datetime import date
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SEED = 1007  # not the tiny run's root seed (7): independent draws
DEFAULT_OUT = ROOT / "tests" / "data" / "tiny_ranges.json"


def dry_run_commands() -> list[list[str]]:
    """The tiny run's shell commands, from `snakemake -n -p` in a scratch directory."""
    with tempfile.TemporaryDirectory() as scratch:
        out = subprocess.run(
            [os.environ.get("SNAKEMAKE", "snakemake"), "-s", str(ROOT / "Snakefile"), "--directory", scratch,
             "-n", "-p", "reproduce-paper", "--configfile", str(ROOT / "config" / "test.yaml")],
            capture_output=True, text=True, check=True, timeout=600,
        )  # fmt: skip
    return [shlex.split(line.split("Shell command: ", 1)[1].split(" 2>")[0])
            for line in out.stdout.splitlines() if line.startswith("Shell command: swarmkit ")]  # fmt: skip


def with_option(cmd: list[str], name: str, value: str | None) -> list[str]:
    """``cmd`` with option ``name`` set to ``value`` (None: removed)."""
    out, i = [], 0
    while i < len(cmd):
        if cmd[i] == name:
            i += 2
            continue
        out.append(cmd[i])
        i += 1
    return out + ([name, value] if value is not None else [])


def stats(values: list[float]) -> dict:
    import numpy as np

    a = np.asarray(values, float)
    return {"mean": float(a.mean()), "sd": float(a.std(ddof=1)), "n": int(a.size)}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--runs", type=int, default=400, help="draws per distribution (default 400)")
    ap.add_argument("--out", type=Path, default=DEFAULT_OUT)
    args = ap.parse_args()
    from swarmkit.data import read_dataset
    from swarmkit.evaluate.benchmark import read_benchmark

    commands = dry_run_commands()
    ranges: dict[str, dict] = {}
    with tempfile.TemporaryDirectory() as scratch:
        for cmd in commands:
            step, case = cmd[1], cmd[2]
            if step == "benchmark" and "random" == cmd[cmd.index("--policy") + 1] and "--engine" not in cmd:
                key = "benchmark_random"
                cmd = with_option(cmd, "--random-policies", str(args.runs))
            elif step == "simulate" and cmd[cmd.index("--dataset") + 1] == "train":
                key = "train_random"
                if "--shard" in cmd and not cmd[cmd.index("--shard") + 1].startswith("0/"):
                    continue  # one command per dataset: the first shard's, unsharded below
                cmd = with_option(with_option(cmd, "--shard", None), "--runs", str(args.runs))
            else:
                continue
            out = Path(scratch) / f"{case}-{key}"
            for name, value in (("--seed", str(SEED)), ("--out", str(out)), ("--threads", "2")):
                cmd = with_option(cmd, name, value)
            print("+", shlex.join(cmd), file=sys.stderr)
            subprocess.run(cmd, check=True, timeout=1800)
            if key == "benchmark_random":
                table = read_benchmark(out)
                final = table[table["time"] == table["time"].max()]["fitness"].tolist()
            else:
                final = read_dataset(out).runs["fitness"].tolist()
            tiny_cmd = shlex.join(with_option(with_option(cmd, "--out", None), "--threads", None))
            ranges.setdefault(case, {})[key] = {**stats(final), "command": tiny_cmd}
    doc = {
        "what": "F_g at T of the tiny configuration's random-policy runs, drawn at paper scale "
        "(scripts/record-tiny-ranges.py)",
        "recorded": date.today().isoformat(),
        "commit": subprocess.run(
            ["git", "-C", str(ROOT), "rev-parse", "--short", "HEAD"],
            capture_output=True,
            text=True,
            timeout=60,
        ).stdout.strip(),
        "cases": ranges,
    }
    args.out.parent.mkdir(parents=True, exist_ok=True)
    tmp = args.out.with_suffix(".tmp")
    tmp.write_text(json.dumps(doc, indent=1, sort_keys=True) + "\n")
    tmp.replace(args.out)
    for case, keys in sorted(ranges.items()):
        for key, s in sorted(keys.items()):
            print(f"{case} {key}: {s['mean']:.4g} ± {s['sd']:.3g} (n = {s['n']})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
