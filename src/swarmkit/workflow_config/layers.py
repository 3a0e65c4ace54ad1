"""The config a run uses, layer by layer: which file each value came from, and the start-up check.

Snakemake reads the Snakefile's ``configfile: "config/config.yaml"`` and then updates it, key by key and
mappings recursively, with every ``--configfile`` (and ``--config KEY=VALUE``): a given file *layers on*
config/config.yaml, it does not replace it (a user's file that leaves out ``datasets.vs4`` still gets the
paper's VS4). The schema's defaults then fill what no file sets. :func:`read_layers` and
:func:`merge_layers` rebuild that here, keeping for every key the layer that set it last, so that an error
names the file its key came from and ``swarmkit config show`` can mark each value.

:func:`check_at_start_up` is what workflow/rules/common.smk runs before the DAG is built: the schema, the
case modules, and every name the config refers to, one line per problem (:mod:`.problems`).
"""

from __future__ import annotations

import copy
import sys
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from swarmkit.errors import SwarmkitError

#: The Snakefile's own config file (its ``configfile:``), relative to the working directory.
WORKFLOW_CONFIG = "config/config.yaml"
#: The origin of a value no file sets.
DEFAULT = "default"


@dataclass
class Layer:
    """One config source: its name as shown (a file's path, ``--config``) and its mapping."""

    name: str
    data: dict[str, Any] = field(default_factory=dict)


def shown(path: str | Path, base: Path | None = None) -> str:
    """A file's path as a user would type it: relative to ``base`` (the working directory) when inside it."""
    p = Path(path)
    base = Path.cwd() if base is None else base
    try:
        return p.resolve().relative_to(base.resolve()).as_posix()
    except ValueError:
        return str(p)


def read_layer(path: str | Path, name: str | None = None) -> Layer:
    """A YAML config file as a layer; a SwarmkitError naming the file for a missing or bad one."""
    import yaml

    p = Path(path)
    label = name or shown(p)
    try:
        doc = yaml.safe_load(p.read_text(encoding="utf-8"))
    except OSError as exc:
        raise SwarmkitError(f"config file {label}: {exc.strerror}") from None
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        at = f", line {mark.line + 1}" if mark is not None else ""
        raise SwarmkitError(f"config file {label}{at}: not YAML ({getattr(exc, 'problem', exc)})") from None
    if doc is None:
        doc = {}
    if not isinstance(doc, dict):
        raise SwarmkitError(f"config file {label}: expected a mapping of keys, found {type(doc).__name__}")
    return Layer(label, doc)


def read_layers(
    given: Sequence[str | Path] = (),
    *,
    base: Path | None = None,
    cli_config: Mapping[str, Any] | None = None,
    replace: bool = False,
) -> list[Layer]:
    """The layers snakemake reads in ``base`` (default: the working directory): config/config.yaml when it
    exists (and ``replace``, snakemake's ``--replace-workflow-config``, is not set), then each given file,
    then ``--config`` values."""
    base = Path.cwd() if base is None else base
    layers = []
    workflow_file = base / WORKFLOW_CONFIG
    if not given and not workflow_file.is_file():
        raise SwarmkitError(f"config file {workflow_file}: does not exist; pass --configfile FILE")
    if workflow_file.is_file() and not (replace and given):
        layers.append(read_layer(workflow_file, WORKFLOW_CONFIG))
    for g in given:
        p = Path(g) if Path(g).is_absolute() else base / g
        if p.resolve() == workflow_file.resolve():
            continue
        layers.append(read_layer(p, shown(p, base)))
    if cli_config:
        layers.append(Layer("--config", dict(cli_config)))
    return layers


def merge_layers(layers: Sequence[Layer]) -> tuple[dict[str, Any], dict[tuple, str]]:
    """The merged config (later layers update earlier ones key by key, mappings recursively, as snakemake)
    and ``{key path: layer name}`` of every key a layer set (a mapping's own path too)."""
    merged: dict[str, Any] = {}
    origins: dict[tuple, str] = {}

    def walk(into: dict[str, Any], update: Mapping[str, Any], prefix: tuple, name: str) -> None:
        for key, value in update.items():
            path = (*prefix, key)
            origins[path] = name
            if isinstance(value, Mapping) and isinstance(into.get(key), Mapping):
                walk(into[key], value, path, name)
            else:
                into[key] = copy.deepcopy(value)
                for old in [p for p in origins if len(p) > len(path) and p[: len(path)] == path]:
                    del origins[old]
                if isinstance(value, Mapping):
                    mark(value, path, name)

    def mark(value: Mapping[str, Any], prefix: tuple, name: str) -> None:
        for key, sub in value.items():
            origins[(*prefix, key)] = name
            if isinstance(sub, Mapping):
                mark(sub, (*prefix, key), name)

    for layer in layers:
        walk(merged, layer.data, (), layer.name)
    return merged, origins


def origin_of(origins: Mapping[tuple, str], path: Sequence[Any]) -> str:
    """The layer that set ``path`` or the nearest mapping above it ('' when none did: a default, a missing
    key)."""
    path = tuple(p for p in path if not isinstance(p, int))
    while path:
        if path in origins:
            return origins[path]
        path = path[:-1]
    return ""


def snakemake_layers(workflow: Any) -> list[Layer]:
    """The layers of a running Snakemake ``workflow`` object: config/config.yaml, each ``--configfile``
    (absolute paths in its settings), then ``--config`` values."""
    settings = workflow.config_settings
    given = [Path(p) for p in settings.configfiles]
    return read_layers(
        given,
        cli_config=dict(settings.config) if settings.config else None,
        replace=bool(getattr(settings, "replace_workflow_config", False)),
    )


def check_at_start_up(config: dict[str, Any], layers: Sequence[Layer], schema: Mapping[str, Any]) -> None:
    """Validate the workflow's ``config`` in place (the schema's defaults filled in, as
    ``snakemake.utils.validate(..., set_default=True)``), load its case modules, and check every name it
    refers to; on any problem print one line each to stderr and exit with status 1, before any job.

    Why exit and not raise: Snakemake prints an exception raised in a Snakefile with its type, the file and
    line of common.smk and a traceback, around the message; the user needs the lines, not where they were
    found."""
    from swarmkit.cases import CASES, load_case_modules
    from swarmkit.workflow_config.config import validate_config
    from swarmkit.workflow_config.problems import ConfigError, name_problems, problem_line

    _, origins = merge_layers(layers)

    def origin(path: tuple) -> str:
        return origin_of(origins, path)

    problems: list[str] = []
    try:
        validated = validate_config(config, schema, origin=origin)
    except ConfigError as err:
        problems = err.problems
    else:
        config.clear()
        config.update(validated)
        for i, module in enumerate(config.get("case_modules", [])):
            try:
                load_case_modules([module])
            except SwarmkitError as err:
                problems.append(problem_line(["case_modules", i], str(err), origin))
        if not problems:
            problems = name_problems(config, CASES, origin)
    if problems:
        count = f"{len(problems)} problem{'s' if len(problems) != 1 else ''}"
        sources = ", then ".join(layer.name for layer in layers) or "no config file"
        print("\n".join(problems), file=sys.stderr)
        print(
            f"config: {count} (read {sources}; `swarmkit config show` prints the merged config)",
            file=sys.stderr,
        )
        raise SystemExit(1)


__all__ = [
    "DEFAULT",
    "WORKFLOW_CONFIG",
    "Layer",
    "check_at_start_up",
    "merge_layers",
    "origin_of",
    "read_layer",
    "read_layers",
    "shown",
    "snakemake_layers",
]
