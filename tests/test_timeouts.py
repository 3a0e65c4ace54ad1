"""Every subprocess a test starts is bounded, and every bound follows SWARMKIT_TEST_TIME_SCALE.

Why: a wall-clock limit picked on one host fails on a host several times slower while the command is still
working (tests/conftest.py, run_watched). ``SWARMKIT_TEST_TIME_SCALE`` loosens every limit at once, but only
those written as ``timeout=scaled(...)`` (or run through ``run_watched``, which scales its own); a bare
``timeout=300`` would not follow it, and a ``subprocess.run`` with no timeout can hang the suite.
"""

from __future__ import annotations

import ast
from pathlib import Path

TESTS = Path(__file__).resolve().parent
#: subprocess calls that wait for the child (Popen does not: its tests kill what they start).
WAITING = {"run", "check_output", "check_call", "call"}


def _scaled(value: ast.expr) -> bool:
    """``scaled(...)``, or an expression that multiplies by TIME_SCALE."""
    names = {n.id for n in ast.walk(value) if isinstance(n, ast.Name)}
    calls = {ast.unparse(n.func) for n in ast.walk(value) if isinstance(n, ast.Call)}
    return "scaled" in calls or "TIME_SCALE" in names


def problems_in(path: Path) -> list[str]:
    """Each unscaled ``timeout=`` and each waiting subprocess call with no timeout in a test file."""
    out = []
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"), filename=str(path))):
        if not isinstance(node, ast.Call):
            continue
        kw = {k.arg: k.value for k in node.keywords}
        where = f"{path.name}:{node.lineno}"
        if "timeout" in kw and not _scaled(kw["timeout"]):
            value = ast.unparse(kw["timeout"])
            out.append(f"{where}: timeout={value} does not follow SWARMKIT_TEST_TIME_SCALE")
        func = ast.unparse(node.func)
        if func.startswith("subprocess.") and func.split(".", 1)[1] in WAITING and "timeout" not in kw:
            out.append(f"{where}: {func} without a timeout")
    return out


def test_every_subprocess_timeout_is_scaled() -> None:
    files = sorted(TESTS.rglob("*.py"))
    assert len(files) > 40
    problems = [msg for p in files for msg in problems_in(p)]
    assert not problems, "\n".join(problems)


def test_the_check_finds_an_unscaled_and_a_missing_timeout(tmp_path: Path) -> None:
    f = tmp_path / "test_x.py"
    f.write_text(
        "import subprocess\n"
        "subprocess.run(['a'], timeout=300)\n"
        "subprocess.run(['b'])\n"
        "subprocess.run(['c'], timeout=scaled(300))\n"
        "subprocess.check_output(['d'], timeout=60 * TIME_SCALE)\n"
        "subprocess.Popen(['e'])\n"
    )
    assert problems_in(f) == [
        "test_x.py:2: timeout=300 does not follow SWARMKIT_TEST_TIME_SCALE",
        "test_x.py:3: subprocess.run without a timeout",
    ]
