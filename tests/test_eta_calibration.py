"""The real calibration (swarmkit.eta.calibrate: calibrate, probe_case), run once, feeding a real projection.

Why: tests/test_eta.py checks the cache and the scaling with a fake measurement; the code that measures
(simulations, Parquet tables, Model 1 epochs, an evolution's population, pymunk, the start-up children) ran
only under ``swarmkit estimate``, so a probe that broke or stopped measuring would show only in ``make
reproduce``. Here every probe runs for real, at its warm-up size (``small``: 2-s runs, so the test costs
seconds rather than the minute of a full calibration), on case A, and the result prices every job of the
tiny configuration restricted to A (and to one Model 1 network).
"""

from __future__ import annotations

import math
from pathlib import Path

from swarmkit.eta import calibrate as cal_mod
from swarmkit.eta.estimate import estimate
from swarmkit.eta.reference import REFERENCE

ROOT = Path(__file__).resolve().parents[1]


def test_the_real_calibration_prices_the_tiny_config(tmp_path: Path, monkeypatch) -> None:
    real_probe = cal_mod.probe_case
    sizes: list[bool] = []

    def small_probe(name: str, tmp: Path, *, small: bool = False):
        sizes.append(small)
        return real_probe(name, tmp, small=True)

    monkeypatch.setattr(cal_mod, "probe_case", small_probe)
    cal = cal_mod.calibrate(["A"])
    assert sizes == [True, False]  # the warm-up, then the measurement (run here at the warm-up's size)
    probes = dict(cal["cases"]["A"])
    # the load average it was measured at (busy: measured again once the machine is idle)
    assert probes.pop("load") == cal_mod.calibration_load({**cal, "cases": {}}) is not None
    # every probe the projection reads was measured, as CPU and wall seconds per unit of work (at the warm-up
    # size, the ensemble of 2 networks only: the 14-network one is the full calibration's)
    assert set(probes) == set(REFERENCE["cases"]["A"]) - {"members14_epoch_per_sample"}
    for name, value in probes.items():
        if isinstance(value, dict):
            assert math.isfinite(value["cpu"]) and value["cpu"] > 0, (name, value)
            assert math.isfinite(value["wall"]) and value["wall"] > 0, (name, value)
        else:
            assert math.isfinite(value) and value > 0, (name, value)
    for child in ("startup_light", "startup_numba"):  # real child processes: torch, a `swarmkit simulate`
        assert cal[child]["cpu"] > 0.05, (child, cal[child])
    assert cal["key"] == cal_mod.machine_key()

    only_a = tmp_path / "only_a.yaml"
    # one network for S_des (no ensemble: its 14-network probe is the full calibration's, not measured here)
    only_a.write_text("cases: [A]\ndesired: {members: 1}\n")
    est = estimate("reproduce-paper", 2, [ROOT / "config" / "test.yaml", only_a], ROOT, cal)
    assert est.config["cases"] == ["A"] and est.jobs
    assert {j.rule for j in est.jobs} >= {"simulate_shard", "train_model1", "evolve", "benchmark_random"}
    # the measured rules are priced from the probes (not at a start-up only), and the projection is finite
    for rule in ("simulate_shard", "train_model1", "evolve", "benchmark_random"):
        assert est.unmeasured[rule] == 0, (rule, est.unmeasured)
    assert all(math.isfinite(s) and s > 0 for s in est.seconds.values())
    assert math.isfinite(est.projection.makespan) and est.projection.makespan > 0
