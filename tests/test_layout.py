"""Repository layout rules that review cannot keep by eye (docs/architecture.md, "Conventions").

Small modules: no module in ``src/`` over 600 lines except the compiled kernels, whose hot loop is written
out in one function on purpose. Self-contained docs: nothing that ships (``src/``, ``workflow/``, ``docs/``,
``config/``, the README, the Snakefile) cites a file outside the repository; facts about the original code are
cited from docs/design.md, docs/fidelity.md and docs/arenas.md, or from the paper by section.
"""

from __future__ import annotations

from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
MAX_LINES = 600
#: Exempt from the size rule: the compiled kernels (see their module docstring for why).
LONG_OK = {"src/swarmkit/sim/kernels.py"}
#: Names of notes kept outside the repository, which shipped text must not cite.
OUTSIDE = ("original-simulator", "original-pipeline", "DESIGN.md", "shared/spec", "/work/")
SHIPPED = ("src", "workflow", "docs", "config")
SUFFIXES = {".py", ".md", ".smk", ".yaml", ".yml", ".rst", ".toml"}


def _shipped_files() -> list[Path]:
    files = [ROOT / "README.md", ROOT / "Snakefile"]
    for top in SHIPPED:
        files += [p for p in (ROOT / top).rglob("*") if p.is_file() and p.suffix in SUFFIXES]
    return [p for p in files if p.is_file() and "egg-info" not in str(p) and "__pycache__" not in p.parts]


def test_no_module_over_the_size_limit() -> None:
    long = {
        str(p.relative_to(ROOT)): n
        for p in (ROOT / "src").rglob("*.py")
        if (n := len(p.read_text(encoding="utf-8").splitlines())) > MAX_LINES
    }
    assert {k: v for k, v in long.items() if k not in LONG_OK} == {}


@pytest.mark.parametrize("needle", OUTSIDE)
def test_shipped_text_cites_nothing_outside_the_repository(needle: str) -> None:
    hits = [
        f"{p.relative_to(ROOT)}:{i}"
        for p in _shipped_files()
        for i, line in enumerate(p.read_text(encoding="utf-8", errors="replace").splitlines(), 1)
        if needle in line
    ]
    assert hits == []
