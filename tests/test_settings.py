"""One default per setting: every schema default equals the default of its ``steps.<step>.Settings`` field.

``swarmkit.settings.config_defaults`` gives, per settings dataclass, ``{config path: default}``; this test
finds each path in ``workflow/schemas/config.schema.yaml`` (following ``$ref``; a ``{case}``/``{dataset}``
segment stands for every entry of a mapping) and compares. A path the schema does not know fails (a setting
declared for a key that does not exist); a schema default that no Settings field declares fails too, except
under the prefixes of steps modules not present on this branch (skipped, named in the message).
"""

from __future__ import annotations

import dataclasses
import importlib
import pkgutil
from pathlib import Path
from typing import Any

import pytest
import yaml

import swarmkit.steps
from swarmkit.settings import _META, config_defaults

ROOT = Path(__file__).resolve().parents[1]
SCHEMA = yaml.safe_load((ROOT / "workflow/schemas/config.schema.yaml").read_text())
#: Config sections whose settings live in steps modules another branch adds (merged later).
PENDING: dict[str, str] = {}


def _steps_modules() -> list[Any]:
    names = [m.name for m in pkgutil.iter_modules(swarmkit.steps.__path__) if m.name != "base"]
    return [importlib.import_module(f"swarmkit.steps.{n}") for n in names]


def _settings_classes() -> list[type]:
    out = []
    for module in _steps_modules():
        for key, obj in vars(module).items():
            if (key == "Settings" or getattr(obj, "__module__", None) == module.__name__) and (
                isinstance(obj, type)
                and dataclasses.is_dataclass(obj)
                and dataclasses.fields(obj)
                and all(_META in f.metadata for f in dataclasses.fields(obj))
            ):
                out.append(obj)
    return out


def _resolve(node: dict) -> dict:
    while "$ref" in node:
        ref = node["$ref"]
        assert ref.startswith("#/"), ref
        target: Any = SCHEMA
        for key in ref[2:].split("/"):
            target = target[key]
        node = target
    return node


def _schema_nodes(path: str) -> list[tuple[str, dict]]:
    """Every schema node at dotted ``path`` (several where a segment is ``{placeholder}``)."""
    nodes = [("", SCHEMA)]
    for seg in path.split("."):
        nxt = []
        for where, node in nodes:
            node = _resolve(node)
            props = node.get("properties", {})
            if seg.startswith("{"):
                nxt += [(f"{where}.{k}", v) for k, v in props.items()]
                if isinstance(node.get("additionalProperties"), dict):
                    nxt.append((f"{where}.<any>", node["additionalProperties"]))
            elif seg in props:
                nxt.append((f"{where}.{seg}", props[seg]))
            elif isinstance(node.get("default"), dict) and seg in node["default"]:
                # a per-case mapping (inspect.threshold): its default names each entry
                nxt.append((f"{where}.{seg}", {"default": node["default"][seg]}))
        nodes = nxt
    return [(w.lstrip("."), _resolve(n)) for w, n in nodes]


def _schema_defaults(node: dict = SCHEMA, where: str = "") -> dict[str, Any]:
    """``{path: default}`` of every leaf default of the schema (objects' own ``{}`` defaults excluded)."""
    node = _resolve(node)
    out = {}
    for key, sub in node.get("properties", {}).items():
        sub = _resolve(sub)
        path = f"{where}.{key}".lstrip(".")
        if "default" in sub and sub.get("type") != "object":
            out[path] = sub["default"]
        out.update(_schema_defaults(sub, path))
    return out


def _normal(value: Any) -> Any:
    return list(value) if isinstance(value, tuple) else value


CLASSES = _settings_classes()


def test_every_steps_module_declares_settings() -> None:
    modules = {cls.__module__ for cls in CLASSES}
    assert {m.__name__ for m in _steps_modules()} <= modules


@pytest.mark.parametrize("cls", CLASSES, ids=lambda c: f"{c.__module__.rsplit('.', 1)[1]}.{c.__name__}")
def test_schema_default_equals_settings_default(cls: type) -> None:
    for path, default in config_defaults(cls).items():
        nodes = _schema_nodes(path)
        assert nodes, f"{cls.__module__}.{cls.__name__}: config path {path!r} is not in the schema"
        for where, node in nodes:
            if "default" in node:
                assert node["default"] == _normal(default), (
                    f"schema default of {where} is {node['default']!r}; "
                    f"{cls.__module__}.{cls.__name__} says {default!r}"
                )


def test_every_schema_default_has_a_settings_home() -> None:
    declared: set[str] = set()
    for cls in CLASSES:
        for path in config_defaults(cls):
            declared |= {where for where, _ in _schema_nodes(path)}
    pending = []
    for module, prefix in PENDING.items():
        try:
            importlib.import_module(module)
        except ImportError:
            pending.append(prefix)
    homeless = []
    for path, default in _schema_defaults().items():
        keys = [f"{path}.{k}" for k in default] if isinstance(default, dict) else [path]
        if not all(k in declared for k in keys) and not any(path.startswith(x) for x in pending):
            homeless.append(path)
    assert not homeless, f"schema defaults with no Settings field: {homeless} (pending: {pending})"
