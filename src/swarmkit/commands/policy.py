"""``swarmkit policy show FILE``: print a policy file as a labelled table, unobserved and blind-spot states
marked.

The case of a policy may come from a case module the workflow's config loads (``case_modules``):
``--configfile`` reads the run's config files as the workflow layers them and loads those modules, as
``--case-module`` does for one module. Without either, the workflow's own config/config.yaml (the current
folder's, when it holds a Snakefile) is read for them when the policy's case is none swarmkit knows. A
relative ``.py`` path is the workflow folder's, as for the workflow's jobs.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from swarmkit.commands.estimate import add_workflow_arguments
from swarmkit.settings import add_settings_arguments, settings_from_args
from swarmkit.steps.policy import Settings


def add_arguments(parser: argparse.ArgumentParser) -> None:
    sub = parser.add_subparsers(dest="policy_command", metavar="<action>", required=True)
    show = sub.add_parser("show", help="print a policy as a table: states as rows, actions as columns")
    show.add_argument("file", help="policy file (YAML, docs/formats.md)")
    show.add_argument("--case", default=None, help="fail unless the policy is for this case")
    show.add_argument(
        "--model2",
        default=None,
        metavar="FILE",
        help="a Model 2 file of the case (results/<case>/model2/model2.json): marks its unobserved states",
    )
    add_workflow_arguments(show)
    add_settings_arguments(show, Settings)


def _case_named(path: str) -> object:
    """The ``case`` a policy file names (None when it cannot be read: read_policy says why)."""
    import yaml

    try:
        doc = yaml.safe_load(Path(path).read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, yaml.YAMLError):
        return None
    return doc.get("case") if isinstance(doc, dict) else None


def _case_modules(files: list[Path]) -> list[str]:
    """``case_modules`` of the config files layered as snakemake layers them (later files win), read alone:
    showing a policy needs no valid run config, only the modules that define its case."""
    import yaml

    from swarmkit.errors import SwarmkitError
    from swarmkit.workflow_config import merge_config

    merged: dict = {}
    for f in files:
        try:
            doc = yaml.safe_load(f.read_text(encoding="utf-8")) or {}
        except (OSError, UnicodeDecodeError, yaml.YAMLError) as exc:
            first = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
            raise SwarmkitError(f"config file {f}: cannot read it ({first})") from None
        if not isinstance(doc, dict):
            raise SwarmkitError(f"config file {f}: expected a mapping of keys")
        merged = merge_config(merged, doc)
    modules = merged.get("case_modules") or []
    if not isinstance(modules, list) or not all(isinstance(m, str) for m in modules):
        raise SwarmkitError(f"config key case_modules: {modules!r}; expected a list of module names or paths")
    return modules


def load_config_cases(args: argparse.Namespace, case: object) -> None:
    """Load the case modules of the run's config: of ``--configfile`` (layered on the workflow's file) when
    given, else of the workflow's config/config.yaml when ``case`` is none swarmkit knows yet."""
    from swarmkit.cases import available_cases, load_case_modules
    from swarmkit.errors import SwarmkitError
    from swarmkit.eta.estimate import config_files, workflow_dir

    if args.configfile is None and (not isinstance(case, str) or case in available_cases()):
        return
    try:
        workflow = workflow_dir(args.workflow)
    except SwarmkitError:
        if args.configfile is not None:
            raise
        return  # no workflow here: the caller names the unknown case
    if args.configfile is not None:
        files = config_files(args.configfile, workflow)
    else:
        files = [workflow / "config" / "config.yaml"]
    modules = _case_modules([f for f in files if f.is_file()])
    # a relative .py path is the workflow folder's (the jobs run there)
    load_case_modules([_in(workflow, m) for m in modules])


def _in(workflow: Path, module: str) -> str:
    p = Path(module)
    if module.endswith(".py") and not p.is_absolute() and not p.is_file() and (workflow / p).is_file():
        return str(workflow / p)
    return module


def run(args: argparse.Namespace) -> int:
    from swarmkit.cases import available_cases
    from swarmkit.errors import SwarmkitError
    from swarmkit.policy import format_policy, read_policy

    decimals = settings_from_args(Settings, args).decimals
    case = _case_named(args.file)
    load_config_cases(args, case)
    if isinstance(case, str) and case not in available_cases():
        raise SwarmkitError(
            f"{args.file}: policy for case {case!r}, which no loaded case module defines (known: "
            f"{', '.join(available_cases())}); name its module with --case-module MOD, or the config that "
            "loads it (case_modules) with --configfile FILE"
        )
    policy = read_policy(args.file, case=args.case)
    unobserved = None
    if args.model2 is not None:
        from swarmkit.model2.estimator import TransitionModel

        unobserved = TransitionModel.load(args.model2, case=policy.case).unobserved
    print(format_policy(policy, decimals=decimals, unobserved=unobserved))
    return 0
