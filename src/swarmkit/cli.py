"""The ``swarmkit`` command line: one sub-command per step of the pipeline.

The commands are listed in :data:`swarmkit.commands.COMMANDS` (name, where it is declared, help); a command's
declaration -- a step's :class:`~swarmkit.cli_steps.StepCommand`, or a module of :mod:`swarmkit.commands` for
the few that are no step -- is imported only when that command runs or shows its ``--help``, so a job pays
only for the libraries its own step uses (no torch for a dataset shard, nothing but this file for
``swarmkit --help``).
A :class:`~swarmkit.errors.SwarmkitError` is printed as one line ``swarmkit <step>: error: ...`` with exit
status 2.

``swarmkit --case-module MOD <step> ...`` (repeatable; a dotted module name or a ``.py`` file) adds case
studies: the names go into the environment variable ``SWARMKIT_CASE_MODULES`` of this process and its
children, and the modules load on the first case lookup (:mod:`swarmkit.cases`), never for ``--help``.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

from swarmkit import __version__
from swarmkit.commands import COMMANDS, load
from swarmkit.errors import SwarmkitError


class _Parser(argparse.ArgumentParser):
    """An argument parser whose usage errors are one line (the usage summary is one ``--help`` away)."""

    def error(self, message: str) -> None:  # type: ignore[override]
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


#: The global options that take a value (their value is not the sub-command).
_VALUE_OPTIONS = ("--case-module",)


def _chosen(argv: Sequence[str]) -> str | None:
    """The sub-command that ``argv`` names (its first non-option word that is no option's value), or None."""
    words = iter(argv)
    for word in words:
        if word in _VALUE_OPTIONS:
            next(words, None)
        elif not word.startswith("-"):
            return word if word in COMMANDS else None
    return None


def build_parser(commands: Sequence[str] | None = None) -> argparse.ArgumentParser:
    """The CLI's parser; only the sub-commands in ``commands`` (None: all) get their arguments.

    Every sub-command is listed (name and help) either way; filling one in imports its module.
    """
    parser = _Parser(prog="swarmkit", description="Model-based learning of transparent swarm behaviours.")
    parser.add_argument("--version", action="version", version=f"swarmkit {__version__}")
    parser.add_argument(
        "--case-module",
        action="append",
        default=[],
        metavar="MOD",
        help="add the case studies of a module: a dotted name (mylab.cases) or a .py file (repeatable; "
        "also the environment variable SWARMKIT_CASE_MODULES, os.pathsep-separated)",
    )
    sub = parser.add_subparsers(dest="command", metavar="<step>", required=True)
    wanted = COMMANDS if commands is None else commands
    for name in sorted(COMMANDS):
        command = COMMANDS[name]
        p = sub.add_parser(name, help=command.help, description=command.help)
        if name in wanted:
            target = load(command.target)
            target.add_arguments(p)
            p.set_defaults(_run=target.run, _name=name)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    chosen = _chosen(argv)
    parser = build_parser([] if chosen is None else [chosen])
    args = parser.parse_args(argv)
    if args.case_module:
        from swarmkit.cases import export_case_modules

        export_case_modules(args.case_module)
    try:
        return int(args._run(args) or 0)
    except SwarmkitError as exc:
        print(f"swarmkit {args._name}: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
