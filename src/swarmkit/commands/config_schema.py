"""``swarmkit config-schema``: write the workflow's config schema, generated from the steps' Settings.

The schema's types, ranges, defaults and descriptions are the ``setting()`` declarations of the steps'
``Settings`` (:mod:`swarmkit.workflow_config`); ``tests/test_settings.py`` fails when the committed
``workflow/schemas/config.schema.yaml`` is not this command's output. ``--check`` compares instead of
writing (exit status 1 when the file is stale).
"""

from __future__ import annotations

import argparse


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--out",
        default="workflow/schemas/config.schema.yaml",
        help="the schema file (default: workflow/schemas/config.schema.yaml; '-': standard output)",
    )
    parser.add_argument(
        "--check", action="store_true", help="do not write: exit 1 if --out differs from the generated schema"
    )


def run(args: argparse.Namespace) -> int:
    import sys
    from pathlib import Path

    from swarmkit.atomic import atomic_write_text
    from swarmkit.errors import SwarmkitError
    from swarmkit.workflow_config import schema_text

    text = schema_text()
    if args.out == "-":
        sys.stdout.write(text)
        return 0
    out = Path(args.out)
    if args.check:
        try:
            current = out.read_text(encoding="utf-8")
        except OSError as exc:
            raise SwarmkitError(f"schema file {out}: {exc.strerror}") from None
        if current != text:
            print(f"{out} is stale: regenerate it with 'swarmkit config-schema --out {out}'", file=sys.stderr)
            return 1
        print(f"{out} is up to date")
        return 0
    if not out.parent.is_dir():
        raise SwarmkitError(f"--out {out}: folder {out.parent} does not exist")
    atomic_write_text(out, text)
    print(out)
    return 0
