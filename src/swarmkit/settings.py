"""The settings convention shared by every step: declare a setting once; the CLI, the config schema, the
workflow's rule arguments and the range checks all derive from that declaration.

A step's ``Settings`` is a frozen dataclass whose fields are declared with :func:`setting`::

    @dataclass(frozen=True)
    class Settings:
        epochs: int = setting(10, "passes over each training run before the next", config="model1.epochs",
                              minimum=1)
        lr: float | None = setting(None, "Adam learning rate (None: the case's, Table 1)", config="model1.lr",
                                   exclusive_minimum=0)

- ``default`` is the one default of the setting, everywhere: the library, the CLI (``--epochs``, built by
  :func:`add_settings_arguments`) and the workflow, whose config schema
  ``workflow/schemas/config.schema.yaml`` is generated from these fields (``swarmkit config-schema``,
  :mod:`swarmkit.workflow_config`; a test fails when the committed file is stale).
- ``config`` is the dotted path of the setting in the workflow config (``None``: not a workflow setting,
  e.g. it comes from a wildcard). A segment ``{case}`` or ``{dataset}`` stands for the configured case or
  dataset: ``datasets.{dataset}.runs``; ``case_overrides.{case}.duration`` (the case module's value unless the
  config overrides it); a last segment ``{case}`` is a per-case setting, one number or a mapping
  case -> number (``evolution.generations.{case}``).
- ``minimum``/``maximum``/``exclusive_minimum``/``exclusive_maximum`` (and ``choices``) are the setting's
  range, declared once: the schema's bounds, and :func:`check_settings` for a Settings class that validates
  itself (``EvolutionSettings``). For a tuple they bound every item.
- ``None`` as a default means "the case's own value" (the case module holds that default) unless the help
  says otherwise ("(None: ...)").

Why not argparse defaults, ``.get(key, default)`` in the rules or a hand-written schema: those are second
and third copies of the same number, and they drifted apart (``model1.epochs`` was 1 in the rule and 10 in the
library).
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import types
import typing
from collections.abc import Callable, Mapping, Sequence
from typing import Any

_META = "swarmkit"
#: The range keywords of :func:`setting`, with their JSON-schema names and how they read in a message.
BOUNDS = {
    "minimum": ("minimum", ">="),
    "maximum": ("maximum", "<="),
    "exclusive_minimum": ("exclusiveMinimum", ">"),
    "exclusive_maximum": ("exclusiveMaximum", "<"),
}


def setting(
    default: Any,
    help: str,
    *,
    config: str | None = None,
    flag: str | None = None,
    choices: Sequence[Any] | None = None,
    metavar: str | None = None,
    cli: bool = True,
    minimum: float | None = None,
    maximum: float | None = None,
    exclusive_minimum: float | None = None,
    exclusive_maximum: float | None = None,
    parse: Callable[[str], Any] | None = None,
    show: Callable[[Any], str] | None = None,
) -> Any:
    """A dataclass field carrying one setting's default, help text, range and workflow config path.

    Args:
        default: the setting's only default (immutable: use a tuple, not a list).
        help: one line for ``--help`` and the schema's description (the default is appended for --help).
        config: dotted path in the workflow config (``"model1.epochs"``), or None.
        flag: the CLI option (default ``--`` + the field name with ``_`` -> ``-``).
        choices: allowed values (argparse, the schema's ``enum``, :func:`check_settings`).
        metavar: argparse metavar.
        cli: False for settings that are not options of the step's command (the workflow reads them).
        minimum, maximum, exclusive_minimum, exclusive_maximum: the range (of every item, for a tuple).
        parse: the CLI's parser of the option's one word (argparse ``type``), for a value written in one
            word that is not the type's own (``--robots 10-19``).
        show: the inverse of ``parse``: the value as that word (the workflow's rule arguments).
    """
    if isinstance(default, (list, dict, set)):
        raise TypeError(f"setting default must be immutable, got {type(default).__name__}")
    if (parse is None) != (show is None):
        raise TypeError("setting(): give both parse and show, or neither")
    meta = {
        "help": help,
        "config": config,
        "flag": flag,
        "choices": None if choices is None else tuple(choices),
        "metavar": metavar,
        "cli": cli,
        "minimum": minimum,
        "maximum": maximum,
        "exclusive_minimum": exclusive_minimum,
        "exclusive_maximum": exclusive_maximum,
        "parse": parse,
        "show": show,
    }
    return dataclasses.field(default=default, metadata={_META: meta})


def same_as(settings_cls: type, name: str) -> Any:
    """A field declared as ``settings_cls``'s field ``name`` (same default, help, config path, range): a
    second Settings class that takes the same setting (Model 1's recipe in ``train-model1-members``) without
    a second declaration of it."""
    by_name = {f.name: f for f in dataclasses.fields(settings_cls)}
    if name not in by_name:
        raise TypeError(f"{settings_cls.__name__} has no setting {name!r}")
    f = by_name[name]
    return dataclasses.field(default=f.default, metadata=f.metadata)


def meta_of(f: dataclasses.Field) -> dict[str, Any]:
    """The :func:`setting` metadata of a dataclass field (a TypeError for a field declared otherwise)."""
    if _META not in f.metadata:
        raise TypeError(f"field {f.name!r} is not declared with swarmkit.settings.setting()")
    return f.metadata[_META]


_meta = meta_of


def is_settings_class(obj: Any) -> bool:
    """A dataclass with at least one field, every field declared with :func:`setting`."""
    return (
        isinstance(obj, type)
        and dataclasses.is_dataclass(obj)
        and bool(dataclasses.fields(obj))
        and all(_META in f.metadata for f in dataclasses.fields(obj))
    )


def base_type(tp: Any) -> tuple[Any, bool, int | None]:
    """The scalar type of a setting's annotation, whether it is a tuple of that type, and the tuple's fixed
    length (``tuple[int, int]``: 2; ``tuple[str, ...]``: None)."""
    origin = typing.get_origin(tp)
    if origin in (typing.Union, types.UnionType):
        args = [a for a in typing.get_args(tp) if a is not type(None)]
        if len(args) != 1:
            raise TypeError(f"unsupported setting type {tp!r}")
        return base_type(args[0])
    if origin is tuple:
        args = typing.get_args(tp)
        items = [a for a in args if a is not Ellipsis]
        if len(set(items)) > 1:
            raise TypeError(f"unsupported setting type {tp!r} (a tuple's items must have one type)")
        return (items[0] if items else str), True, (None if Ellipsis in args or not args else len(args))
    if origin is typing.Literal:
        return type(typing.get_args(tp)[0]), False, None
    return tp, False, None


def _base_type(tp: Any) -> tuple[Any, bool]:
    scalar, many, _ = base_type(tp)
    return scalar, many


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
        if default is None:
            shown: Any = "the case's"
        elif meta["show"] is not None:
            shown = meta["show"](default)
        else:
            shown = " ".join(map(str, default)) if many else default
        # A None default that does not mean "the case's" says what it means in its help ("(None: ...)").
        explained = default is None and "(None:" in meta["help"]
        help_text = meta["help"] if explained else f"{meta['help']} (default: {shown})"
        # argparse %-formats help strings: a literal "%" in a setting's help must reach it as "%%"
        kwargs: dict[str, Any] = {"dest": f.name, "default": None, "help": help_text.replace("%", "%%")}
        if meta["metavar"]:
            kwargs["metavar"] = meta["metavar"]
        if meta["choices"] is not None:
            kwargs["choices"] = list(meta["choices"])
        if meta["parse"] is not None:
            kwargs["type"] = meta["parse"]
        elif tp is bool:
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


def settings_argv(settings_cls: type, values: Mapping[str, Any]) -> list[str]:
    """The command-line words that give ``values`` (field name -> value) to ``settings_cls``'s command, in
    field order: what :func:`add_settings_arguments` parses back into the same values. A None value is left
    out (the setting's default applies); a field that is not an option of the command is an error."""
    fields = {f.name: f for f in dataclasses.fields(settings_cls)}
    unknown = sorted(set(values) - set(fields))
    if unknown:
        raise TypeError(f"{settings_cls.__name__} has no setting(s) {', '.join(unknown)}")
    hints = typing.get_type_hints(settings_cls)
    words: list[str] = []
    for name, f in fields.items():
        if name not in values or values[name] is None:
            continue
        meta, value = _meta(f), values[name]
        if not meta["cli"]:
            raise TypeError(f"{settings_cls.__name__}.{name} is not an option of the command (cli=False)")
        flag = flag_of(f)
        tp, many = _base_type(hints[name])
        if meta["show"] is not None:
            words += [flag, meta["show"](value)]
        elif tp is bool:
            words.append(flag if value else "--no-" + flag[2:])
        elif many:
            words += [flag, *map(str, value)]
        else:
            words += [flag, str(value)]
    return words


def config_defaults(settings_cls: type) -> dict[str, Any]:
    """``{config path: default}`` of every field of ``settings_cls`` that is a workflow setting."""
    return {
        _meta(f)["config"]: f.default
        for f in dataclasses.fields(settings_cls)
        if _meta(f)["config"] is not None
    }


def range_text(meta: Mapping[str, Any]) -> str:
    """The declared bounds as words (``">= 1"``, ``"> 0 and < 1"``; empty without bounds)."""
    return " and ".join(f"{op} {meta[key]:g}" for key, (_, op) in BOUNDS.items() if meta[key] is not None)


def _in_range(value: float, meta: Mapping[str, Any]) -> bool:
    checks = {
        "minimum": lambda b: value >= b,
        "maximum": lambda b: value <= b,
        "exclusive_minimum": lambda b: value > b,
        "exclusive_maximum": lambda b: value < b,
    }
    return all(meta[key] is None or ok(meta[key]) for key, ok in checks.items())


def _kind_ok(value: Any, tp: Any) -> bool:
    import numbers

    if tp is bool:
        return isinstance(value, bool)
    if tp is int:
        return isinstance(value, numbers.Integral) and not isinstance(value, bool)
    if tp is float:
        return isinstance(value, numbers.Real) and not isinstance(value, bool) and math.isfinite(float(value))
    return isinstance(value, tp)


_KIND = {int: "an integer", float: "a number", str: "a string", bool: "true or false"}


def check_settings(obj: Any, what: str = "setting") -> None:
    """A :class:`~swarmkit.errors.SwarmkitError` naming the first field of the Settings object ``obj`` whose
    value is not of its type, not one of its ``choices`` or out of its declared range. None passes where the
    annotation allows it (``float | None``: "the case's")."""
    from swarmkit.errors import SwarmkitError

    hints = typing.get_type_hints(type(obj))
    for f in dataclasses.fields(obj):
        meta, value = _meta(f), getattr(obj, f.name)
        if value is None and type(None) in typing.get_args(hints[f.name]):
            continue
        tp, many, length = base_type(hints[f.name])
        items = value if many and isinstance(value, tuple) else (value,)
        expected = _KIND.get(tp, f"a {tp.__name__}")
        if meta["choices"] is not None:
            expected = f"one of {', '.join(map(str, meta['choices']))}"
        elif range_text(meta):
            expected += " " + range_text(meta)
        if many:
            size = f"{length} " if length else ""
            expected = f"a tuple of {size}items, each {expected}"
        ok = (not many or (isinstance(value, tuple) and (length is None or len(value) == length))) and all(
            _kind_ok(v, tp)
            and (meta["choices"] is None or v in meta["choices"])
            and (tp not in (int, float) or _in_range(float(v), meta))
            for v in items
        )
        if not ok:
            raise SwarmkitError(f"{what} {f.name}={value!r}: expected {expected}")
