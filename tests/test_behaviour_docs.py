"""The behaviour API's docs cannot go stale: the generated reference matches the code, every public name has
a docstring, and every Python example of docs/own-task.md runs and compiles (swarmkit.sim.codegen)."""

from __future__ import annotations

import re
import sys
import types
from pathlib import Path

import pytest

from swarmkit.sim import api_reference
from swarmkit.sim.behaviour import Behaviour, Fitness
from swarmkit.sim.codegen import compile_behaviour, compile_fitness

DOCS = Path(__file__).resolve().parents[1] / "docs"


def test_the_committed_reference_is_the_generated_one() -> None:
    committed = (DOCS / "behaviour-reference.md").read_text()
    assert committed == api_reference.render(), (
        "docs/behaviour-reference.md is stale: "
        "python -m swarmkit.sim.api_reference > docs/behaviour-reference.md"
    )


def test_every_public_name_has_a_docstring() -> None:
    assert api_reference.missing_docstrings() == []


def test_a_public_name_without_a_docstring_is_found(monkeypatch: pytest.MonkeyPatch) -> None:
    from swarmkit.sim import behaviour as BH

    def bare(x):
        return x

    monkeypatch.setattr(BH, "bare", bare, raising=False)
    monkeypatch.setattr(BH, "__all__", [*BH.__all__, "bare"])
    assert api_reference.missing_docstrings() == ["bare"]


def _examples() -> list[str]:
    text = (DOCS / "own-task.md").read_text()
    return re.findall(r"```python\n(.*?)```", text, flags=re.S)


@pytest.mark.parametrize("k", range(len(_examples())))
def test_every_python_example_of_the_guide_runs_and_compiles(k: int, tmp_path: Path) -> None:
    # a real file: the composer reads each part's source, as it does a user's module
    path = tmp_path / f"own_task_example_{k}.py"
    path.write_text(_examples()[k])
    module = types.ModuleType(path.stem)
    module.__file__ = str(path)
    sys.modules[path.stem] = module
    try:
        exec(compile(path.read_text(), str(path), "exec"), module.__dict__)
        made = [v for v in vars(module).values() if isinstance(v, Behaviour | Fitness)]
        behaviours = [v for v in made if isinstance(v, Behaviour)]
        if not behaviours:  # a fitness alone (level 2): bound to the controller the guide names
            from swarmkit.controllers.aggregation import AGGREGATION

            behaviours = [AGGREGATION]
        for b in behaviours:
            assert compile_behaviour(b).name == b.name  # the parts rewritten and the module generated
            for f in (v for v in made if isinstance(v, Fitness)):
                assert compile_fitness(f, b).name == f.name
    finally:
        del sys.modules[path.stem]
