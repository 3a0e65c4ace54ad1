"""Every test a document cites by id exists, and CI runs it.

Why: docs/fidelity.md and the others give tests as the evidence for a claim. A test marked ``slow`` is
deselected by ``make test`` (pyproject.toml's ``-m 'not slow'``); CI (.ci/run) runs the slow ones with
``make test-slow`` beside ``make test-slurm``. A cited id that names no test (renamed, removed), or a slow one
while CI stopped running ``make test-slow``, would leave a claim with no evidence run: this fails instead.
A test marked ``bench`` (make bench-smoke) never runs in CI: citing one fails too. A document cites a test as
``tests/test_x.py::test_name`` (a whole file, ``tests/test_x.py``, cites its tests that ``make test`` runs).
"""

from __future__ import annotations

import ast
import re
import shlex
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
#: The documents that cite tests: the README, docs/ and the examples' READMEs.
DOCS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md")), *sorted(ROOT.glob("examples/*/README.md"))]
CITE = re.compile(r"tests/([A-Za-z0-9_/]+\.py)::([A-Za-z0-9_]+)")


#: The marks that ``make test`` deselects (pyproject.toml's addopts): ``slow`` (CI runs them in make
#: test-slow) and ``bench`` (CI never runs them).
DESELECTED = ("slow", "bench")


def _mark(node: ast.expr) -> str | None:
    """The name of a ``pytest.mark.NAME`` (or ``mark.NAME``) that make test deselects, called or not."""
    node = node.func if isinstance(node, ast.Call) else node
    if isinstance(node, ast.Attribute) and node.attr in DESELECTED:
        return node.attr
    return None


def _marks_of(path: Path) -> dict[str, set[str]]:
    """``{test name: the deselected marks it has}`` of a test file, read from its source (a module-level
    ``pytestmark`` marks every test)."""
    tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
    module: set[str] = set()
    for node in tree.body:
        if isinstance(node, ast.Assign) and any(getattr(t, "id", "") == "pytestmark" for t in node.targets):
            marks = node.value.elts if isinstance(node.value, ast.List | ast.Tuple) else [node.value]
            module |= {m for m in map(_mark, marks) if m}
    out: dict[str, set[str]] = {}
    for node in ast.walk(tree):
        if isinstance(node, ast.FunctionDef) and node.name.startswith("test_"):
            out[node.name] = module | {m for m in map(_mark, node.decorator_list) if m}
    return out


def citations() -> list[tuple[str, str, str]]:
    """(document, test file, test name) of every ``tests/F.py::name`` in the documents."""
    return [
        (doc.relative_to(ROOT).as_posix(), m.group(1), m.group(2))
        for doc in DOCS
        for m in CITE.finditer(doc.read_text(encoding="utf-8"))
    ]


def ci_runs_slow_tests() -> bool:
    """Whether .ci/run runs ``make test-slow``, and that target runs pytest on the slow tests."""
    commands = [shlex.split(line, comments=True) for line in (ROOT / ".ci" / "run").read_text().splitlines()]
    calls = any(["make", "test-slow"] == words[i : i + 2] for words in commands for i in range(len(words)))
    target = re.search(r"^test-slow:.*\n((?:\t.*\n)+)", (ROOT / "Makefile").read_text(), re.M)
    return calls and target is not None and re.search(r"pytest\b.*-m slow\b", target.group(1)) is not None


def test_the_docs_cite_tests_by_id() -> None:
    cited = citations()
    # docs/fidelity.md V10 cites the trig_resync statistics, a slow test: the check has something to check
    assert (
        "docs/fidelity.md",
        "test_evolve.py",
        "test_trig_resync_keeps_the_evolutions_fitness_distribution",
    ) in cited


def test_every_cited_test_exists_and_ci_runs_it() -> None:
    slow_run = ci_runs_slow_tests()
    problems = []
    for doc, file, name in citations():
        path = ROOT / "tests" / file
        tests = _marks_of(path) if path.is_file() else {}
        if name not in tests:
            problems.append(f"{doc} cites tests/{file}::{name}: no such test")
        elif "bench" in tests[name]:
            problems.append(f"{doc} cites tests/{file}::{name}: marked bench, which CI never runs")
        elif "slow" in tests[name] and not slow_run:
            problems.append(f"{doc} cites tests/{file}::{name}: marked slow, and CI runs no make test-slow")
    assert not problems, "\n".join(problems)


def test_the_checker_sees_slow_marks_and_missing_tests(tmp_path: Path) -> None:
    """The reader above on a file of known marks (so a pass of the check means something)."""
    f = tmp_path / "test_x.py"
    f.write_text(
        "import pytest\n\n@pytest.mark.slow\ndef test_a():\n    pass\n\n"
        "@pytest.mark.parametrize('x', [1])\ndef test_b(x):\n    pass\n"
    )
    assert _marks_of(f) == {"test_a": {"slow"}, "test_b": set()}
    f.write_text(
        "import pytest\npytestmark = [pytest.mark.slow]\n\ndef test_c():\n    pass\n\n"
        "@pytest.mark.bench\ndef test_d():\n    pass\n"
    )
    assert _marks_of(f) == {"test_c": {"slow"}, "test_d": {"slow", "bench"}}
    assert ci_runs_slow_tests()  # today's .ci/run and Makefile
