"""The ``swarmkit`` command line: one sub-command per step of the pipeline.

Each module of :mod:`swarmkit.commands` defines ``NAME``, ``HELP``, ``add_arguments(parser)`` and
``run(args) -> int``; it is registered here automatically, so a step's command lives beside nothing else.
A :class:`~swarmkit.errors.SwarmkitError` is printed as one line ``swarmkit <step>: error: ...`` with exit
status 2.
"""

from __future__ import annotations

import argparse
import importlib
import pkgutil
import sys
from collections.abc import Sequence

from swarmkit import __version__, commands
from swarmkit.errors import SwarmkitError


class _Parser(argparse.ArgumentParser):
    """An argument parser whose usage errors are one line (the usage summary is one ``--help`` away)."""

    def error(self, message: str) -> None:  # type: ignore[override]
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="swarmkit", description="Model-based learning of transparent swarm behaviours.")
    parser.add_argument("--version", action="version", version=f"swarmkit {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="<step>", required=True)
    for info in sorted(pkgutil.iter_modules(commands.__path__), key=lambda m: m.name):
        if info.name.startswith("_"):
            continue
        module = importlib.import_module(f"{commands.__name__}.{info.name}")
        p = sub.add_parser(module.NAME, help=module.HELP, description=module.HELP)
        module.add_arguments(p)
        p.set_defaults(_run=module.run, _name=module.NAME)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args._run(args) or 0)
    except SwarmkitError as exc:
        print(f"swarmkit {args._name}: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
