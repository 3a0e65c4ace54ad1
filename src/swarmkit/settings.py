"""The settings convention shared by every step: declare a setting once, derive the CLI and the schema test.

A step's ``Settings`` is a frozen dataclass whose fields are declared with :func:`setting`::

    @dataclass(frozen=True)
    class Settings:
        epochs: int = setting(10, "passes over each training run before the next", config="model1.epochs")
        lr: float | None = setting(None, "Adam learning rate (default: the case's, Table 1)",
                                   config="model1.lr")

- ``default`` is the one default of the setting, everywhere: the library, the CLI (``--epochs``, built by
  :func:`add_settings_arguments`) and the workflow (the schema's ``default`` must equal it: the test
  ``tests/test_settings.py`` walks :func:`config_defaults` of every step).
- ``config`` is the dotted path of the setting in ``config/config.yaml`` (``None``: not a workflow setting,
  e.g. it comes from a case module or a wildcard). A path may contain ``{case}`` for per-case mappings.
- ``None`` as a default means "the case's own value" (the case module holds that default).

Why not argparse defaults or ``.get(key, default)`` in the rules: those are second and third copies of the
same number, and they drifted apart (``model1.epochs`` was 1 in the rule and 10 in the library).
"""

from __future__ import annotations

import argparse
import dataclasses
import types
import typing
from collections.abc import Sequence
from typing import Any

_META = "swarmkit"


def setting(
    default: Any,
    help: str,
    *,
    config: str | None = None,
    flag: str | None = None,
    choices: Sequence[Any] | None = None,
    metavar: str | None = None,
    cli: bool = True,
) -> Any:
    """A dataclass field carrying one setting's default, help text and workflow config path.

    Args:
        default: the setting's only default (immutable: use a tuple, not a list).
        help: one line for ``--help`` (the default is appended automatically).
        config: dotted path in the workflow config (``"model1.epochs"``), or None.
        flag: the CLI option (default ``--`` + the field name with ``_`` -> ``-``).
        choices: allowed values, checked by argparse.
        metavar: argparse metavar.
        cli: False for settings that are not exposed as CLI options.
    """
    if isinstance(default, (list, dict, set)):
        raise TypeError(f"setting default must be immutable, got {type(default).__name__}")
    meta = {"help": help, "config": config, "flag": flag, "choices": choices, "metavar": metavar, "cli": cli}
    return dataclasses.field(default=default, metadata={_META: meta})


def _meta(f: dataclasses.Field) -> dict[str, Any]:
    if _META not in f.metadata:
        raise TypeError(f"field {f.name!r} is not declared with swarmkit.settings.setting()")
    return f.metadata[_META]


def _base_type(tp: Any) -> tuple[Any, bool]:
    """The scalar type of an annotation and whether it is a tuple of that type (``tuple[int, ...]``)."""
    origin = typing.get_origin(tp)
    if origin in (typing.Union, types.UnionType):
        args = [a for a in typing.get_args(tp) if a is not type(None)]
        if len(args) != 1:
            raise TypeError(f"unsupported setting type {tp!r}")
        return _base_type(args[0])
    if origin is tuple:
        args = [a for a in typing.get_args(tp) if a is not Ellipsis]
        return (args[0] if args else str), True
    if typing.get_origin(tp) is typing.Literal:
        return type(typing.get_args(tp)[0]), False
    return tp, False


def flag_of(f: dataclasses.Field) -> str:
    return _meta(f)["flag"] or "--" + f.name.replace("_", "-")


def add_settings_arguments(
    parser: argparse.ArgumentParser, settings_cls: type, *, skip: Sequence[str] = ()
) -> None:
    """Add one ``--option`` per field of ``settings_cls`` (the argparse default is None: "not given")."""
    hints = typing.get_type_hints(settings_cls)
    for f in dataclasses.fields(settings_cls):
        meta = _meta(f)
        if f.name in skip or not meta["cli"]:
            continue
        tp, many = _base_type(hints[f.name])
        default = f.default
        shown = "the case's" if default is None else (" ".join(map(str, default)) if many else default)
        # A None default that does not mean "the case's" says what it means in its help ("(None: ...)").
        explained = default is None and "(None:" in meta["help"]
        help_text = meta["help"] if explained else f"{meta['help']} (default: {shown})"
        kwargs: dict[str, Any] = {"dest": f.name, "default": None, "help": help_text}
        if meta["metavar"]:
            kwargs["metavar"] = meta["metavar"]
        if meta["choices"] is not None:
            kwargs["choices"] = list(meta["choices"])
        if tp is bool:
            kwargs["action"] = argparse.BooleanOptionalAction
        else:
            kwargs["type"] = tp
            if many:
                kwargs["nargs"] = "+"
        parser.add_argument(flag_of(f), **kwargs)


def settings_from_args(settings_cls: type, args: argparse.Namespace, **fixed: Any) -> Any:
    """A ``settings_cls`` from parsed arguments: given options override the defaults; ``fixed`` wins."""
    values: dict[str, Any] = {}
    for f in dataclasses.fields(settings_cls):
        v = getattr(args, f.name, None)
        if v is not None:
            values[f.name] = tuple(v) if isinstance(v, list) else v
    values.update(fixed)
    return settings_cls(**values)


def config_defaults(settings_cls: type) -> dict[str, Any]:
    """``{config path: default}`` of every field of ``settings_cls`` that is a workflow setting."""
    return {
        _meta(f)["config"]: f.default
        for f in dataclasses.fields(settings_cls)
        if _meta(f)["config"] is not None
    }
