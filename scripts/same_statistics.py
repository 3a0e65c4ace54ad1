"""The statistics gate for an engine whose bits change (issue 35, item 3): same experiment, other bits.

``scripts/same-science.sh`` asks for byte equality; an engine that sums neighbours in another order, or
steps in float32, cannot give it. This script asks whether the *statistics* a reproduction rests on are the
same, on the paper's scale (500 runs), through the real ``swarmkit`` steps (subprocesses of
``python -m swarmkit``, so that each side's PYTHONPATH picks its own code):

    measure --side before|after --work DIR   simulate, build and benchmark one side (its env: its code)
    compare --work DIR                        the table of rows, each with its values, bound and verdict

``scripts/same-statistics.sh REV`` runs both sides (REV before, the working tree after) and the comparison.
The decision rules are plain functions (tested by tests/test_same_statistics.py on constructed inputs) and
are documented in docs/performance.md, "Same statistics: the gate for a new engine".
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import os
import subprocess
import sys
import time
from collections.abc import Sequence
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

CASES = ("A", "B1", "B2", "C")
#: The paper's S_des (Table 2; the same as swarmkit.report.claims.PAPER_DESIRED, repeated here so that
#: the gate does not depend on the report's code): both sides optimise for the same set.
PAPER_DESIRED = {
    "A": [1, 2, 3, 4, 5],
    "B1": list(range(1, 16)),
    "B2": list(range(1, 15)),
    "C": [12, 13, *range(15, 30)],
}
SE_FACTOR = 3.0  # row 1 and 3: |mean_a - mean_b| <= 3 SE of the difference
R_TOLERANCE = 0.02  # row 4: |r_a - r_b| on VS1
REGRET_TOLERANCE = 0.01  # row 2: cross-engine F_pr regret may exceed the null's by this much (1 % of F_pr)
CURVE_ALPHA = 0.01  # row 5: Welch's t of the reps' areas under the best-F_g curve must not reject at 1 %
ENVELOPE_WIDEN = 0.5  # row 5's picture: the other side's min-max over reps, widened by half its width


# ----------------------------------------------------------------------------------------------------------
# Decision rules (pure; tested on constructed inputs)


@dataclass
class Row:
    """One line of the gate's table: what was compared, both sides' values, the bound and the verdict."""

    case: str
    row: str
    before: str
    after: str
    statistic: str
    bound: str
    verdict: str  # PASS | FAIL


def mean_se(values: Sequence[float]) -> tuple[float, float]:
    """Mean and standard error of the mean (n - 1 in the variance); SE 0 for one value."""
    x = np.asarray(values, dtype=np.float64)
    if x.size == 0:
        raise ValueError("no values")
    se = float(x.std(ddof=1) / math.sqrt(x.size)) if x.size > 1 else 0.0
    return float(x.mean()), se


def means_agree(a: Sequence[float], b: Sequence[float], k: float = SE_FACTOR) -> tuple[bool, float, float]:
    """Rows 1 and 3: |mean_a - mean_b| <= k * sqrt(se_a^2 + se_b^2). Returns (ok, |diff|, bound).

    Unpaired on purpose: the lanes engine will draw other random streams, so runs of the same index are
    not paired on both sides. Identical values pass (0 <= 0)."""
    ma, sa = mean_se(a)
    mb, sb = mean_se(b)
    diff = abs(ma - mb)
    bound = k * math.sqrt(sa * sa + sb * sb)
    return diff <= bound, diff, bound


def regret(fpr_policy: float, fpr_optimum: float) -> float:
    """F_pr lost by using a policy instead of the model's own optimum, as a share of the optimum's F_pr."""
    if fpr_optimum <= 0:
        raise ValueError(f"F_pr of the optimum must be positive, got {fpr_optimum}")
    return max(0.0, 1.0 - fpr_policy / fpr_optimum)


def relative_shift(value: float, reference: float) -> float:
    """abs(value / reference - 1): how far one policy's F_pr moves when Model 2 comes from other data."""
    if reference <= 0:
        raise ValueError(f"reference F_pr must be positive, got {reference}")
    return abs(value / reference - 1.0)


def same_policy(
    cross: Sequence[float], null: Sequence[float], tol: float = REGRET_TOLERANCE
) -> tuple[bool, float, float]:
    """Row 2: the two engines' PR-based policies are "the same" when neither loses more F_pr under the
    other engine's Model 2 than a policy from the same engine with another dataset seed loses (the null
    spread: Model 2's sampling noise), plus ``tol``. Returns (ok, max cross regret, bound)."""
    worst = max(cross)
    bound = (max(null) if len(null) else 0.0) + tol
    return worst <= bound, worst, bound


def r_agree(r_a: float, r_b: float, tol: float = R_TOLERANCE) -> tuple[bool, float]:
    """Row 4: Model 1's mean per-run correlation on VS1 within ``tol``. Returns (ok, |diff|)."""
    d = abs(r_a - r_b)
    return d <= tol, d


def envelope_share(a: np.ndarray, b: np.ndarray, widen: float = ENVELOPE_WIDEN) -> float:
    """Row 5's picture (not its verdict): the share of generations at which each side's mean over reps lies
    within the other side's min-max over reps, widened by ``widen`` times that range on each side. ``a`` and
    ``b`` are (reps, generations). Not the verdict because with 3 reps it is noisy: for two samples of 3 of
    one normal law, one generation agrees with probability 0.76 only (a Monte Carlo of 200 000 pairs)."""
    a, b = _two_curves(a, b)

    def inside(mean: np.ndarray, other: np.ndarray) -> np.ndarray:
        lo, hi = other.min(axis=0), other.max(axis=0)
        w = widen * (hi - lo)
        return (mean >= lo - w) & (mean <= hi + w)

    return float((inside(a.mean(axis=0), b) & inside(b.mean(axis=0), a)).mean())


def curves_agree(a: np.ndarray, b: np.ndarray, alpha: float = CURVE_ALPHA) -> tuple[bool, float]:
    """Row 5: ``a`` and ``b`` are (reps, generations) best-F_g curves. Each rep's curve is summed up by its
    mean over the generations (the area under it: the level and the speed of the climb in one number,
    whose reps are independent); the sides agree unless Welch's t test of the two sets of areas rejects
    equal means at level ``alpha`` (two-sided). One test per case, not one per generation: the generations
    of one rep are strongly correlated, and a per-generation test of 3 against 3 reps corrected for the
    generations' number has next to no power. Returns (ok, p)."""
    from swarmkit.evaluate.stats import welch_t

    a, b = _two_curves(a, b)
    p = welch_t(a.mean(axis=1), b.mean(axis=1)).p
    return p >= alpha, p


def _two_curves(a: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    a = np.atleast_2d(np.asarray(a, dtype=np.float64))
    b = np.atleast_2d(np.asarray(b, dtype=np.float64))
    if a.shape[1] != b.shape[1]:
        raise ValueError(f"curves of {a.shape[1]} and {b.shape[1]} generations")
    return a, b


# ----------------------------------------------------------------------------------------------------------
# measure: one side's products, through the swarmkit CLI


def progress(msg: str) -> None:
    """A progress line on stderr, with the time."""
    print(f"same-statistics {time.strftime('%H:%M:%S')} {msg}", file=sys.stderr, flush=True)


def swarmkit(step: str, *positional: str | Path, log: Path, **options: object) -> None:
    """Run one swarmkit step of this side's code (PYTHONPATH from the environment); its output to ``log``.
    ``options`` become ``--key value`` (underscores as dashes; True: a bare flag). A failing step stops the
    gate with the step's command and the log's tail; each step's wall time goes to timings.csv beside."""
    cmd = [sys.executable, "-m", "swarmkit", step, *map(str, positional)]
    for key, value in options.items():
        cmd += [f"--{key.replace('_', '-')}"] + ([] if value is True else [str(value)])
    t0 = time.monotonic()
    with open(log, "a", encoding="utf-8") as f:
        f.write("$ " + " ".join(cmd) + "\n")
        f.flush()
        rc = subprocess.run(cmd, stdout=f, stderr=subprocess.STDOUT, check=False).returncode
    if rc != 0:
        tail = "".join(log.read_text(encoding="utf-8").splitlines(keepends=True)[-15:])
        raise SystemExit(f"same-statistics: step failed (exit {rc}): {' '.join(cmd)}\n{tail}")
    with open(log.parent / "timings.csv", "a", encoding="utf-8") as f:
        f.write(f"{step},{time.monotonic() - t0:.1f}\n")


def dataset(case: str, out: Path, name: str, runs: int, seed: int, threads: int, log: Path) -> Path:
    """A random-policy dataset with the workflow's training settings (square20, 1..case-max robots)."""
    if not (out / "runs.parquet").exists():
        swarmkit(
            "simulate",
            case,
            dataset=name,
            runs=runs,
            seed=seed,
            threads=threads,
            no_progress=True,
            out=out,
            log=log,
        )
    return out


def pr_policy(case: str, data: Path, stem: Path, seed: int, log: Path) -> Path:
    """Model 2 of a dataset, then the exact F_pr optimum for the paper's S_des (nothing pinned)."""
    desired = stem.parent / "desired_paper.json"
    if not desired.exists():
        desired.write_text(json.dumps({"case": case, "desired": PAPER_DESIRED[case]}), encoding="utf-8")
    model = stem.with_suffix(".model2.json")
    policy = stem.with_suffix(".policy.yaml")
    if not model.exists():
        swarmkit("model2", dataset=data, seed=seed, out=model, log=log)
    if not policy.exists():
        swarmkit(
            "optimize",
            model2=model,
            desired=desired,
            method="exact",
            seed=seed,
            no_progress=True,
            out=policy,
            log=log,
        )
    return policy


def measure_case(case: str, side: Path, a: argparse.Namespace) -> None:
    """Everything one side measures for one case; files already there are kept (a rerun resumes)."""
    d = side / case
    d.mkdir(parents=True, exist_ok=True)
    log = d / "steps.log"
    s, th, runs = a.seed, a.threads, a.runs
    progress(f"{side.name} {case}: training set ({runs} runs)")
    train = dataset(case, d / "train", "train", runs, s, th, log)
    pr_policy(case, train, d / "train", s, log)
    if side.name == "before":  # the null spread of row 2: the same engine, other dataset seeds
        for k in range(a.null):
            progress(f"{side.name} {case}: null dataset {k + 1}/{a.null}")
            nd = dataset(case, d / f"null{k}", f"train-null{k}", runs, s, th, log)
            pr_policy(case, nd, d / f"null{k}", s, log)
    for rep in range(a.reps):
        logbook = d / f"evolve{rep}.csv"
        if not logbook.exists():
            progress(f"{side.name} {case}: evolution rep {rep} ({a.generations} generations)")
            swarmkit(
                "evolve",
                case,
                generations=a.generations,
                seed=s,
                rep=rep,
                threads=th,
                no_progress=True,
                out_logbook=logbook,
                out_policy=d / f"evolve{rep}.yaml",
                log=log,
            )
    fixed = Path(a.fixed_from) / case if a.fixed_from else d
    evolved = dict(e.split("=", 1) for e in a.evolved).get(case) or fixed / "evolve0.yaml"
    for name, policy in (("pr", fixed / "train.policy.yaml"), ("evolved", Path(evolved))):
        out = d / f"bench_{name}.parquet"
        if not out.exists():
            progress(f"{side.name} {case}: benchmark of the fixed {name} policy ({runs} runs)")
            swarmkit(
                "benchmark",
                case,
                policy=policy,
                runs=runs,
                seed=s,
                threads=th,
                no_progress=True,
                out=out,
                log=log,
            )
    if a.model1:
        progress(f"{side.name} {case}: Model 1, S_des and VS1 r")
        vs1 = dataset(case, d / "vs1", "vs1", a.vs_runs, s, th, log)
        m1 = d / "model1" / "model1.pt"
        if not m1.exists():
            swarmkit("train-model1", train=train, validate=vs1, names="VS1", seed=s, out=m1, log=log)
        if not (d / "desired_model1.json").exists():
            swarmkit(
                "desired-states",
                model=m1,
                train=train,
                query="mixture",
                seed=s,
                out=d / "desired_model1.json",
                log=log,
            )
        if not (d / "model1_vs1.csv").exists():
            swarmkit("evaluate-model1", model=m1, data=vs1, out=d / "model1_vs1.csv", log=log)


# ----------------------------------------------------------------------------------------------------------
# compare: the table


def final_fitness(path: Path) -> np.ndarray:
    """F_g at T of every run of a benchmark table (its last time per run) or of a dataset's runs table."""
    import pandas as pd

    if path.is_dir():
        return pd.read_parquet(path / "runs.parquet")["fitness"].to_numpy(np.float64)
    t = pd.read_parquet(path)
    last = t.sort_values("time").groupby(["series", "run"], sort=True).tail(1)
    return last["fitness"].to_numpy(np.float64)


def fpr_of(policy: Path, model: Path, case: str) -> float:
    """F_pr of a policy file under a Model 2 file for the paper's S_des (the working tree's code)."""
    from swarmkit.model2.estimator import TransitionModel
    from swarmkit.optimize.pagerank import fpr
    from swarmkit.policy import read_policy

    return float(
        fpr(read_policy(policy, case).matrix, TransitionModel.load(model, case), PAPER_DESIRED[case])
    )


def fmt(x: float) -> str:
    return f"{x:.4g}"


def compare_case(case: str, before: Path, after: Path, model1: bool) -> list[Row]:
    """The rows of one case (row 4 only when both sides measured Model 1)."""
    b, a = before / case, after / case
    rows: list[Row] = []
    for label, fb, fa in (
        ("1 random-policy F_g(T), training set", b / "train", a / "train"),
        ("3 fixed PR-based policy, benchmark F_g(T)", b / "bench_pr.parquet", a / "bench_pr.parquet"),
        (
            "3 fixed evolved policy, benchmark F_g(T)",
            b / "bench_evolved.parquet",
            a / "bench_evolved.parquet",
        ),
    ):
        xb, xa = final_fitness(fb), final_fitness(fa)
        ok, diff, bound = means_agree(xb, xa)
        (mb, sb), (ma, sa) = mean_se(xb), mean_se(xa)
        rows.append(
            Row(
                case,
                label,
                f"{fmt(mb)} ± {fmt(sb)} (n {xb.size})",
                f"{fmt(ma)} ± {fmt(sa)} (n {xa.size})",
                f"abs Δ {fmt(diff)}",
                f"≤ 3 SE {fmt(bound)}",
                "PASS" if ok else "FAIL",
            )
        )
    # row 2: each engine's PR-based policy under the other's Model 2, against the same engine's null seeds
    pb, mb_, pa, ma_ = (
        b / "train.policy.yaml",
        b / "train.model2.json",
        a / "train.policy.yaml",
        a / "train.model2.json",
    )
    opt_b, opt_a = fpr_of(pb, mb_, case), fpr_of(pa, ma_, case)
    cross = [regret(fpr_of(pa, mb_, case), opt_b), regret(fpr_of(pb, ma_, case), opt_a)]
    null = []
    for nd in sorted(b.glob("null*.policy.yaml")):
        nm = nd.with_name(nd.name.replace(".policy.yaml", ".model2.json"))
        null += [regret(fpr_of(nd, mb_, case), opt_b), regret(fpr_of(pb, nm, case), fpr_of(nd, nm, case))]
    ok, worst, bound = same_policy(cross, null)
    dist = float(np.abs(_matrix(pb, case) - _matrix(pa, case)).mean())
    rows.append(
        Row(
            case,
            "2 PR-based policy from each side's Model 2",
            f"F_pr {fmt(opt_b)}",
            f"F_pr {fmt(opt_a)}",
            f"cross regret {fmt(worst)} (mean abs Δπ {fmt(dist)})",
            f"≤ null {fmt(bound - REGRET_TOLERANCE)} + {REGRET_TOLERANCE} ({len(null)} null)",
            "PASS" if ok else "FAIL",
        )
    )
    # row 2, the transition counts themselves: one fixed policy's F_pr under each side's Model 2
    null_shift = [
        relative_shift(fpr_of(pb, nd.with_name(nd.name.replace(".policy.yaml", ".model2.json")), case), opt_b)
        for nd in sorted(b.glob("null*.policy.yaml"))
    ]
    shift = relative_shift(fpr_of(pb, ma_, case), opt_b)
    ok, worst, bound = same_policy([shift], null_shift)
    rows.append(
        Row(
            case,
            "2 Model 2: F_pr of the before side's PR policy under each side's Model 2",
            f"F_pr {fmt(opt_b)}",
            f"F_pr {fmt(fpr_of(pb, ma_, case))}",
            f"relative shift {fmt(shift)}",
            f"≤ null {fmt(bound - REGRET_TOLERANCE)} + {REGRET_TOLERANCE} ({len(null_shift)} null)",
            "PASS" if ok else "FAIL",
        )
    )
    if model1 and (b / "model1_vs1.csv").exists() and (a / "model1_vs1.csv").exists():
        sb_, sa_ = _desired(b / "desired_model1.json"), _desired(a / "desired_model1.json")
        tie = "equal sets" if sb_ == sa_ else _near_tie(b / "desired_model1.json", a / "desired_model1.json")
        rows.append(
            Row(
                case,
                "4 S_des from each side's Model 1",
                str(sb_),
                str(sa_),
                tie,
                "equal",
                "PASS" if sb_ == sa_ else "FAIL",
            )
        )
        rb, ra = _mean_r(b / "model1_vs1.csv"), _mean_r(a / "model1_vs1.csv")
        ok, d = r_agree(rb, ra)
        rows.append(
            Row(
                case,
                "4 Model 1's VS1 r",
                fmt(rb),
                fmt(ra),
                f"abs Δ {fmt(d)}",
                f"≤ {R_TOLERANCE}",
                "PASS" if ok else "FAIL",
            )
        )
    cb, ca = _curves(b), _curves(a)
    ok, pval = curves_agree(cb, ca)
    rows.append(
        Row(
            case,
            f"5 evolutions' best F_g, {cb.shape[0]} reps × {cb.shape[1]} generations",
            f"area {fmt(cb.mean())}, final {fmt(cb[:, -1].mean())}",
            f"area {fmt(ca.mean())}, final {fmt(ca[:, -1].mean())}",
            f"Welch p {fmt(pval)} ({envelope_share(cb, ca):.0%} of generations in the other's spread)",
            f"p ≥ {CURVE_ALPHA}",
            "PASS" if ok else "FAIL",
        )
    )
    rows.sort(key=lambda r: r.row.split()[0])  # in the rows' numbering (stable within a number)
    return rows


def _matrix(policy: Path, case: str) -> np.ndarray:
    from swarmkit.policy import read_policy

    return read_policy(policy, case).matrix


def _desired(path: Path) -> list[int]:
    return sorted(json.loads(path.read_text(encoding="utf-8"))["desired"])


def _near_tie(before: Path, after: Path) -> str:
    """Where each side's S_des ranks among the other side's best sets (desired-states' ``top``) and how far
    below that side's best it scores: the reader's measure of a near-tie (the verdict stays "equal")."""
    docs = [json.loads(p.read_text(encoding="utf-8")) for p in (before, after)]
    out = []
    for name, mine, other in (("before's", docs[0], docs[1]), ("after's", docs[1], docs[0])):
        best = other["top"][0]["predicted_fitness"]
        rank = next(
            (k for k, t in enumerate(other["top"], 1) if sorted(t["states"]) == sorted(mine["desired"])), None
        )
        if rank is None:
            out.append(f"{name} not in the other's top {len(other['top'])}")
        else:
            gap = (best - other["top"][rank - 1]["predicted_fitness"]) / abs(best)
            out.append(f"{name} is the other's #{rank} ({gap:.2%} below)")
    return "differ: " + "; ".join(out)


def _mean_r(path: Path) -> float:
    import pandas as pd

    t = pd.read_csv(path)
    if "pearson" not in t.columns:
        raise SystemExit(f"same-statistics: {path} has no 'pearson' column (columns {list(t.columns)})")
    if "constant" in t.columns:  # runs of constant F_g have no correlation (evaluate-model1 leaves them out)
        t = t[~t["constant"].astype(bool)]
    return float(t["pearson"].mean())


def _curves(side_case: Path) -> np.ndarray:
    """(reps, generations) of the evolution logbooks' best F_g (column ``max``)."""
    import pandas as pd

    books = sorted(side_case.glob("evolve*.csv"))
    if not books:
        raise SystemExit(f"same-statistics: no evolution logbook in {side_case}")
    return np.array([pd.read_csv(p).sort_values("generation")["max"].to_numpy(np.float64) for p in books])


def write_table(rows: list[Row], work: Path) -> str:
    """The markdown table (returned), rows.csv and rows.json in ``work``, each written atomically."""
    cols = list(Row.__dataclass_fields__)
    md = ["| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    md += ["| " + " | ".join(str(getattr(r, c)) for c in cols) + " |" for r in rows]
    text = "\n".join(md) + "\n"
    for name, content in (("table.md", text), ("rows.json", json.dumps([asdict(r) for r in rows], indent=1))):
        tmp = work / (name + ".tmp")
        tmp.write_text(content, encoding="utf-8")
        os.replace(tmp, work / name)
    tmp = work / "rows.csv.tmp"
    with open(tmp, "w", newline="", encoding="utf-8") as f:
        w = csv.DictWriter(f, fieldnames=cols)
        w.writeheader()
        w.writerows(asdict(r) for r in rows)
    os.replace(tmp, work / "rows.csv")
    return text


# ----------------------------------------------------------------------------------------------------------


def parse_cases(text: str) -> list[str]:
    """``A,B1`` -> ['A', 'B1']; an unknown case is an error naming it."""
    cases = [c.strip() for c in text.split(",") if c.strip()]
    bad = [c for c in cases if c not in CASES]
    if bad or not cases:
        raise argparse.ArgumentTypeError(f"unknown case(s) {bad or text!r}: choose from {', '.join(CASES)}")
    return cases


def main(argv: Sequence[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = p.add_subparsers(dest="command", required=True)
    m = sub.add_parser("measure", help="one side's datasets, policies, evolutions and benchmarks")
    c = sub.add_parser("compare", help="the table of both sides' rows; exit 1 when a row fails")
    for q in (m, c):
        q.add_argument("--work", required=True, type=Path, help="work folder (before/ and after/ inside)")
        q.add_argument("--cases", type=parse_cases, default=list(CASES), help="comma-separated (A,B1,B2,C)")
        q.add_argument(
            "--model1",
            action=argparse.BooleanOptionalAction,
            default=True,
            help="row 4: Model 1, S_des and VS1 r (--no-model1 skips the gate's dearest row)",
        )
    m.add_argument("--side", required=True, choices=("before", "after"))
    m.add_argument("--runs", type=int, default=500, help="runs per dataset and benchmark (the paper's 500)")
    m.add_argument("--vs-runs", type=int, default=100, help="VS1 runs (the paper's 100)")
    m.add_argument(
        "--null", type=int, default=3, help="before side: datasets of other seeds for row 2's null"
    )
    m.add_argument("--reps", type=int, default=3, help="evolution repetitions per side")
    m.add_argument("--generations", type=int, default=20, help="generations per evolution (paper: A, C 100)")
    m.add_argument("--seed", type=int, default=2020, help="root seed of every step (the config's root_seed)")
    m.add_argument("--threads", type=int, default=1, help="simulation threads per step")
    m.add_argument("--fixed-from", help="after side: the before side's folder, whose policies it benchmarks")
    m.add_argument(
        "--evolved",
        action="append",
        default=[],
        metavar="CASE=FILE",
        help="the fixed evolved policy of a case (default: the before side's rep 0)",
    )
    a = p.parse_args(argv)
    if a.command == "measure":
        for e in a.evolved:
            case, _, path = e.partition("=")
            if case not in CASES or not Path(path).is_file():
                p.error(f"--evolved {e!r}: expected CASE=FILE with a known case and an existing policy file")
        side = a.work / a.side
        for case in a.cases:
            measure_case(case, side, a)
        return 0
    rows = [r for case in a.cases for r in compare_case(case, a.work / "before", a.work / "after", a.model1)]
    print(write_table(rows, a.work))
    bad = [r for r in rows if r.verdict != "PASS"]
    print(
        f"same-statistics: {'OK' if not bad else 'DIFFERENT'}: {len(rows) - len(bad)} of {len(rows)} rows "
        f"pass; table, rows.csv and rows.json in {a.work}"
    )
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
