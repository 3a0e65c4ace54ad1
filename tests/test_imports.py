"""The import graph of ``src/`` and ``benchmarks/``: no cycles, and the core never reaches up into ``steps``.

Why a test: the layout (docs/architecture.md, "Module map") is a stack -- the core stages (``model1``,
``optimize``, ``verify``...) take arrays and objects, ``steps`` reads and writes their files, ``commands``
and ``cli`` parse arguments. An import that goes the wrong way, or two modules that import each other, is
invisible in review and makes a module impossible to use, test or move on its own. The graph is built with
the standard library (:mod:`ast`) from every ``import`` in the source, at module level or inside a function;
imports under ``if TYPE_CHECKING:`` are annotations only and do not count.
"""

from __future__ import annotations

import ast
import re
from collections.abc import Iterator
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT / "src"
#: The layers allowed to import ``swarmkit.steps``: the steps themselves, the CLI's commands and the CLI, the
#: workflow's view of the steps (``swarmkit.workflow_config``: the config schema and the rules' arguments
#: from every step's Settings), and the ETA's calibration (``swarmkit.eta.calibrate``, layer 1 with the rest
#: of eta but its progress record: it times the steps' own functions).
ABOVE_STEPS = (
    "swarmkit.steps",
    "swarmkit.commands",
    "swarmkit.cli",
    "swarmkit.workflow_config",
    "swarmkit.eta.calibrate",
)


def _module_name(path: Path, base: Path) -> str:
    parts = list(path.relative_to(base).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _imports(tree: ast.AST, modules: set[str]) -> Iterator[str]:
    """Every imported module (``from a.b import c``: ``a.b.c`` where that is a module, else ``a.b``),
    TYPE_CHECKING aside."""
    for node in ast.iter_child_nodes(tree):
        if isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test):
            continue
        if isinstance(node, ast.Import):
            yield from (alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            for alias in node.names:
                sub = f"{node.module}.{alias.name}"
                yield sub if sub in modules else node.module
        yield from _imports(node, modules)


def import_graph(base: Path) -> dict[str, set[str]]:
    """``{module: modules of this tree it imports}`` for every ``.py`` file below ``base``."""
    files = {_module_name(p, base): p for p in base.rglob("*.py") if "__pycache__" not in p.parts}
    graph: dict[str, set[str]] = {}
    for name, path in files.items():
        tree = ast.parse(path.read_text(encoding="utf-8"), str(path))
        # A module's own packages are being imported already when it runs (Python imports the parents
        # first), so naming one (``from swarmkit.data import schemas`` in swarmkit.data.io) is no edge.
        parents = {name.rsplit(".", k)[0] for k in range(1, name.count(".") + 1)}
        graph[name] = {d for d in _imports(tree, set(files)) if d in files and d != name and d not in parents}
    return graph


def cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan's algorithm, iterative)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found: list[list[str]] = []
    counter = 0
    for root in sorted(graph):
        if root in index:
            continue
        work = [(root, iter(sorted(graph[root])))]
        index[root] = low[root] = counter
        counter += 1
        stack.append(root)
        on_stack.add(root)
        while work:
            node, children = work[-1]
            child = next(children, None)
            if child is not None:
                if child not in index:
                    index[child] = low[child] = counter
                    counter += 1
                    stack.append(child)
                    on_stack.add(child)
                    work.append((child, iter(sorted(graph[child]))))
                elif child in on_stack:
                    low[node] = min(low[node], index[child])
                continue
            work.pop()
            if work:
                low[work[-1][0]] = min(low[work[-1][0]], low[node])
            if low[node] == index[node]:
                component = []
                while True:
                    member = stack.pop()
                    on_stack.discard(member)
                    component.append(member)
                    if member == node:
                        break
                if len(component) > 1:
                    found.append(sorted(component))
    return found


def test_the_cycle_finder_finds_a_cycle() -> None:
    """The check is live: a two-module and a three-module cycle are found, a chain is not."""
    graph = {"a": {"b"}, "b": {"a"}, "c": {"d"}, "d": {"e"}, "e": {"c"}, "f": {"a"}, "g": set()}
    assert sorted(cycles(graph)) == [["a", "b"], ["c", "d", "e"]]
    assert cycles({"a": {"b"}, "b": {"c"}, "c": set()}) == []


def test_the_package_has_no_import_cycle() -> None:
    assert cycles(import_graph(SRC)) == []


def test_the_benchmarks_have_no_import_cycle() -> None:
    assert cycles(import_graph(ROOT / "benchmarks")) == []


def test_no_core_module_imports_steps() -> None:
    graph = import_graph(SRC)
    assert "swarmkit.steps.simulate" in graph  # the graph is the package's
    wrong = sorted(
        f"{module} -> {target}"
        for module, targets in graph.items()
        if not module.startswith(ABOVE_STEPS)
        for target in targets
        if target.startswith("swarmkit.steps")
    )
    assert wrong == []


def test_the_simulator_imports_no_case_registry() -> None:
    """The simulator knows cases by their type only (sim/case.py), never the registry or the paper's case
    modules: a pickled case is rebuilt by the registry itself (copyreg), not by the engine."""
    graph = import_graph(SRC)
    assert "swarmkit.sim.case" in graph
    wrong = sorted(
        f"{module} -> {target}"
        for module, targets in graph.items()
        if module.startswith("swarmkit.sim")
        for target in targets
        if target.startswith("swarmkit.cases") or target.startswith("swarmkit.controllers")
    )
    assert wrong == []


#: The module map: the section of docs/architecture.md that names every module and its layer.
ARCHITECTURE = ROOT / "docs" / "architecture.md"


def module_layers(text: str) -> dict[str, int]:
    """``{swarmkit.dotted.module: layer}`` from the module map's text.

    The section is cut at its ``**N.`` headings; a path in backticks (``data/io.py``, ``cli.py``) names that
    module, and a table row whose first cell is ``pkg/`` names the package and, by a bare ``mod.py``,
    ``pkg/mod.py``.
    """
    section = text.split("## Module map", 1)[1].split("\n## ", 1)[0]
    layers: dict[str, int] = {}
    duplicates: list[str] = []
    for match in re.finditer(r"^\*\*(\d+)\.(.*?)(?=^\*\*\d+\.|\Z)", section, flags=re.S | re.M):
        layer = int(match.group(1))
        for line in match.group(2).splitlines():
            package = re.match(r"\|\s*`([a-z_0-9]+)/`\s*\|", line)
            if package:  # a package's row names its __init__ too
                layers.setdefault(f"swarmkit.{package.group(1)}", layer)
            for path in re.findall(r"`([a-z_0-9/]+\.py)`", line):
                if package and "/" not in path:
                    path = f"{package.group(1)}/{path}"
                name = "swarmkit." + path[: -len(".py")].replace("/", ".")
                name = name.removesuffix(".__init__")
                if name in layers and not (package and name == f"swarmkit.{package.group(1)}"):
                    duplicates.append(name)
                layers[name] = layer
    assert duplicates == [], f"named twice in the module map: {duplicates}"
    return layers


def test_the_module_map_reader_reads_layers_and_package_rows() -> None:
    text = (
        "## Module map\n\n**1. Top**\n\n| `cli.py` | x |\n\n**2. Below** `steps/a.py`\n\n"
        "| `data/` | `io.py` writers; `__init__.py` |\n| the rest | `policy.py` |\n\n## Next\n`x.py`\n"
    )
    assert module_layers(text) == {
        "swarmkit.cli": 1,
        "swarmkit.steps.a": 2,
        "swarmkit.data.io": 2,
        "swarmkit.data": 2,
        "swarmkit.policy": 2,
    }


def test_every_module_is_in_the_module_map() -> None:
    layers = module_layers(ARCHITECTURE.read_text(encoding="utf-8"))
    modules = set(import_graph(SRC))
    assert sorted(modules - set(layers)) == [], "modules missing from docs/architecture.md's module map"
    assert sorted(set(layers) - modules) == [], "the module map names modules that do not exist"


def test_imports_go_down_the_module_map() -> None:
    """An import goes to the same layer or a lower one (a higher number), never up."""
    layers = module_layers(ARCHITECTURE.read_text(encoding="utf-8"))
    graph = import_graph(SRC)
    up = sorted(
        f"{module} (layer {layers[module]}) -> {target} (layer {layers[target]})"
        for module, targets in graph.items()
        for target in targets
        if module in layers and target in layers and layers[target] < layers[module]
    )
    assert up == []
