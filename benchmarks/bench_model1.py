"""Benchmarks of Model 1 (swarmkit.model1.estimator) and the desired-state search (swarmkit.desired.search).

M1 Training at paper scale: 500 training runs x 400 samples (T = 200 s logged at 2 Hz), 16 states and 30
   hidden units (B1's shape, Table 1), the default batch size and passes, with the learning curve recorded
   every 10 runs on three validation sets of 100 runs each (the cost of Fig. 4 included). Target <= 120 s on
   the 2 cores. The validation curve's share is measured separately (the same forward passes and
   correlations over the 51 recorded points, timed on their own).
M2 Exhaustive S_des for N = 16: all 65,535 non-empty sets through the trained network, as fractions.
   Target <= 2 s.

The timing does not depend on the values in the data, so by default it runs on synthetic runs drawn here:
per run a random swarm size and a drifting random distribution over the states, F_g a nonlinear function
of it plus noise. ``--data ROOT`` uses real datasets instead (``ROOT/train``, ``ROOT/vs1..vs3``, e.g. from
``swarmkit simulate``), and ``--study`` then also trains the original recipe (batch size 1, one pass in time
order, raw F_g, tied hidden layers) and a few alternatives on them and prints their correlations.

Run: ``python benchmarks/bench_model1.py`` (``--threads``, ``--data ROOT``, ``--study``, ``--quick``).
"""

from __future__ import annotations

import argparse
import time

import numpy as np

TARGET_TRAIN_S = 120.0
TARGET_SDES_S = 2.0


def synthetic_runs(n_runs: int, n_states: int, n_samples: int, seed: int, name: str):
    """Runs shaped like the training data: P_s from 1..30 robots, F_g rising with occupied non-zero states."""
    from swarmkit.data.runs import RunSet

    rng = np.random.default_rng(seed)
    runs = []
    t = np.linspace(0.0, 1.0, n_samples)[:, None]
    for r in range(n_runs):
        n = int(rng.integers(1, 31))
        logits = rng.normal(0, 1.5, n_states) + rng.normal(0, 2.0, n_states) * t
        logits[:, 0] += 2.0  # most robots alone most of the time, as in the aggregation data
        p = np.exp(logits - logits.max(axis=1, keepdims=True))
        p /= p.sum(axis=1, keepdims=True)
        counts = rng.multinomial(n, p)
        frac = counts / n
        f = (
            1.0
            + 3.0 * (1.0 - frac[:, 0]) ** 2
            + 0.5 * frac[:, 1:4].sum(axis=1)
            + rng.normal(0, 0.05, n_samples)
        )
        runs.append((r, 0.5 * np.arange(1, n_samples + 1), frac, f))
    return RunSet.of(runs, name=name)


def load_sets(args):
    from swarmkit.data.runs import load_runs

    if args.data:
        train = load_runs(f"{args.data}/train", name="train")
        vsets = {f"VS{k}": load_runs(f"{args.data}/vs{k}", name=f"VS{k}") for k in (1, 2, 3)}
        return train, vsets, train.case
    n_train, n_val = (50, 10) if args.quick else (500, 100)
    train = synthetic_runs(n_train, 16, 400, 1, "train")
    vsets = {f"VS{k}": synthetic_runs(n_val, 16, 400, 10 + k, f"VS{k}") for k in (1, 2, 3)}
    return train, vsets, None


def _table1(case: str) -> dict[str, float]:
    """Model 1's width and learning rate of ``case`` (paper Table 1: the case module's)."""
    from swarmkit.cases import get_case

    c = get_case(case)
    return {"hidden": c.model1_hidden, "lr": c.model1_lr}


def bench_train(train, vsets, case, threads: int):
    from swarmkit.model1.estimator import MicroMacroModel

    if case is None:  # synthetic 16-state runs: B1's network width and rate (paper Table 1)
        model = MicroMacroModel(train.n_states, **_table1("B1"), threads=threads)
    else:
        model = MicroMacroModel.for_case(case, threads=threads)
    t0, c0 = time.perf_counter(), time.process_time()
    model.fit(train, vsets, record_every=10)
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    t0 = time.perf_counter()
    for vs in vsets.values():
        model.curve_on(vs)
    curve_s = time.perf_counter() - t0
    scale = 500 * 400 / train.n_samples
    label = f"{train.n_runs} runs x {train.n_samples // train.n_runs} samples"
    print(
        f"M1 Model 1 training ({label}, N={train.n_states}, hidden {model.hidden}, batch {model.batch_size}, "
        f"{model.epochs} passes, {model.n_steps_} Adam steps) + validation curve (3 sets x "
        f"{next(iter(vsets.values())).n_runs} runs, every 10 runs): {wall:.1f} s "
        f"(target <= {TARGET_TRAIN_S:.0f} s for 500 x 400, ratio {wall * scale / TARGET_TRAIN_S:.2f}"
        + (f" after scaling by {scale:.0f}" if scale != 1 else "")
        + f"); process CPU {cpu:.1f} s; of which validation curve ~{curve_s:.1f} s; "
        f"{wall / model.n_steps_ * 1e6:.0f} us per step incl. curve"
    )
    print("   final correlations: " + ", ".join(f"{k} {v['mean']:.3f}" for k, v in model.metrics_.items()))
    return model


def bench_sdes(model, threads: int):
    import torch

    from swarmkit.desired.search import desired_states
    from swarmkit.model1.estimator import MicroMacroModel

    note = ""
    if model.n_states != 16:  # e.g. case A data: time S_des on a 16-state network of the same width
        note = ", on an untrained 16-state network: the timing only"
        with torch.random.fork_rng(devices=[]):
            model = MicroMacroModel(16, hidden=model.hidden, lr=model.lr, threads=threads)
            model.net_ = model._build()
            model.target_mean_, model.target_std_ = 0.0, 1.0
    desired_states(model, np.arange(4), method="exhaustive")  # warm-up
    best = float("inf")
    for _ in range(3):
        t0 = time.perf_counter()
        res = desired_states(model, np.arange(16), method="exhaustive")
        best = min(best, time.perf_counter() - t0)
    print(
        f"M2 exhaustive S_des, N = 16 ({res.n_evaluated} sets, fractions{note}): {best:.3f} s "
        f"(target <= {TARGET_SDES_S:.0f} s, ratio {best / TARGET_SDES_S:.2f}); S_des = {list(res.desired)}"
    )


RECIPES = {
    "original: batch 1, 1 pass in time order, raw F_g, tied hidden": dict(
        batch_size=1, epochs=1, shuffle=False, target_scaling="none", tied_hidden=True
    ),
    "batch 1, 1 pass in time order, raw F_g, untied": dict(
        batch_size=1, epochs=1, shuffle=False, target_scaling="none"
    ),
    "batch 32, 1 pass shuffled, standardised F_g": dict(batch_size=32, epochs=1),
    "batch 32, 10 passes shuffled, raw F_g": dict(batch_size=32, epochs=10, target_scaling="none"),
    "batch 32, 10 passes shuffled, standardised F_g (default)": dict(batch_size=32, epochs=10),
}


def study(train, vsets, case, threads: int) -> None:
    from swarmkit.model1.estimator import MicroMacroModel

    for name, params in RECIPES.items():
        if case is None:  # synthetic 16-state runs: B1's network width and rate (paper Table 1)
            model = MicroMacroModel(train.n_states, **_table1("B1"), threads=threads, **params)
        else:
            model = MicroMacroModel.for_case(case, threads=threads, **params)
        t0 = time.perf_counter()
        model.fit(train, vsets, record_every=50)
        wall = time.perf_counter() - t0
        curve = model.learning_curve_.pivot(index="runs_seen", columns="set", values="mean")
        at = {k: curve.loc[k] for k in (50, 100) if k in curve.index}
        fin = ", ".join(f"{k} {v['mean']:.3f}" for k, v in model.metrics_.items())
        early = "; ".join(
            f"after {k} runs " + ", ".join(f"{s} {row[s]:.3f}" for s in curve.columns)
            for k, row in at.items()
        )
        head = f"S  {case or 'synthetic'} | {name} | {model.n_steps_} steps, {wall:.0f} s"
        print(f"{head} | final {fin} | {early}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--threads", type=int, default=1, help="torch threads (default 1)")
    ap.add_argument("--data", metavar="ROOT", help="real datasets ROOT/train, ROOT/vs1..vs3")
    ap.add_argument("--study", action="store_true", help="also compare training recipes (slow)")
    ap.add_argument("--quick", action="store_true", help="synthetic 50 x 400 (a smoke run; ratio scaled)")
    args = ap.parse_args()
    train, vsets, case = load_sets(args)
    model = bench_train(train, vsets, case, args.threads)
    bench_sdes(model, args.threads)
    if args.study:
        study(train, vsets, case, args.threads)


if __name__ == "__main__":
    main()
