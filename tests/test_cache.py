"""``swarmkit cache``: the kernel and ETA caches listed with their size, and pruned by last use only, so that
two checkouts sharing the caches never remove each other's live kernels (:mod:`swarmkit.cache`)."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pytest
from conftest import scaled

import swarmkit
from swarmkit.cache import DAY, eta_entries, kernel_entries, mark_used, numba_dirs, stale
from swarmkit.cli import main

PACKAGE = Path(swarmkit.__file__).resolve().parent
COMPOSE = (  # case A's kernel: its behaviour's generated controller and fitness, then the step loop
    "from swarmkit.cases import get_case\n"
    "from swarmkit.sim.compose import kernel\n"
    "case = get_case('A')\n"
    "print(kernel(case.controller, case.fitness).__name__)\n"
)


def _age(files, days: float) -> None:
    t = time.time() - days * DAY
    for f in files:
        os.utime(f, (t, t))


def _checkout(root: Path, edit: str | None = None) -> Path:
    """A copy of the package (another checkout); ``edit`` appended to its aggregation controller's source."""
    shutil.copytree(PACKAGE, root / "swarmkit", ignore=shutil.ignore_patterns("__pycache__", "*.pyc"))
    if edit is not None:
        with open(root / "swarmkit" / "controllers" / "aggregation.py", "a", encoding="utf-8") as f:
            f.write(edit)
    return root


def _run(checkout: Path, kernels: Path, *argv: str) -> str:
    env = {**os.environ, "PYTHONPATH": str(checkout), "SWARMKIT_KERNEL_DIR": str(kernels)}
    env.pop("NUMBA_CACHE_DIR", None)
    out = subprocess.run(
        [sys.executable, *argv], env=env, capture_output=True, text=True, timeout=scaled(120), check=True
    )
    return out.stdout


def _fake_compiled(kernels: Path, name: str) -> list[Path]:
    """What numba leaves for a kernel once it ran (an index and machine code per function), placeholders."""
    pyc = kernels / "__pycache__"
    pyc.mkdir(exist_ok=True)
    files = [pyc / f"{name}.run_steps-127.py311.nbi", pyc / f"{name}.run_steps-127.py311.1.nbc"]
    for f in files:
        f.write_bytes(b"x" * 1000)
    return files


def test_two_checkouts_with_different_sources_keep_each_others_live_kernels(tmp_path: Path) -> None:
    kernels = tmp_path / "kernels"
    a = _checkout(tmp_path / "a")
    b = _checkout(tmp_path / "b", edit="\n# checkout b's edit\n")
    name_a = _run(a, kernels, "-c", COMPOSE).strip()
    name_b = _run(b, kernels, "-c", COMPOSE).strip()
    assert name_a != name_b  # different sources, different kernels, one folder
    live = [kernels / f"{name_a}.py", *_fake_compiled(kernels, name_a)]
    live += [kernels / f"{name_b}.py", *_fake_compiled(kernels, name_b)]
    # a kernel of a third source nobody has used for 40 days: the only one to go
    old = name_a[:-16] + "0123456789abcdef"
    abandoned = [kernels / f"{old}.py", *_fake_compiled(kernels, old)]
    shutil.copy(kernels / f"{name_a}.py", abandoned[0])
    _age(abandoned, 40)

    out = _run(b, kernels, "-m", "swarmkit", "cache", "prune", "--older-than", "30")

    assert all(f.is_file() for f in live), out
    assert not any(f.exists() for f in abandoned)
    assert "removed 1 entries not used for 30 days" in out
    kept = {e.name.split()[1] for e in kernel_entries(kernels)}
    # both step loops are kept, beside the behaviours' and fitnesses' generated modules (swarmkit.sim.codegen)
    assert {name_a[-16:], name_b[-16:]} <= kept and old[-16:] not in kept
    assert stale(kernel_entries(kernels), 30) == []


def test_a_checkout_that_loads_its_old_kernel_keeps_it(tmp_path: Path) -> None:
    """Loading a kernel is a use: one composed 40 days ago and loaded now survives a prune at 30 days
    (swarmkit.sim.compose records the load with mark_used, so it holds on noatime mounts too)."""
    kernels = tmp_path / "kernels"
    a = _checkout(tmp_path / "a")
    name = _run(a, kernels, "-c", COMPOSE).strip()
    files = [kernels / f"{name}.py", *_fake_compiled(kernels, name)]
    _age(files, 40)
    assert [e.name for e in stale(kernel_entries(kernels), 30)] == [f"aggregation_clusters {name[-16:]}"]
    _run(a, kernels, "-c", COMPOSE)
    assert stale(kernel_entries(kernels), 30) == []


def test_kernel_entries_group_every_file_and_follow_numbas_redirected_cache(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    kernels = tmp_path / "kernels"
    kernels.mkdir()
    name = "swarmkit_kernel_pfsm_clusters_6717e89ec1d60ef4"
    (kernels / f"{name}.py").write_text("loop\n")
    beside = _fake_compiled(kernels, name)
    (kernels / "unrelated.py").write_text("not a kernel\n")
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path / "numba"))
    redirected = numba_dirs(kernels)[1]
    redirected.mkdir(parents=True)
    (redirected / f"{name}.steps_core-193.py311.nbi").write_bytes(b"y" * 500)
    # an index left after its copy was removed is an entry of its own (prunable), not lost
    (redirected / "swarmkit_kernel_forage_food_2233695de865c1db.init_batch-335.py311.nbi").write_bytes(b"z")

    entries = {e.name: e for e in kernel_entries(kernels)}

    assert set(entries) == {"pfsm_clusters 6717e89ec1d60ef4", "forage_food 2233695de865c1db"}
    pfsm = entries["pfsm_clusters 6717e89ec1d60ef4"]
    assert len(pfsm.files) == 4 and set(beside) <= set(pfsm.files)
    assert pfsm.size == 5 + 2000 + 500
    assert "1 compiled function(s)" in pfsm.detail
    assert "loop copy is gone" in entries["forage_food 2233695de865c1db"].detail


def test_show_lists_sizes_and_does_not_count_as_a_use(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    eta, kernels = tmp_path / "eta", tmp_path / "kernels"
    (eta / "dags").mkdir(parents=True)
    kernels.mkdir()
    cal = eta / "calibration-0123456789abcdef.json"
    key = {"cpu": "Test CPU", "cores": 2, "swarmkit": "0.1", "source": "feedc0de"}
    cal.write_text(json.dumps({"key": key, "when": "2026-11-01 10:00:00", "cases": {"A": {}, "B1": {}}}))
    (eta / "dags" / "case_A-j2-abc.json").write_text("[]")
    _age([cal], 40)
    monkeypatch.setenv("SWARMKIT_CACHE_DIR", str(eta))
    monkeypatch.setenv("SWARMKIT_KERNEL_DIR", str(kernels))

    assert main(["cache"]) == 0

    out = capsys.readouterr().out
    assert "ETA calibrations and dry runs" in out and "2 entries" in out
    assert "Test CPU, 2 cores" in out and "cases A, B1" in out and "source feedc0de" in out
    assert "last use seen 40.0 days ago" in out
    assert cal.stat().st_atime < time.time() - 39 * DAY  # reading it for the listing put the time back
    assert [e.kind for e in stale(eta_entries(eta), 30)] == ["calibration"]


def test_prune_dry_run_removes_nothing_and_mark_used_keeps_an_entry(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    eta = tmp_path / "eta"
    eta.mkdir()
    old, used = eta / "calibration-1.json", eta / "calibration-2.json"
    for f in (old, used):
        f.write_text("{}")
    _age([old, used], 50)
    mtime = used.stat().st_mtime
    mark_used(used)
    assert used.stat().st_mtime == mtime  # only the access time: Python's .pyc check reads the mtime
    monkeypatch.setenv("SWARMKIT_CACHE_DIR", str(eta))
    monkeypatch.setenv("SWARMKIT_KERNEL_DIR", str(tmp_path / "kernels"))

    assert main(["cache", "prune", "--dry-run"]) == 0
    assert old.is_file() and "would remove 1 entries not used for 30 days" in capsys.readouterr().out
    assert main(["cache", "prune"]) == 0
    assert not old.exists() and used.is_file()


@pytest.mark.parametrize("value", ["x", "-1", "inf"])
def test_a_bad_age_is_one_line_and_status_2(value: str, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["cache", "prune", "--older-than", value]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and f"--older-than {value!r}" in err[0]
