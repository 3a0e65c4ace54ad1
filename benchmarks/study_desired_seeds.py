"""Case C's S_des over root seeds: does the confidence rule give the same set whatever Model 1's seeds?

Issue 8's requirement (docs/optimisation.md §4): no state with Δfood < −1 in C's S_des (states 0-11), and the
same S_des for at least 4 of 5 training seeds. For each root seed R this runs the workflow's own commands on
one training dataset (the data stay fixed; only the networks' seeds change):

    swarmkit train-model1 --seed R --validate VS1     (member 0, the workflow's Model 1 for root seed R)
    swarmkit train-model1-members --seed R --members K --validate VS1
    swarmkit desired-states --members ... --confidence L --query mixture
    swarmkit desired-states (one network, the rule off) for comparison

and prints one row per seed: S_des with and without the rule, its big-loss states, Model 1's VS1 correlation
(the paper: "the correlation is lower for case study C") and the members' mean. Run from the repository root
after ``snakemake -j2 standalone`` made ``results/C/data``:

    python benchmarks/study_desired_seeds.py --seeds 2020 2021 2022 2023 2024

A seed whose files exist in ``--work`` is not trained again. Paper scale, C: about 12 CPU-minutes per seed.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
from collections import Counter
from pathlib import Path

BIG_LOSS_MAX = 11  # C's states 0..11 cover Δfood < -1 (state s: [-5 + s/3, -5 + (s+1)/3))


def sh(*argv: str) -> None:
    subprocess.run([sys.executable, "-m", "swarmkit", *argv], check=True, stdout=subprocess.DEVNULL)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--case", default="C")
    ap.add_argument("--seeds", type=int, nargs="+", default=[2020, 2021, 2022, 2023, 2024])
    ap.add_argument("--members", type=int, default=15)
    ap.add_argument("--confidence", type=float, default=0.99)
    ap.add_argument("--results", type=Path, default=Path("results"))
    ap.add_argument("--work", type=Path, default=Path("results/studies/desired_seeds"))
    ap.add_argument("--threads", type=int, default=1)
    args = ap.parse_args()
    data = args.results / args.case / "data"
    train, vs1 = str(data / "train"), str(data / "vs1")
    rows = []
    for seed in args.seeds:
        out = args.work / args.case / str(seed)
        model = out / "model1.pt"
        if not model.exists():
            sh("train-model1", "--train", train, "--validate", vs1, "--names", "VS1", "--seed", str(seed),
               "--threads", str(args.threads), "--out", str(model))  # fmt: skip
        members = [out / "members" / f"member{k}.pt" for k in range(1, args.members)]
        if not all(p.exists() for p in members):
            sh("train-model1-members", "--train", train, "--validate", vs1,
               "--members", str(args.members), "--seed", str(seed), "--threads", str(args.threads),
               "--out-dir", str(out / "members"))  # fmt: skip
        base = ["desired-states", "--model", str(model), "--train", train, "--query", "mixture",
                "--seed", str(seed)]  # fmt: skip
        sh(*base, "--out", str(out / "desired_one.json"))
        sh(*base, "--members", *map(str, members), "--confidence", str(args.confidence),
           "--out", str(out / "desired.json"))  # fmt: skip
        ens = json.loads((out / "desired.json").read_text())
        one = json.loads((out / "desired_one.json").read_text())
        r0 = json.loads(model.with_suffix(".json").read_text())["metrics"]["VS1"]["mean"]
        r_members = [
            json.loads(p.with_suffix(".json").read_text())["metrics"]["VS1"]["mean"] for p in members
        ]
        rows.append((seed, tuple(ens["desired"]), tuple(one["desired"]), r0, r_members))
    print(f"case {args.case}: {args.members} networks, one-sided level {args.confidence}, mixture query")
    print(
        "| root seed | S_des (rule) | big-loss | S_des (one network) | big-loss | VS1 r Model 1 "
        "| VS1 r members |"
    )
    print("|---|---|---|---|---|---|---|")
    for seed, ens, one, r0, rm in rows:
        bl_e = [s for s in ens if s <= BIG_LOSS_MAX]
        bl_o = [s for s in one if s <= BIG_LOSS_MAX]
        print(
            f"| {seed} | {list(ens)} | {bl_e or 'none'} | {list(one)} | {bl_o or 'none'} | {r0:.3f} | "
            f"{sum(rm) / len(rm):.3f} ({min(rm):.3f}-{max(rm):.3f}) |"
        )
    modal, n = Counter(r[1] for r in rows).most_common(1)[0]
    clean = sum(not any(s <= BIG_LOSS_MAX for s in r[1]) for r in rows)
    print(
        f"modal S_des {list(modal)} for {n} of {len(rows)} seeds; "
        f"{clean} of {len(rows)} without a big-loss state"
    )
    need = -(-4 * len(rows) // 5)
    print(f"requirement (same set for >= {need} of {len(rows)}, no big-loss state): "
          f"{'met' if n >= need and clean == len(rows) else 'NOT met'}")  # fmt: skip


if __name__ == "__main__":
    main()
