"""How often 5 seeds of K networks agree on S_des, over many ways of drawing the 5 seeds from N networks.

``study_desired_rules.py`` draws its 5 seeds once (members 1-5, 6-10, ...); one draw of 5 can meet or miss
"the same S_des for at least 4 of 5 seeds" by luck. This one splits the same N = 25 networks into 5 disjoint
groups of 5 in ``--partitions`` ways (the first: members 1-5, 6-10, ...; the others random permutations,
numpy seed 0) and says, per rule, in how many partitions at least 4 of the 5 groups agree, the mean number
agreeing, and the modal set. Rules (docs/optimisation.md § 4c): ``mean`` (the default); ``tie<L>-conf``
(``desired.resolve: tie`` at level L); ``tie<L>-zmean`` (the same near-tie, its differing states kept when
their mean scale-normalised effect over the members is positive: a variant measured, not in the package).

    python benchmarks/study_desired_partitions.py --train results/C/data/train --members-dir W/C --seed 2020

with W/C from ``swarmkit train-model1-members --members 26 --out-dir W/C`` (``--case-module FILE`` for a case
of the task suite). C: about 1 CPU-minute for 10 partitions.
"""

from __future__ import annotations

import argparse
import os
import sys
from collections import Counter
from pathlib import Path

import numpy as np

K, SEEDS = 5, 5


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--train", type=Path, required=True, help="training dataset folder")
    ap.add_argument("--members-dir", type=Path, required=True, help="folder of member1.pt .. member25.pt")
    ap.add_argument("--seed", type=int, required=True, help="root seed (the GA's seed is drawn from it)")
    ap.add_argument("--case-module", action="append", default=[], help="a case module (.py or dotted)")
    ap.add_argument("--partitions", type=int, default=20, help="ways of splitting the networks")
    args = ap.parse_args()
    if args.case_module:
        os.environ["SWARMKIT_CASE_MODULES"] = os.pathsep.join(args.case_module)

    from swarmkit.data.runs import load_runs
    from swarmkit.desired.ensemble import (
        EnsembleMean,
        confident_states,
        member_scores,
        near_ties,
        state_effects,
    )
    from swarmkit.desired.search import desired_states, mean_distribution, observed_states
    from swarmkit.model1.estimator import MicroMacroModel
    from swarmkit.seeding import int_seed, step_seed

    runs = load_runs(args.train)
    paths = [args.members_dir / f"member{k}.pt" for k in range(1, K * SEEDS + 1)]
    if not all(p.is_file() for p in paths):
        sys.exit(f"{args.members_dir}: needs member1.pt .. member{K * SEEDS}.pt")
    models = [MicroMacroModel.load(p, case=runs.case) for p in paths]
    obs = observed_states(runs, models[0].n_states)
    ref = mean_distribution(runs)
    ga_seed = int_seed(step_seed(args.seed, runs.case, "desired"))
    effects = np.stack([state_effects(m, obs, ref) for m in models])
    cache: dict[tuple[int, ...], dict[str, tuple[int, ...]]] = {}

    def answers(idx: np.ndarray) -> dict[str, tuple[int, ...]]:
        key = tuple(sorted(int(i) for i in idx))
        if key in cache:
            return cache[key]
        group = [models[i] for i in key]
        best = desired_states(EnsembleMean(group), obs, seed=ga_seed, top=32, query="mixture", reference=ref)
        sets = [s for s, _ in best.top]
        scores = member_scores(group, sets, obs, ref)
        e = effects[list(key)]
        scale = e.std(axis=1, keepdims=True)
        z = np.divide(e, scale, out=np.zeros_like(e), where=scale > 0)
        zmean = dict(zip(obs.tolist(), z.mean(axis=0), strict=True))
        out = {"mean": best.desired}
        for level in (0.9, 0.99):
            tied = near_ties(scores, level)[0]
            tied_sets = [set(s) for s, on in zip(sets, tied, strict=True) if on]
            common = set.intersection(*tied_sets)
            differing = set.union(*tied_sets) - common
            keep = confident_states(e, level, abstain_flat=True)[0]
            confident = set(obs[keep].tolist())
            out[f"tie{level}-conf"] = tuple(sorted(common | (confident & differing))) or best.desired
            zpos = {s for s in differing if zmean[s] > 0}
            out[f"tie{level}-zmean"] = tuple(sorted(common | zpos)) or best.desired
        cache[key] = out
        return out

    rng = np.random.default_rng(0)
    found: dict[str, list[tuple[int, tuple[int, ...]]]] = {}
    for p in range(args.partitions):
        order = rng.permutation(K * SEEDS) if p else np.arange(K * SEEDS)
        groups = [answers(order[g * K : (g + 1) * K]) for g in range(SEEDS)]
        for rule in groups[0]:
            modal, n = Counter(g[rule] for g in groups).most_common(1)[0]
            found.setdefault(rule, []).append((n, modal))
    print(f"case {runs.case}: {args.partitions} partitions of {K * SEEDS} networks into {SEEDS} seeds of {K}")
    print("| rule | partitions with >= 4 of 5 agreeing | mean agreeing | modal S_des |")
    print("|---|---|---|---|")
    for rule, rows in found.items():
        counts = [n for n, _ in rows]
        modal = Counter(m for _, m in rows).most_common(1)[0][0]
        print(
            f"| {rule} | {sum(n >= 4 for n in counts)} of {len(counts)} | {np.mean(counts):.2f} | "
            f"{list(modal)} |"
        )


if __name__ == "__main__":
    main()
