"""The lock file and the environment record (swarmkit.environment; Makefile `setup`, `lock`, `test-latest`).

Why: `make setup` installs requirements.lock's exact versions, so the lock must cover every requirement of
pyproject.toml (a dependency added without `make lock` would otherwise come in unpinned, or not at all) within
its bounds, and agree with the torch build the Makefile installs first. The record written into every results
folder must name the versions that ran and say when they are not the lock's.
"""

from __future__ import annotations

import hashlib
import json
import re
import tomllib
from pathlib import Path

import pytest
from packaging.requirements import Requirement

from swarmkit import environment as env
from swarmkit.errors import SwarmkitError

ROOT = Path(__file__).resolve().parents[1]
LOCK = ROOT / "requirements.lock"


def _project_requirements() -> list[Requirement]:
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    reqs = list(project["dependencies"])
    for extra in project["optional-dependencies"].values():
        reqs += extra
    return [Requirement(r) for r in reqs]


def test_lock_pins_every_requirement_within_its_bounds() -> None:
    pins = env.read_lock(LOCK)
    reqs = _project_requirements()
    assert len(reqs) > 15  # the dependencies and the test and cluster extras were read
    for req in reqs:
        name = env.canonical(req.name)
        assert name in pins, f"{name} is in pyproject.toml but not in requirements.lock: run make lock"
        assert req.specifier.contains(pins[name], prereleases=True), (name, str(req.specifier), pins[name])


def test_lock_torch_is_the_build_the_makefile_installs_first() -> None:
    spec = re.search(r"^TORCH_SPEC \?= torch==(\S+)$", (ROOT / "Makefile").read_text(), re.M)
    assert spec is not None
    pinned = env.read_lock(LOCK)["torch"]
    # torch==2.13.0 (TORCH_SPEC) is satisfied by the local CPU build 2.13.0+cpu that the lock names
    assert pinned.split("+")[0] == spec.group(1)
    assert f"torch=={spec.group(1)}" in (ROOT / "requirements.in").read_text()


def test_read_lock_names_the_file_and_line_of_a_bad_line(tmp_path: Path) -> None:
    bad = tmp_path / "x.lock"
    bad.write_text("# header\nnumpy==2.4.6\n    # via x\npandas>=2\n")
    with pytest.raises(SwarmkitError, match=r"x\.lock, line 4: 'pandas>=2' is not 'name==version'"):
        env.read_lock(bad)
    with pytest.raises(SwarmkitError, match="cannot read"):
        env.read_lock(tmp_path / "missing.lock")
    (tmp_path / "empty.lock").write_text("# nothing\n")
    with pytest.raises(SwarmkitError, match="no 'name==version'"):
        env.read_lock(tmp_path / "empty.lock")


def test_moved_sorts_changed_added_and_missing() -> None:
    lock = {"numpy": "2.4.6", "pandas": "3.1.2", "gone": "1.0", "swarmkit": "0.1.0"}
    now = {"numpy": "2.5.0", "pandas": "3.1.2", "new": "0.3", "swarmkit": "0.2.0", "pip": "26.3.1"}
    diff = env.moved(lock, now)
    assert diff == {
        "changed": [("numpy", "2.4.6", "2.5.0")],
        "added": [("new", None, "0.3")],
        "missing": [("gone", "1.0", None)],
    }
    text = env.format_moved(diff)
    assert "numpy 2.4.6 -> 2.5.0" in text and "new (new) 0.3" in text and "gone 1.0 (not installed)" in text
    assert "nothing" in env.format_moved(env.moved(lock, dict(lock)))


def test_record_names_the_lock_hash_and_every_drift(tmp_path: Path, monkeypatch) -> None:
    now = env.installed()
    assert now["numpy"] and now["swarmkit"]
    name = next(n for n in now if n not in ("swarmkit", "pip"))
    lock = tmp_path / "requirements.lock"
    lock.write_text("".join(f"{n}=={v}\n" for n, v in now.items()))
    out = tmp_path / "results" / "environment.json"
    env.write_record(out, lock)
    rec = json.loads(out.read_text())
    assert rec["packages"] == now
    assert rec["lock"]["sha256"] == hashlib.sha256(lock.read_bytes()).hexdigest()
    assert rec["lock"]["matches"] is True and "is requirements.lock's" in env.drift_summary(out)
    # one locked version other than the installed one, one locked package not installed
    lock.write_text(
        "".join(f"{n}=={'0.0.1' if n == name else v}\n" for n, v in now.items()) + "not-installed-pkg==1.0\n"
    )
    env.write_record(out, lock)
    rec = json.loads(out.read_text())
    assert rec["lock"]["matches"] is False
    assert rec["lock"]["changed"] == {name: {"locked": "0.0.1", "installed": now[name]}}
    assert rec["lock"]["missing"] == ["not-installed-pkg"]
    assert "NOT requirements.lock's" in env.drift_summary(out)
    fp = env.fingerprint(lock)
    lock.write_text(lock.read_text() + "another==2.0\n")
    assert env.fingerprint(lock) != fp  # a changed lock reruns the workflow's environment rule


def test_cli_diff_and_a_bad_lock_exit_2(tmp_path: Path, capsys) -> None:
    assert env.main(["--diff", str(LOCK)]) == 0
    assert "what moved since" in capsys.readouterr().out
    bad = tmp_path / "bad.lock"
    bad.write_text("numpy\n")
    assert env.main(["--diff", str(bad)]) == 2
    assert "bad.lock, line 1" in capsys.readouterr().err
