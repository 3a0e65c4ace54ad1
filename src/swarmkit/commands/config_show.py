"""``swarmkit config show [--configfile FILE ...]``: the merged config a workflow run will use, each value
marked with where it came from.

Why: ``snakemake --configfile mine.yaml`` does not replace config/config.yaml, it updates it key by key, so a
user's own task config inherited the paper's VS4 (100 pymunk runs), ``desired.query: mixture`` and 4
training shards without saying so (issue 34). This prints what the run reads, in the order snakemake
reads it (:mod:`swarmkit.workflow_config.layers`): config/config.yaml of the working directory, each given
file, the schema's defaults (``default``: a setting's ``setting()`` declaration in src/swarmkit/steps/), and,
per configured case, what its case module holds (``case_overrides.<case>.<key>`` changes it). A config with
problems prints them, one line each, and exits 2, as the workflow would refuse it.
"""

from __future__ import annotations

import argparse
from collections.abc import Iterator, Mapping
from pathlib import Path
from typing import Any


def add_arguments(parser: argparse.ArgumentParser) -> None:
    sub = parser.add_subparsers(dest="config_command", metavar="<action>", required=True)
    show = sub.add_parser(
        "show",
        help="the merged config a run will use, each value marked default, config/config.yaml, your file or "
        "the case's module",
        description="The config `snakemake [--configfile FILE ...]` reads: config/config.yaml, then each "
        "--configfile layered on it key by key, then the schema's defaults and the case modules' values.",
    )
    show.add_argument(
        "--configfile",
        nargs="+",
        action="extend",
        default=[],
        metavar="FILE",
        help="the run's config file(s), as given to snakemake (relative to the working directory)",
    )
    show.add_argument(
        "--directory",
        default=".",
        metavar="DIR",
        help="the workflow's working directory, whose config/config.yaml is read first (default: .)",
    )


def _flow(value: Any) -> str:
    """A value as one line of YAML (``[A, B1]``, ``square20``, ``{}``)."""
    import yaml

    text = yaml.safe_dump(value, default_flow_style=True, width=10**6, sort_keys=False).strip()
    return text[: -len("\n...")] if text.endswith("\n...") else text


def _leaves(node: Mapping[str, Any], prefix: tuple = ()) -> Iterator[tuple[tuple, Any]]:
    for key, value in node.items():
        path = (*prefix, key)
        if isinstance(value, Mapping) and value:
            yield from _leaves(value, path)
        else:
            yield path, value


#: Per-case settings that the rule leaves out when the config names no value, so that the step reads the
#: case module's attribute itself (workflow_config.schema.per_case_settings gives None for them).
_STEP_READS = {"evolution.generations": "evolution_generations"}
#: What a case module holds that ``case_overrides.<case>.<key>`` changes (the schema's case_override).
_CASE_KEYS = ("duration", "train_max_robots", "benchmark_robots")


def case_rows(config: Mapping[str, Any], origins: Mapping[tuple, str]) -> list[tuple[str, Any, str]]:
    """``(key, value, origin)`` of what each configured case takes from its case module, or from a file
    where one sets it."""
    from swarmkit.cases import get_case
    from swarmkit.workflow_config import config_value
    from swarmkit.workflow_config.layers import DEFAULT
    from swarmkit.workflow_config.schema import per_case_settings

    rows = []
    for case in config["cases"]:
        study = get_case(case)
        module = f"case {case}'s module"
        override = config.get("case_overrides", {}).get(case, {})
        for key in _CASE_KEYS:
            where = origins.get(("case_overrides", case, key), module)
            rows.append((f"case_overrides.{case}.{key}", override.get(key, getattr(study, key)), where))
        params = override.get("params", {})
        for name, value in study.params.items():
            where = origins.get(("case_overrides", case, "params", name), module)
            rows.append((f"case_overrides.{case}.params.{name}", params.get(name, value), where))
        for prefix, attr in per_case_settings().items():
            node: Any = config
            for seg in prefix.split("."):
                node = node.get(seg) if isinstance(node, Mapping) else None
            path = tuple(prefix.split("."))
            if isinstance(node, Mapping) and case in node:
                value, where = node[case], origins.get((*path, case), DEFAULT)
            elif node is not None and not isinstance(node, Mapping):
                value, where = node, origins.get(path, DEFAULT)
            else:
                value = config_value(config, f"{prefix}.{{case}}", case=case)
                if value is None:
                    value = getattr(study, attr or _STEP_READS[prefix], None)
                where = module
            rows.append((f"{prefix}.{case}", value, where))
    return rows


def show_lines(given: list[str], directory: Path) -> list[str]:
    """The lines of ``swarmkit config show``; a ConfigError (one line per problem) for a config the
    workflow would refuse."""
    from swarmkit.cases import CASES, load_case_modules
    from swarmkit.workflow_config import validate_config
    from swarmkit.workflow_config.layers import DEFAULT, merge_layers, origin_of, read_layers
    from swarmkit.workflow_config.problems import ConfigError, name_problems

    layers = read_layers(given, base=directory)
    merged, origins = merge_layers(layers)
    config = validate_config(merged, origin=lambda path: origin_of(origins, path))
    if config.get("case_modules"):
        load_case_modules(config["case_modules"])
    problems = name_problems(config, CASES, lambda path: origin_of(origins, path))
    if problems:
        raise ConfigError(problems)
    per_case = case_rows(config, origins)
    covered = {k for k, _, _ in per_case}
    rows = [(".".join(map(str, p)), v, origins.get(p, DEFAULT)) for p, v in _leaves(config)]
    rows = [row for row in rows if row[0] not in covered]
    width = min(64, max(len(f"{k}: {_flow(v)}") for k, v, _ in rows + per_case))
    read = ", then ".join(layer.name for layer in layers)
    out = [
        f"# The config a run reads here: {read}",
        "# (each --configfile updates the file before it, key by key), then every setting's default",
        "# (src/swarmkit/steps/; workflow/schemas/config.schema.yaml lists them).",
    ]
    out += [f"{f'{k}: {_flow(v)}':<{width}}  # {w}" for k, v, w in rows]
    out += [
        "# What each configured case takes from its case module (case_overrides.<case>.<key> changes it)."
    ]
    out += [f"{f'{k}: {_flow(v)}':<{width}}  # {w}" for k, v, w in per_case]
    return out


def run(args: argparse.Namespace) -> int:
    import sys

    from swarmkit.workflow_config.problems import ConfigError

    try:
        given = [
            str(Path(g).resolve()) for g in args.configfile
        ]  # as snakemake: relative to the shell's folder
        lines = show_lines(given, Path(args.directory))
    except ConfigError as err:
        for problem in err.problems:
            print(f"swarmkit config: error: {problem}", file=sys.stderr)
        return 2
    print("\n".join(lines))
    return 0
