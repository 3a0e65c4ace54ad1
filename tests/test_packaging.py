"""Packaging: building swarmkit prints no deprecation warning of its own (scripts/check-build.py).

Why a test: setuptools announced that ``project.license`` as a TOML table stops building on 2027-02-18, and
the warning sat unread in every install log. These builds are real (pip, an isolated build environment with
the newest setuptools that ``[build-system] requires`` allows), so the next deprecation fails here the day
it appears.
"""

from __future__ import annotations

import subprocess
import sys
import tomllib
from pathlib import Path

from conftest import scaled

ROOT = Path(__file__).resolve().parents[1]
CHECK = ROOT / "scripts" / "check-build.py"


def check_build(project: Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, str(CHECK), str(project)],
        capture_output=True,
        text=True,
        timeout=scaled(600),
        check=False,
    )


def test_the_license_is_an_spdx_expression_with_its_file() -> None:
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    assert project["license"] == "MIT"
    assert all((ROOT / f).is_file() for f in project["license-files"])


def test_building_swarmkit_prints_no_deprecation() -> None:
    res = check_build(ROOT)
    assert res.returncode == 0, res.stdout + res.stderr
    assert "no deprecation warnings" in res.stdout


def test_a_table_license_fails_the_check_naming_the_warning(tmp_path: Path) -> None:
    """The check is live: swarmkit's own build-system with the old ``license = { text = ... }`` fails it."""
    build_system = tomllib.loads((ROOT / "pyproject.toml").read_text())["build-system"]
    requires = ", ".join(f'"{r}"' for r in build_system["requires"])
    (tmp_path / "pyproject.toml").write_text(
        f'[build-system]\nrequires = [{requires}]\nbuild-backend = "{build_system["build-backend"]}"\n\n'
        '[project]\nname = "tablelicense"\nversion = "0.1"\nlicense = { text = "MIT" }\n\n'
        '[tool.setuptools]\npy-modules = ["tablelicense"]\n'
    )
    (tmp_path / "tablelicense.py").write_text("")
    res = check_build(tmp_path)
    assert res.returncode == 1, res.stdout + res.stderr
    assert "project.license" in res.stderr and "deprecat" in res.stderr.lower()
