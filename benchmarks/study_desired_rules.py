"""S_des over seeds under each rule: one network, the mean of K, the confidence rule, the tie rule.

Issue 33 item 3: S_des must be the same for at least 4 of 5 seeds on every task. A "seed" here is a group of
K Model 1 networks of the workflow's recipe (disjoint groups of members 1..G*K of one root seed, trained with
``swarmkit train-model1-members --members G*K+1 --seed ROOT``); for each rule and K this prints the S_des of
every group and how many groups agree with the modal set, so the table of docs/optimisation.md § 4c can be
rerun:

    swarmkit train-model1-members --train results/C/data/train --members 26 --seed 2020 --out-dir W/C
    python benchmarks/study_desired_rules.py --train results/C/data/train --members-dir W/C --seed 2020

(``--case-module FILE`` for a case of the task suite, as ``swarmkit --case-module``). The training data
stay fixed; only the networks' seeds change. The GA's seed (C has more than 20 observed states) is the
workflow's, ``step_seed(root, case, 'desired')``, the same for every group.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from collections import Counter
from pathlib import Path

RULES = ("mean", "confidence", "tie")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--train", type=Path, required=True, help="training dataset folder")
    ap.add_argument("--members-dir", type=Path, required=True, help="folder of member<k>.pt (k = 1..)")
    ap.add_argument("--seed", type=int, required=True, help="root seed (the GA's seed is drawn from it)")
    ap.add_argument("--case-module", action="append", default=[], help="a case module (.py or dotted)")
    ap.add_argument("--groups", type=int, default=5, help="seeds (disjoint groups of networks) per K")
    ap.add_argument("--sizes", type=int, nargs="+", default=[1, 3, 5], help="networks per group, K")
    ap.add_argument("--levels", type=float, nargs="+", default=[0.9, 0.99], help="confidence levels")
    ap.add_argument("--json-out", type=Path, default=None, help="every group's sets and ties as JSON")
    args = ap.parse_args()
    if args.case_module:
        os.environ["SWARMKIT_CASE_MODULES"] = os.pathsep.join(args.case_module)

    from swarmkit.data.runs import load_runs
    from swarmkit.desired.ensemble import desired_states_ensemble
    from swarmkit.desired.search import mean_distribution, observed_states
    from swarmkit.errors import SwarmkitError
    from swarmkit.model1.estimator import MicroMacroModel
    from swarmkit.seeding import int_seed, step_seed

    runs = load_runs(args.train)
    need = args.groups * max(args.sizes)
    paths = [args.members_dir / f"member{k}.pt" for k in range(1, need + 1)]
    missing = [str(p) for p in paths if not p.is_file()]
    if missing:
        sys.exit(f"{len(missing)} networks missing, e.g. {missing[0]} (train --members {need + 1})")
    models = [MicroMacroModel.load(p, case=runs.case) for p in paths]
    obs = observed_states(runs, models[0].n_states)
    ref = mean_distribution(runs)
    seed = int_seed(step_seed(args.seed, runs.case, "desired"))
    rows, dump = [], []
    for k in args.sizes:
        groups = [models[i * k : (i + 1) * k] for i in range(args.groups)]
        rules: list[tuple[str, dict]] = [("mean", {"resolve": "mean", "level": 0.99})]
        if k > 1:
            rules += [(f"confidence {lv}", {"resolve": "confidence", "level": lv}) for lv in args.levels]
            rules += [(f"tie {lv}", {"resolve": "tie", "level": lv}) for lv in args.levels]
        for name, kw in rules:
            sets, ties, t0 = [], [], time.process_time()
            for g in groups:
                try:
                    r = desired_states_ensemble(g, obs, reference=ref, seed=seed, top=32, **kw)
                except SwarmkitError as err:  # a rule that cannot answer for this group: say so
                    sets.append(("error",))
                    ties.append({"error": str(err)})
                    continue
                sets.append(tuple(r.desired))
                ties.append(r.tie)
            cpu = time.process_time() - t0
            answered = [s for s in sets if s != ("error",)] or sets
            modal, n = Counter(answered).most_common(1)[0]
            n = n if answered is not sets or modal != ("error",) else 0
            rows.append((k, name, n, modal, sets, cpu))
            dump.append({"K": k, "rule": name, "sets": [list(s) for s in sets], "ties": ties, "cpu_s": cpu})
    print(f"case {runs.case}: {args.groups} seeds (disjoint groups of K networks), mixture query")
    print("| K | rule | seeds agreeing | modal S_des | the other sets | search CPU s (all seeds) |")
    print("|---|---|---|---|---|---|")
    for k, name, n, modal, sets, cpu in rows:
        others = sorted({s for s in sets if s != modal})
        print(
            f"| {k} | {name} | {n} of {len(sets)} | {_fmt(modal)} | "
            f"{', '.join(_fmt(s) for s in others) or '—'} | {cpu:.1f} |"
        )
    if args.json_out:
        args.json_out.write_text(json.dumps({"case": runs.case, "rows": dump}, indent=1) + "\n")


def _fmt(states: tuple) -> str:
    """{1..5} style: runs of consecutive states as a–b."""
    if states == ("error",):
        return "(error)"
    out, run = [], []
    for s in states:
        if run and s == run[-1] + 1:
            run.append(s)
        else:
            if run:
                out.append(str(run[0]) if len(run) == 1 else f"{run[0]}–{run[-1]}")
            run = [s]
    if run:
        out.append(str(run[0]) if len(run) == 1 else f"{run[0]}–{run[-1]}")
    return "{" + ",".join(out) + "}"


if __name__ == "__main__":
    main()
