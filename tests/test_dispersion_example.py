"""examples/dispersion: a case study from outside the package with its own sensing, decisions and fitness
(docs/own-task.md, level 3), run through the real code paths.

The case module is loaded by file path, as ``case_modules`` or ``swarmkit --case-module`` would load it, so
the test needs no ``pip install`` of the example.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np
import pytest
from conftest import case_registry_restored

from swarmkit.cases import get_case, load_case_modules
from swarmkit.evaluate.check_case import FAIL, check_case
from swarmkit.seeding import run_seed
from swarmkit.sim import kernels as K
from swarmkit.sim.arenas import square
from swarmkit.sim.compose import kernel
from swarmkit.sim.engine import Batch, RunSpec, simulate

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "dispersion" / "swarmkit_dispersion.py"


@pytest.fixture(scope="module")
def disp():
    """The example's module (its parts) and its case, registered as the tools would register it."""
    with case_registry_restored():
        assert "Disp" in load_case_modules([str(EXAMPLE)])
        case = get_case("Disp")
        module = next(m for m in list(sys.modules.values()) if getattr(m, "CASE", None) is case)
        yield module, case


def _sense(case, xs, ys, psis):
    """The composed kernel's sensing sweep, with the example's ``pair`` hook (compiled) inlined."""
    n = len(xs)
    psi = np.asarray(psis, float)
    cnt = np.zeros(n, np.int64)
    sensed = np.zeros(n, np.int64)
    lgx = np.zeros(n)
    lgy = np.zeros(n)
    ctrl = case.controller
    F = np.zeros((K.F_FREE + ctrl.float_fields, n))  # the robots' rows and the parameters pair is passed
    I = np.zeros((K.I_FREE + ctrl.int_fields, n), np.int64)
    params = ctrl.pack(case.params, f"case {case.name}")
    k = kernel(ctrl, case.fitness)
    k.sense(
        np.asarray(xs, float), np.asarray(ys, float), np.cos(psi), np.sin(psi), n, cnt, lgx, lgy, sensed,
        np.arange(n), F, I, params,
    )  # fmt: skip
    return cnt, sensed


def test_half_plane_sensing(disp):
    """Each robot of a pair in range marks the half-plane, front or back of its own heading, that the other
    is in (the sign of the bearing's dot product with the heading); out of range, nothing."""
    module, case = disp
    # ahead of robot 0 (1 m along its heading); robot 1 faces away (+x), so robot 0 is behind it
    cnt, sensed = _sense(case, [0.0, 1.0], [0.0, 0.0], [0.0, 0.0])
    assert cnt.tolist() == [1, 1]
    assert sensed.tolist() == [module.FRONT, module.BACK]
    # one ahead and one behind robot 0 (both out of each other's range: 3.0 m apart)
    cnt, sensed = _sense(case, [0.0, 1.5, -1.5], [0.0, 0.0, 0.0], [0.0, math.pi, 0.0])
    assert cnt.tolist() == [2, 1, 1]
    assert sensed[0] == module.FRONT | module.BACK
    assert sensed[1] == module.FRONT  # faces -x: robot 0 is ahead of it
    assert sensed[2] == module.FRONT  # faces +x: robot 0 is ahead of it
    # out of range (1.8 m, strict): nothing sensed
    cnt, sensed = _sense(case, [0.0, 1.8], [0.0, 0.0], [0.0, 0.0])
    assert cnt.tolist() == [0, 0] and sensed.tolist() == [0, 0]


def test_isolated_fitness_counts_robots_without_a_neighbour(disp):
    _, case = disp
    isolated = case.fitness.function  # the example's F_g, compiled over its behaviour's layout
    F = np.zeros((K.F_FREE + 2, 4))
    F[K.F_X] = [0.0, 1.0, 5.0, 9.0]  # 0 and 1 are neighbours; 2 and 3 are alone
    scratch = np.zeros(4, np.int64)
    value = isolated(4, F, np.zeros((4, 4), np.int64), np.zeros(1), np.zeros(3), scratch, scratch)
    assert value == pytest.approx(0.5)


def test_check_case_passes_in_both_engines(disp):
    _, case = disp
    checks = check_case(case)
    assert not [c.line() for c in checks if c.status == FAIL]
    assert {c.name for c in checks} >= {"engine numba", "engine pymunk"}


def test_the_engine_computes_the_declared_fitness_and_counts_its_own_states(disp):
    """A short batch: the logged F_g is the case's fitness of the logged positions (no other fitness can
    run: the kernel is composed from the declared one), the logged states are the example's four, and every
    counted transition starts and ends in one of them."""
    _, case = disp
    isolated = case.fitness.function  # the example's F_g, compiled over its behaviour's layout
    policy = np.full(case.policy_shape, 0.5)
    runs = [
        RunSpec(n_robots=12, policy=policy, arena=square(20.0, "square20"), seed=run_seed(3, "Disp", "t", r))
        for r in range(3)
    ]
    res = simulate(case, runs, 20.0)
    for r in range(3):
        for smp in range(res.log_fitness.shape[1]):
            F = np.zeros((K.F_FREE + 2, 12))
            F[K.F_X] = res.log_x[r, smp, :12]
            F[K.F_Y] = res.log_y[r, smp, :12]
            s = np.zeros(12, np.int64)
            want = isolated(12, F, np.zeros((4, 12), np.int64), np.zeros(1), np.zeros(3), s, s)
            assert res.log_fitness[r, smp] == pytest.approx(want)
    states = res.log_state[:, :, :12]
    assert states.min() >= -1 and states.max() <= 3
    assert res.counts.sum() > 0


def test_same_seed_same_run(disp):
    _, case = disp
    policy = np.full(case.policy_shape, 0.5)
    spec = RunSpec(
        n_robots=8, policy=policy, arena=square(20.0, "square20"), seed=run_seed(5, "Disp", "t", 0)
    )
    a = Batch(case, [spec], 10.0)
    b = Batch(case, [spec], 10.0)
    a.advance()
    b.advance()
    np.testing.assert_array_equal(a.arrays.F, b.arrays.F)
    np.testing.assert_array_equal(a.arrays.counts, b.arrays.counts)


# ------------------------------------------------------------------ the example through the workflow
#: examples/dispersion/config.yaml made tiny, with the module named by its path (no pip install needed).
TINY = {
    "root_seed": 11,
    "cases": ["Disp"],
    "case_modules": [str(EXAMPLE)],
    "case_overrides": {"Disp": {"duration": 20.0}},
    "check_case": {"budget": 30},  # as config/test.yaml: at most 30 s at the case's scale (default 300 s)
    "datasets": {
        "train": {"runs": 8, "arena": "square20"},
        "vs1": {"runs": 2, "arena": "square20"},
        "vs2": {"runs": 2, "arena": "square10"},
        "vs3": {"runs": 2, "arena": "random"},
    },
    "model1": {"epochs": 2, "batch_size": 16, "record_every": 4},
    "desired": {"members": 1},
    "optimize": {"method": "exact"},
    "benchmark": {"runs": 4, "random_policies": 4},
}


def test_the_example_runs_the_standalone_framework_in_the_workflow(tmp_path):
    """``snakemake standalone`` on the example (tiny): check-case, datasets, Model 1 -> S_des -> Model 2 ->
    PR-based policy -> verification -> benchmark against random policies -> figures; the report is a plain
    summary (no paper verdicts for a task the paper does not have)."""
    import yaml
    from test_workflow import SNAKEMAKE, snakemake

    from swarmkit.evaluate.benchmark import read_benchmark
    from swarmkit.policy import read_policy

    if SNAKEMAKE is None:
        pytest.skip("snakemake is not installed")
    (tmp_path / "disp.yaml").write_text(yaml.safe_dump(TINY))
    res = snakemake(
        "-j2", "standalone", "--configfile", str(tmp_path / "disp.yaml"), workdir=tmp_path, budget_s=1200
    )
    assert res.returncode == 0, res.stdout[-3000:] + res.stderr[-3000:]
    out = tmp_path / "results" / "Disp"
    assert (out / "check_case.txt").read_text().splitlines()[-1].endswith("checks passed")
    with case_registry_restored():
        load_case_modules([str(EXAMPLE)])
        policy = read_policy(out / "policy_pr.yaml", get_case("Disp"))
    assert policy.matrix.shape == (4, 2) and np.allclose(policy.matrix.sum(axis=1), 1.0)
    assert "| P 1 | True |" in (out / "verification.md").read_text()
    for series, policies in (("pr", 1), ("random", TINY["benchmark"]["random_policies"])):
        bench = read_benchmark(out / "benchmark" / f"{series}.parquet")
        assert bench["policy"].nunique() == policies and bench["fitness"].between(0, 1).all()
        assert set(bench["n_robots"]) == {20}  # the case module's benchmark_robots
    assert list((out / "figures").glob("*.png"))
    report = (tmp_path / "results" / "reproduction_standalone.md").read_text()
    assert "Not a case study of the paper" in report
