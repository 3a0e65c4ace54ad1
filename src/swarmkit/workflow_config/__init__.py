"""The workflow's configuration, derived from the steps' ``Settings``: the config schema, the validated
config, and each rule's ``swarmkit`` arguments.

**Settings are the one declaration.** A workflow setting is a field of a step's ``Settings`` declared with
``setting(default, help, config="section.key", minimum=...)`` (:mod:`swarmkit.settings`). From those fields:

- :func:`config_schema` writes ``workflow/schemas/config.schema.yaml`` (``swarmkit config-schema``): each
  setting's type, choices, range, default and description. ``tests/test_settings.py`` fails when the
  committed file is not what this module generates, so no default is ever written twice.
- :func:`load_config` reads config files as the workflow does (later files update earlier ones) and fills the
  schema's defaults (``snakemake.utils.validate(..., set_default=True)``), for scripts that read a config.
- :func:`step_argv` gives a rule's options for a Settings class: ``--flag value`` for every field with a
  config path, the value read from the validated config; the workflow's one argument helper
  (``workflow/rules/args.smk``) is a thin wrapper of it. The flags are the command's own, since the command's
  options come from the same fields (:func:`swarmkit.settings.add_settings_arguments`).

What cannot come from a ``Settings`` field is the small hand-written :data:`SKELETON` (JSON schema in YAML):
the required keys, the case list, the ``datasets`` and ``case_overrides`` shapes (a ``{dataset}`` or
``{case}`` segment of a config path stands for any entry of such a mapping: the schema of its entries, the
``$ref`` of its ``additionalProperties`` or of its properties), what a case module holds and no step declares
(``train_max_robots``, ``params``), the ``online`` section's required keys, the descriptions of sections,
and the per-case settings (``x-per-case``: one value for every case, or a mapping case -> value; the value's
schema comes from the fields, the default mapping from fields whose path names a case, such as
``inspect.threshold.A``). A skeleton node that names a setting holds at most its description (which then
replaces the setting's help); anything else the fields say is an error, so the skeleton cannot hold a second
default. Strings must not be empty (``minLength: 1``); a setting whose default is None has no schema default
(absent: "the case's" or none); a nested object that no skeleton node describes defaults to ``{}`` so that
its settings' defaults are filled in.

Why generated and not tested equal: the test only caught a drifted copy after the fact; it still needed the
copy to be written, and 42 of config.yaml's 46 values were such copies too.

Modules: :mod:`~swarmkit.workflow_config.schema` (the skeleton and the generated schema),
:mod:`~swarmkit.workflow_config.config` (reading, validating and checking a config; the rules' arguments),
:mod:`~swarmkit.workflow_config.problems` (a config's problems, one line each) and
:mod:`~swarmkit.workflow_config.layers` (the files a run reads, which one set each value, and the
workflow's start-up check).
Both are light (the standard library, jsonschema and yaml when used, and the steps' Settings).
"""

from swarmkit.workflow_config.config import (
    COMMAND_VAR,
    case_value,
    check_cases,
    check_imports,
    config_value,
    cross_case_partners,
    export_workflow_command,
    import_table,
    import_warnings,
    load_config,
    merge_config,
    option_flags,
    report_only,
    step_argv,
    step_values,
    validate_config,
)
from swarmkit.workflow_config.layers import (
    Layer,
    check_at_start_up,
    merge_layers,
    read_layers,
    snakemake_layers,
)
from swarmkit.workflow_config.problems import ConfigError, name_problems, schema_problems
from swarmkit.workflow_config.schema import (
    HEADER,
    SCHEMA_PATH,
    SKELETON,
    config_schema,
    per_case_settings,
    schema_text,
    settings_classes,
)

__all__ = [
    "COMMAND_VAR",
    "ConfigError",
    "Layer",
    "check_at_start_up",
    "merge_layers",
    "name_problems",
    "read_layers",
    "schema_problems",
    "snakemake_layers",
    "HEADER",
    "SCHEMA_PATH",
    "SKELETON",
    "case_value",
    "check_cases",
    "check_imports",
    "config_schema",
    "config_value",
    "import_table",
    "import_warnings",
    "cross_case_partners",
    "export_workflow_command",
    "load_config",
    "merge_config",
    "option_flags",
    "per_case_settings",
    "report_only",
    "schema_text",
    "settings_classes",
    "step_argv",
    "step_values",
    "validate_config",
]
