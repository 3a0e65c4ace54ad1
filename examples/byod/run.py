"""Bring your own data, end to end: an external simulator's logs through swarmkit and back.

1. ``make_data.py``: gridswarm.py (plain numpy, not swarmkit's engine) runs random policies; its logs are
   written as CSV tables in the import format (docs/formats.md, "Importing your own runs").
2. ``swarmkit import`` turns each table into a dataset of the data-only case BYOD (byod_case.py, found with
   ``--case-module``), then the framework runs on it as on simulated data: ``train-model1`` (Model 1 and its
   learning curve on VS1-VS3), ``desired-states`` (S_des), ``model2``, ``optimize`` (the PR-based policy),
   ``verify`` (Table 2) and ``inspect`` (the policy and its transition graph as pictures).
3. ``score.py``: the PR-based policy back in gridswarm.py against random policies (mean ± std, n, Welch t).

    python examples/byod/run.py [--out byod-results] [--tiny]

Every step is one ``swarmkit`` command, printed before it runs; the results are in OUT (``data/``,
``model1/``, ``desired.json``, ``model2/``, ``policy_pr.yaml``, ``verification.md``, ``inspect/``,
``score.json``).
"""

from __future__ import annotations

import argparse
import json
import shlex
import shutil
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

import make_data  # noqa: E402
import score  # noqa: E402

#: The full example (about 1-2 minutes on 2 cores) and a tiny one for the tests.
SIZES = {
    "full": {"train_runs": 60, "vs_runs": 20, "steps": 100, "epochs": 10, "score_runs": 50},
    "tiny": {"train_runs": 8, "vs_runs": 3, "steps": 30, "epochs": 1, "score_runs": 6},
}


def swarmkit(*args: str) -> None:
    """One swarmkit command (the one installed beside this Python), with the example's case module."""
    exe = Path(sys.executable).with_name("swarmkit")
    cmd = [str(exe) if exe.exists() else "swarmkit", "--case-module", str(HERE / "byod_case.py"), *args]
    print("$ " + shlex.join(["swarmkit", *cmd[1:]]), flush=True)
    subprocess.run(cmd, check=True)


def main(argv: list[str] | None = None) -> dict[str, object]:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("byod-results"))
    parser.add_argument("--tiny", action="store_true", help="a few short runs (the test's size)")
    parser.add_argument("--seed", type=int, default=0)
    a = parser.parse_args(argv)
    size = SIZES["tiny" if a.tiny else "full"]
    out: Path = a.out
    t0 = time.monotonic()
    if out.exists():
        shutil.rmtree(out)
    tables = make_data.main(
        [str(out / "tables"), "--train-runs", str(size["train_runs"]), "--vs-runs", str(size["vs_runs"])]
        + ["--steps", str(size["steps"]), "--seed", str(a.seed)]
    )
    data = {name: out / "data" / name for name in tables}
    for name, table in tables.items():
        swarmkit("import", str(table), "--case", "BYOD", "--dataset", name, "--out", str(data[name]))
    model1 = out / "model1" / "model1.pt"
    seed = ["--seed", str(a.seed)]
    validate = [str(data[v]) for v in ("vs1", "vs2", "vs3")]
    swarmkit(
        "train-model1",
        "--train",
        str(data["train"]),
        "--validate",
        *validate,
        "--names",
        "VS1",
        "VS2",
        "VS3",
        "--epochs",
        str(size["epochs"]),
        "--record-every",
        "2",
        *seed,
        "--out",
        str(model1),
    )
    desired = out / "desired.json"
    swarmkit(
        "desired-states", "--model", str(model1), "--train", str(data["train"]), *seed, "--out", str(desired)
    )
    m2, m2_dir = out / "model2" / "model2.json", out / "model2"
    swarmkit(
        "model2",
        "--dataset",
        str(data["train"]),
        *seed,
        "--out",
        str(m2),
        "--convergence-out",
        str(m2_dir / "convergence.csv"),
        "--evidence-out",
        str(m2_dir / "action_evidence.json"),
    )
    policy = out / "policy_pr.yaml"
    common = ["--model2", str(m2), "--desired", str(desired)]
    swarmkit("optimize", *common, "--method", "exact", *seed, "--no-progress", "--out", str(policy))
    report = out / "verification.json"
    swarmkit(
        "verify",
        *common,
        "--policy",
        str(policy),
        "--out-md",
        str(out / "verification.md"),
        "--out-json",
        str(report),
    )
    swarmkit(
        "inspect",
        "BYOD",
        *common,
        "--policy",
        str(policy),
        "--verification",
        str(report),
        "--threshold",
        "0.01",
        "--out",
        str(out / "inspect"),
    )
    print("$ python examples/byod/score.py " + shlex.join([str(policy), "--runs", str(size["score_runs"])]))
    result = score.main(
        [
            str(policy),
            "--runs",
            str(size["score_runs"]),
            "--steps",
            str(size["steps"]),
            "--out",
            str(out / "score.json"),
        ]
    )
    result["wall_s"] = round(time.monotonic() - t0, 1)
    result["desired"] = json.loads(desired.read_text())["desired"]
    (out / "score.json").write_text(json.dumps(result, indent=1) + "\n", encoding="utf-8")
    print(f"S_des = {result['desired']}; wall time {result['wall_s']} s; results in {out}/")
    return result


if __name__ == "__main__":
    main()
