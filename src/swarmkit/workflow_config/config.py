"""A workflow config read as the workflow reads it: merged, validated against the generated schema (its
defaults filled in), checked against the case modules, and turned into each rule's ``swarmkit`` arguments.
The schema itself: :mod:`swarmkit.workflow_config.schema`.
"""

from __future__ import annotations

import copy
import dataclasses
import functools
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

from swarmkit.errors import SwarmkitError
from swarmkit.settings import flag_of, meta_of, settings_argv
from swarmkit.workflow_config.schema import config_schema


# ------------------------------------------------------------------------------------------ the config
def merge_config(base: Mapping[str, Any], update: Mapping[str, Any]) -> dict[str, Any]:
    """``base`` updated by ``update`` key by key, mappings recursively (Snakemake's rule for a
    ``--configfile`` given over the Snakefile's ``configfile:``)."""
    out = copy.deepcopy(dict(base))
    for key, value in update.items():
        if isinstance(value, Mapping) and isinstance(out.get(key), Mapping):
            out[key] = merge_config(out[key], value)
        else:
            out[key] = copy.deepcopy(value)
    return out


def validate_config(
    config: Mapping[str, Any], schema: Mapping[str, Any] | None = None, origin: Any = None
) -> dict[str, Any]:
    """A copy of ``config`` checked against the schema with its defaults filled in, as the workflow's
    ``validate(config, schema, set_default=True)`` does; otherwise a
    :class:`~swarmkit.workflow_config.problems.ConfigError` with one line per problem, each naming the key
    (and, given ``origin``, a function from a key's path to its file, the file).

    Why not snakemake's ``validate``: its error prints the whole schema and config after the first line."""
    from jsonschema import Draft202012Validator, validators

    from swarmkit.workflow_config.problems import ConfigError, schema_problems

    schema = copy.deepcopy(dict(config_schema() if schema is None else schema))
    base = Draft202012Validator.VALIDATORS["properties"]

    def set_defaults(validator, properties, instance, sub):  # jsonschema's FAQ recipe, as Snakemake's
        if isinstance(instance, dict):
            for key, node in properties.items():
                if "default" in node:
                    instance.setdefault(key, copy.deepcopy(node["default"]))
        yield from base(validator, properties, instance, sub)

    checker = validators.extend(Draft202012Validator, {"properties": set_defaults})
    data = copy.deepcopy(dict(config))
    problems = schema_problems(data, schema, origin, validator=checker)
    if problems:
        raise ConfigError(problems)
    return data


def check_cases(config: Mapping[str, Any], known: Mapping[str, Any]) -> None:
    """The checks of a validated config that need the case modules, made at start-up before any job runs.

    ``known`` maps case names to case studies (:data:`swarmkit.cases.CASES`, after the config's
    ``case_modules`` are loaded). A ``ValueError`` with one line per problem, each naming the config key: a
    case that is not known (``cases``, ``case_overrides``, ``online.cases``, a per-case mapping's keys), or a
    controller parameter its case module does not have (``case_overrides.<case>.params``). A per-case
    mapping (``inspect.threshold``, ``evolution.generations``, ``benchmark.arena``) may leave a case out:
    that case takes its case module's value (:func:`config_value`). The workflow runs these through
    :func:`swarmkit.workflow_config.layers.check_at_start_up`, with the arenas.
    """
    from swarmkit.workflow_config.problems import case_problems

    problems = case_problems(config, known)
    if problems:
        raise ValueError("\n".join(problems))


def cross_case_partners(cases: Sequence[str], known: Mapping[str, Any]) -> dict[str, str]:
    """``{case: partner}`` for the cross-case curves of Fig. 4: each configured case's partner is the first
    other configured case with the same local-state space (the same ``state_labels``; the paper's B1 and
    B2). A case whose state space no other configured case shares has none."""
    out: dict[str, str] = {}
    for case in cases:
        labels = tuple(known[case].state_labels)
        partner = next((o for o in cases if o != case and tuple(known[o].state_labels) == labels), None)
        if partner is not None:
            out[case] = partner
    return out


def check_imports(config: Mapping[str, Any], known: Mapping[str, Any]) -> None:
    """The start-up checks of ``imports`` (workflow/rules/import.smk): a ``ValueError`` naming the key for an
    import of a case that is not configured, and for a data-only case (no controller) of ``cases`` whose
    datasets are not imported: nothing could make them (one line each)."""
    from swarmkit.workflow_config.problems import import_problems

    problems = import_problems(config, known)
    if problems:
        raise ValueError("\n".join(problems))


def import_table(config: Mapping[str, Any], case: str, dataset: str, key: str = "table") -> str | None:
    """The path of an imported dataset's table (``key``: ``table``, ``decisions`` or ``transitions``) from
    ``imports.<case>.<dataset>`` (a path, or a mapping with ``table``); None where it has none."""
    entry = config["imports"][case][dataset]
    if isinstance(entry, str):
        return entry if key == "table" else None
    return entry.get(key)


#: The imported dataset Model 2 is counted from (workflow/rules/model2.smk: the training set's transitions).
MODEL2_DATASET = "train"


def import_warnings(config: Mapping[str, Any]) -> list[str]:
    """One line per imported dataset that will leave Model 2 without transitions: ``imports.<case>.train``
    whose table has no ``action`` column (read from its header alone) and no ``decisions`` or
    ``transitions`` entry. The workflow prints them at start-up (workflow/rules/common.smk), before any job,
    instead of the model2 job stopping later. A table that is missing or unreadable gets no line (its import
    job names the problem)."""
    from swarmkit.data.importing import no_transitions_warning, table_columns
    from swarmkit.workflow_config.problems import key_path

    out = []
    for case, datasets in config.get("imports", {}).items():
        if MODEL2_DATASET not in datasets:
            continue
        table = import_table(config, case, MODEL2_DATASET)
        given = [import_table(config, case, MODEL2_DATASET, k) for k in ("decisions", "transitions")]
        if table is None or any(given):
            continue
        columns = table_columns(table)
        if columns is None or "action" in columns:
            continue
        key = key_path(["imports", case, MODEL2_DATASET])
        fix = (
            f"the model2 job of case {case} will stop: add `transitions: FILE` (counts) or `decisions: FILE` "
            f"to config key {key!r} (a mapping with `table: {table}`; docs/formats.md)"
        )
        out.append(f"warning: config key {key!r}: {no_transitions_warning(table, fix)}")
    return out


def load_config(paths: Iterable[str | Path]) -> dict[str, Any]:
    """The config files merged in order (later ones update earlier ones), validated, defaults filled; its
    ``case_modules`` loaded, as the workflow loads them at start-up
    (:func:`swarmkit.cases.load_case_modules`)."""
    import yaml

    merged: dict[str, Any] = {}
    for path in paths:
        try:
            doc = yaml.safe_load(Path(path).read_text(encoding="utf-8")) or {}
        except OSError as exc:
            raise SwarmkitError(f"config file {path}: {exc.strerror}") from None
        if not isinstance(doc, dict):
            raise SwarmkitError(f"config file {path}: expected a mapping of keys")
        merged = merge_config(merged, doc)
    config = validate_config(merged)
    if config.get("case_modules"):
        from swarmkit.cases import load_case_modules

        load_case_modules(config["case_modules"])
    return config


def case_value(config: Mapping[str, Any], case: str, key: str) -> Any:
    """A value the case module holds (``duration``, ``train_max_robots``, ``benchmark_robots``): the
    config's ``case_overrides.<case>.<key>``, else the case module's."""
    from swarmkit.cases import get_case

    override = config.get("case_overrides", {}).get(case, {})
    return override[key] if key in override else getattr(get_case(case), key)


@functools.cache
def _schema_default(path: str) -> Any:
    """The generated schema's default at a dotted config path (None: none)."""
    node: Any = config_schema()
    for seg in path.split("."):
        node = node.get("properties", {}).get(seg) if isinstance(node, Mapping) else None
        if node is None:
            return None
    return node.get("default")


def _case_fallback(prefix: str, case: str) -> Any:
    """The value of per-case setting ``prefix`` for a case its config leaves out: the schema's default for
    that case where it has one (``inspect.threshold``'s per-case defaults, when a config's own mapping
    names other cases only), else the case module's attribute the skeleton names
    (:func:`~swarmkit.workflow_config.schema.per_case_settings`), else None (the step reads the case module
    itself)."""
    from swarmkit.workflow_config.schema import per_case_settings

    default = _schema_default(prefix)
    if isinstance(default, Mapping) and case in default:
        return default[case]
    attr = per_case_settings().get(prefix)
    if attr is None:
        return None
    from swarmkit.cases import get_case

    return getattr(get_case(case), attr)


def config_value(
    config: Mapping[str, Any], path: str, *, case: str | None = None, dataset: str | None = None
) -> Any:
    """The value at a setting's config path in a validated config; None where it is absent (a setting whose
    default is None, "the case's"). ``{dataset}`` is ``dataset``; ``case_overrides.{case}.<key>`` is
    :func:`case_value`; a last segment ``{case}`` picks ``case``'s entry of a per-case mapping (or the one
    value given for every case), and where the config has none, the case module's value
    (:func:`_case_fallback`)."""
    segments = path.split(".")
    if segments[:2] == ["case_overrides", "{case}"] and len(segments) == 3:
        if case is None:
            raise SwarmkitError(f"config path {path!r} needs a case")
        return case_value(config, case, segments[2])
    per_case = segments[-1] == "{case}"
    if per_case and case is None:
        raise SwarmkitError(f"config path {path!r} needs a case")
    node: Any = config
    for i, seg in enumerate(segments):
        if seg == "{case}" and i == len(segments) - 1:
            if isinstance(node, Mapping):
                if case not in node:
                    return _case_fallback(".".join(segments[:i]), case)
                return node[case]
            return node
        if seg == "{dataset}":
            if dataset is None:
                raise SwarmkitError(f"config path {path!r} needs a dataset")
            seg = dataset
        elif seg.startswith("{"):
            raise SwarmkitError(f"config path {path!r}: unknown placeholder {seg}")
        if not isinstance(node, Mapping) or seg not in node:
            return _case_fallback(".".join(segments[:-1]), case) if per_case else None
        node = node[seg]
    return node


def step_values(
    settings_cls: type,
    config: Mapping[str, Any],
    *,
    case: str | None = None,
    dataset: str | None = None,
    skip: Sequence[str] = (),
) -> dict[str, Any]:
    """``{field: value}`` of every command option of ``settings_cls`` that has a config path (but ``skip``),
    read from the validated ``config`` (None: absent)."""
    names = {f.name for f in dataclasses.fields(settings_cls)}
    unknown = sorted(set(skip) - names)
    if unknown:
        raise TypeError(f"{settings_cls.__name__} has no setting(s) {', '.join(unknown)} to skip")
    return {
        f.name: config_value(config, meta_of(f)["config"], case=case, dataset=dataset)
        for f in dataclasses.fields(settings_cls)
        if meta_of(f)["config"] is not None and meta_of(f)["cli"] and f.name not in skip
    }


def step_argv(
    settings_cls: type,
    config: Mapping[str, Any],
    *,
    case: str | None = None,
    dataset: str | None = None,
    skip: Sequence[str] = (),
) -> list[str]:
    """A rule's options for ``settings_cls``'s command: ``--flag value`` for every option with a config path
    (:func:`step_values`), absent values left out (the setting's default applies)."""
    return settings_argv(
        settings_cls, step_values(settings_cls, config, case=case, dataset=dataset, skip=skip)
    )


#: The environment variable holding the command that runs the workflow (the reproduction report's header).
COMMAND_VAR = "SWARMKIT_WORKFLOW_COMMAND"


def export_workflow_command(argv: Sequence[str]) -> str:
    """Record the command that runs the workflow (``snakemake`` and this process's arguments ``argv[1:]``)
    in :data:`COMMAND_VAR` for the jobs this process runs itself (the reproduction report's rule, a local
    rule, writes it in the report's header); the command. An environment variable and not a rule parameter,
    so that running the same workflow with other options makes no output out of date."""
    import os
    import shlex

    command = shlex.join(["snakemake", *argv[1:]])
    os.environ[COMMAND_VAR] = command
    return command


def report_only(argv: Sequence[str]) -> bool:
    """Whether this Snakemake process only writes the HTML report (``snakemake --report [FILE] [TARGET]``),
    and runs no job (``--report-after-run`` runs the workflow first).

    Why the workflow needs to know: Snakemake's report fails on the first output marked for it that does not
    exist ("File ... marked for report but does not exist"), so after a partial run (``case_A``) a plain
    ``--report`` failed on B1's figures; in a report-only process the targets collect only the products
    that exist (workflow/rules/paths.smk, ``made``). Read from the arguments because Snakemake tells a
    Snakefile nothing of its mode while it is parsed."""
    args = list(argv[1:])
    wants = any(a == "--report" or a.startswith("--report=") for a in args)
    return wants and "--report-after-run" not in args


def option_flags(settings_cls: type) -> dict[str, str]:
    """``{field: --flag}`` of the command options of ``settings_cls``."""
    return {f.name: flag_of(f) for f in dataclasses.fields(settings_cls) if meta_of(f)["cli"]}


__all__ = [
    "COMMAND_VAR",
    "case_value",
    "check_cases",
    "check_imports",
    "import_warnings",
    "cross_case_partners",
    "config_value",
    "import_table",
    "load_config",
    "merge_config",
    "option_flags",
    "report_only",
    "step_argv",
    "step_values",
    "validate_config",
]
