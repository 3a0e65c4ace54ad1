"""A config's problems, one line each: the key's path, what was expected, what was found, and a "did you
mean" for a misspelt name.

Why not jsonschema's message: its ``ValidationError`` (what ``snakemake.utils.validate`` raises) prints the
failing schema and the whole instance after its first line; a mistyped top-level key gave 1,289 lines with
the culprit on line 3 (issue 34). Here every error of the schema is one line (:func:`schema_problems`), and
the names the config refers to and the schema cannot know (cases, case modules' parameters, arenas, the
cases of per-case mappings) are checked before the first job (:func:`name_problems`). A line names the
config file its key came from when the caller knows the layers (:func:`swarmkit.workflow_config.layers`).
"""

from __future__ import annotations

import difflib
import os
from collections.abc import Callable, Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

from swarmkit.errors import SwarmkitError

#: How a config that names an unknown case can get one.
HOW_TO_ADD = "add its module to case_modules, or install a package that registers it"

_TYPE_WORDS = {
    "integer": "an integer",
    "number": "a number",
    "string": "a string",
    "array": "a list",
    "object": "a mapping",
    "boolean": "true or false",
    "null": "nothing (null)",
}
_BOUND_WORDS = {"minimum": ">=", "maximum": "<=", "exclusiveMinimum": ">", "exclusiveMaximum": "<"}


class ConfigError(SwarmkitError):
    """A config with problems: :attr:`problems` holds one line per problem; the message joins them."""

    def __init__(self, problems: Sequence[str]) -> None:
        self.problems = list(problems)
        super().__init__("\n".join(self.problems))


def did_you_mean(name: str, choices: Iterable[str]) -> str:
    """`` (did you mean 'x'?)`` for the closest of ``choices`` to a misspelt ``name`` (difflib), else ''."""
    choices = [str(c) for c in choices]
    same = [c for c in choices if c.lower() == str(name).lower()]  # "b1" for B1: too short for difflib
    close = same or difflib.get_close_matches(str(name), choices, n=1, cutoff=0.6)
    return f" (did you mean {close[0]!r}?)" if close else ""


def key_path(path: Iterable[Any]) -> str:
    """A config key's dotted path (``datasets.train.arena``; a list item ``cases[1]``)."""
    out = ""
    for seg in path:
        out += f"[{seg}]" if isinstance(seg, int) else (f".{seg}" if out else str(seg))
    return out


def _found(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


#: A function from a key's path (a tuple) to the config file it came from ("" unknown).
Origin = Callable[[tuple], str]


def problem_line(path: Sequence[Any], what: str, origin: Origin | None = None) -> str:
    """One problem's line: ``[file: ]config key 'a.b': what``."""
    where = origin(tuple(path)) if origin is not None else ""
    return f"{where + ': ' if where else ''}config key {key_path(path) or '(top level)'!r}: {what}"


# ------------------------------------------------------------------------------------ schema errors
def describe(node: Mapping[str, Any], root: Mapping[str, Any]) -> str:
    """What a schema node expects, in words (``an integer >= 1``, ``one of numba, pymunk``)."""
    node = _deref(node, root)
    if "enum" in node:
        return "one of " + ", ".join(map(str, node["enum"]))
    for key in ("oneOf", "anyOf"):
        if key in node:
            return " or ".join(describe(sub, root) for sub in node[key])
    kind = node.get("type")
    if (
        kind == "object"
        and isinstance(node.get("additionalProperties"), Mapping)
        and not node.get("properties")
    ):
        return f"a mapping of name to {describe(node['additionalProperties'], root)}"
    words = _TYPE_WORDS.get(kind, "a value") if isinstance(kind, str) else "a value"
    bounds = [f"{sign} {node[k]}" for k, sign in _BOUND_WORDS.items() if k in node]
    return words + (" " + " and ".join(bounds) if bounds else "")


def _deref(node: Mapping[str, Any], root: Mapping[str, Any]) -> Mapping[str, Any]:
    while "$ref" in node and str(node["$ref"]).startswith("#/"):
        target: Any = root
        for key in node["$ref"][2:].split("/"):
            target = target[key]
        node = target
    return node


def _fits(node: Mapping[str, Any], value: Any, root: Mapping[str, Any]) -> bool:
    """Whether ``value``'s JSON type is the one a oneOf branch wants (which branch the user meant)."""
    node = _deref(node, root)
    kind = node.get("type")
    if kind is None:
        return "enum" not in node or isinstance(value, str)
    checks = {
        "object": lambda v: isinstance(v, dict),
        "array": lambda v: isinstance(v, list),
        "string": lambda v: isinstance(v, str),
        "integer": lambda v: isinstance(v, int) and not isinstance(v, bool),
        "number": lambda v: isinstance(v, int | float) and not isinstance(v, bool),
        "boolean": lambda v: isinstance(v, bool),
    }
    return checks.get(kind, lambda v: True)(value)


def _error_lines(err: Any, root: Mapping[str, Any], origin: Origin | None) -> list[str]:
    """One jsonschema ``ValidationError`` as lines (one, but for several unknown keys of one mapping)."""
    path = list(err.absolute_path)
    kind, schema, value = err.validator, err.schema, err.instance
    if kind == "additionalProperties" and isinstance(value, dict):
        allowed = list(schema.get("properties", {}))
        extra = [k for k in value if k not in allowed]
        return [
            problem_line(
                [*path, k],
                "unknown key" + (did_you_mean(k, allowed) or "") + f"; expected one of {', '.join(allowed)}",
                origin,
            )
            for k in extra
        ]
    if kind == "required" and isinstance(value, dict):
        missing = [k for k in err.validator_value if k not in value]
        out = []
        for k in missing:
            node = schema.get("properties", {}).get(k, {})
            desc = _deref(node, root).get("description", "")
            out.append(problem_line([*path, k], "missing; required" + (f" ({desc})" if desc else ""), origin))
        return out
    if kind in ("oneOf", "anyOf"):
        branches = [i for i, sub in enumerate(err.validator_value) if _fits(sub, value, root)]
        if len(branches) == 1:
            inner = [
                e for e in err.context if e.relative_schema_path and e.relative_schema_path[0] == branches[0]
            ]
            if inner:
                return [line for e in inner for line in _error_lines(e, root, origin)]
        return [problem_line(path, f"expected {describe(schema, root)}; found {_found(value)}", origin)]
    if kind == "enum":
        choices = [str(c) for c in err.validator_value]
        return [
            problem_line(
                path,
                f"expected one of {', '.join(choices)}; found {_found(value)}" + did_you_mean(value, choices),
                origin,
            )
        ]
    if kind == "type" or kind in _BOUND_WORDS:
        return [problem_line(path, f"expected {describe(schema, root)}; found {_found(value)}", origin)]
    if kind == "minItems":
        return [
            problem_line(
                path, f"expected at least {err.validator_value} item(s); found {_found(value)}", origin
            )
        ]
    if kind == "maxItems":
        return [
            problem_line(
                path, f"expected at most {err.validator_value} item(s); found {_found(value)}", origin
            )
        ]
    if kind == "uniqueItems":
        return [problem_line(path, f"expected no item twice; found {_found(value)}", origin)]
    if kind == "minLength":
        return [problem_line(path, "expected a non-empty string", origin)]
    message = err.message.splitlines()[0] if err.message else kind
    return [problem_line(path, message if len(message) <= 160 else message[:157] + "...", origin)]


def schema_problems(
    config: Mapping[str, Any], schema: Mapping[str, Any], origin: Origin | None = None, validator: Any = None
) -> list[str]:
    """Every way ``config`` breaks ``schema``, one line each, sorted by key path (``validator``: a
    jsonschema validator class, default Draft 2020-12; one that fills defaults fills them into ``config``)."""
    from jsonschema import Draft202012Validator

    checker = (validator or Draft202012Validator)(schema)
    lines = [line for err in checker.iter_errors(config) for line in _error_lines(err, schema, origin)]
    return sorted(lines, key=lambda line: line[line.index("config key ") :])


# ------------------------------------------------------------------------------------ names
def case_problems(
    config: Mapping[str, Any], known: Mapping[str, Any], origin: Origin | None = None
) -> list[str]:
    """The names of a validated config that must be known cases (``cases``, ``case_overrides``,
    ``online.cases``, the keys of per-case mappings) and the controller parameters a case module must have
    (``case_overrides.<case>.params``)."""
    from swarmkit.workflow_config.schema import per_case_settings

    names = list(known)
    expected = f"expected one of {', '.join(names)}"
    out = []
    for i, case in enumerate(config["cases"]):
        if case not in known:
            out.append(
                problem_line(
                    ["cases", i],
                    f"unknown case {case!r}{did_you_mean(case, names)}; {expected} ({HOW_TO_ADD})",
                    origin,
                )
            )
    for case, override in config.get("case_overrides", {}).items():
        if case not in known:
            out.append(
                problem_line(
                    ["case_overrides", case], f"unknown case{did_you_mean(case, names)}; {expected}", origin
                )
            )
            continue
        study, params = known[case], override.get("params", {})
        have = sorted(
            set(study.params) | (set(study.controller.params) if study.controller is not None else set())
        )
        unknown = [k for k in params if k not in have]
        for k in unknown:
            out.append(
                problem_line(
                    ["case_overrides", case, "params", k],
                    f"unknown controller parameter of case {case}{did_you_mean(k, have)}; expected one of "
                    f"{', '.join(have) or '(none: the case has no controller parameters)'}",
                    origin,
                )
            )
        if not unknown:
            try:
                study.with_params(**params)
            except SwarmkitError as err:
                out.append(problem_line(["case_overrides", case, "params"], str(err), origin))
    for i, case in enumerate(config.get("online", {}).get("cases", [])):
        if case not in known:
            out.append(
                problem_line(
                    ["online", "cases", i],
                    f"unknown case {case!r}{did_you_mean(case, names)}; {expected}",
                    origin,
                )
            )
    for dotted in per_case_settings():
        node: Any = config
        for seg in dotted.split("."):
            node = node.get(seg) if isinstance(node, Mapping) else None
        if isinstance(node, Mapping):
            for case in node:
                if case not in known:
                    out.append(
                        problem_line(
                            [*dotted.split("."), case],
                            f"unknown case{did_you_mean(case, names)}; {expected}",
                            origin,
                        )
                    )
    return out


def import_problems(
    config: Mapping[str, Any], known: Mapping[str, Any], origin: Origin | None = None
) -> list[str]:
    """``imports`` of cases that are not configured, and data-only cases (no controller) whose datasets are
    not imported: nothing could make them (workflow/rules/import.smk)."""
    from swarmkit.sim.case import data_only_message

    cases = list(config["cases"])
    imports = config.get("imports", {})
    out = [
        problem_line(
            ["imports", c], f"case {c} is not in 'cases'; expected some of {', '.join(cases)}", origin
        )
        for c in imports
        if c not in cases
    ]
    for case in cases:
        if case in known and not known[case].simulable and case not in imports:
            out.append(
                problem_line(
                    ["imports"],
                    f"no datasets for case {case}: {data_only_message(case)} "
                    f"(imports: {{{case}: {{train: TABLE, vs1: TABLE, vs2: TABLE, vs3: TABLE}}}})",
                    origin,
                )
            )
    return out


def arena_problem(spec: Any, where: Path | None = None) -> str | None:
    """What is wrong with an arena spec (a built-in name or a wall file's path, relative to ``where``, the
    working directory by default), or None. A wall file is read and checked as a job would
    (:func:`swarmkit.sim.arenas.load_wall_file`)."""
    from swarmkit.sim.arenas import ARENA_NAMES, load_wall_file

    text = str(spec)
    if text in ARENA_NAMES:
        return None
    base = Path.cwd() if where is None else where
    path = Path(text) if Path(text).is_absolute() else base / text
    looks_like_a_path = os.sep in text or "/" in text or Path(text).suffix or path.exists()
    if not looks_like_a_path:
        return (
            f"unknown arena {text!r}{did_you_mean(text, ARENA_NAMES)}; expected one of "
            f"{', '.join(ARENA_NAMES)} or the path of a wall file (docs/arenas.md)"
        )
    if not path.is_file():
        return f"wall file {text!r} does not exist (looked in {base}); expected a wall file (docs/arenas.md)"
    try:
        load_wall_file(path)
    except SwarmkitError as err:
        return str(err).replace(repr(str(path)), repr(text))  # the path as the config writes it
    return None


def arena_problems(
    config: Mapping[str, Any], origin: Origin | None = None, where: Path | None = None
) -> list[str]:
    """Every arena the config names (``datasets.<set>.arena``, ``benchmark.arena``, one spec or one per
    case, and ``evolution.arena``) that is no built-in arena and no readable wall file."""
    found: list[tuple[list[Any], Any]] = [
        (["datasets", name, "arena"], ds["arena"])
        for name, ds in config.get("datasets", {}).items()
        if isinstance(ds, Mapping) and "arena" in ds
    ]
    bench = config.get("benchmark", {}).get("arena")
    if isinstance(bench, Mapping):
        found += [(["benchmark", "arena", case], spec) for case, spec in bench.items()]
    elif bench is not None:
        found.append((["benchmark", "arena"], bench))
    if "arena" in config.get("evolution", {}):
        found.append((["evolution", "arena"], config["evolution"]["arena"]))
    out = []
    for path, spec in found:
        problem = arena_problem(spec, where)
        if problem is not None:
            out.append(problem_line(path, problem, origin))
    return out


def name_problems(
    config: Mapping[str, Any], known: Mapping[str, Any], origin: Origin | None = None
) -> list[str]:
    """Every name a validated config refers to that nothing defines: cases, controller parameters, imports,
    arenas (:func:`case_problems`, :func:`import_problems`, :func:`arena_problems`)."""
    return (
        case_problems(config, known, origin)
        + import_problems(config, known, origin)
        + arena_problems(config, origin)
    )


__all__ = [
    "HOW_TO_ADD",
    "ConfigError",
    "arena_problem",
    "arena_problems",
    "case_problems",
    "describe",
    "did_you_mean",
    "import_problems",
    "key_path",
    "name_problems",
    "problem_line",
    "schema_problems",
]
