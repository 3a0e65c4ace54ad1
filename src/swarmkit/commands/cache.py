"""``swarmkit cache``: what the compiled-kernel and ETA caches hold and how big they are; ``swarmkit cache
prune [--older-than DAYS]`` removes what no checkout has used for that long (:mod:`swarmkit.cache`)."""

from __future__ import annotations

import argparse


def add_arguments(parser: argparse.ArgumentParser) -> None:
    sub = parser.add_subparsers(dest="cache_command", metavar="<action>")
    sub.add_parser(
        "show",
        help="list the caches' entries, size and last use seen (the default; a file system mounted relatime "
        "records a read once a day)",
    )
    prune = sub.add_parser("prune", help="remove the entries no checkout has used for a while")
    prune.add_argument(
        "--older-than",
        default=None,
        metavar="DAYS",
        help="remove what was last used more than DAYS days ago (default 30; 0: everything)",
    )
    prune.add_argument("--dry-run", action="store_true", help="list what would be removed, remove nothing")


def _folders() -> tuple[object, object]:
    from swarmkit.eta.cache import cache_dir
    from swarmkit.sim.compose import kernel_dir

    return kernel_dir(), cache_dir()


def _show() -> int:
    import time

    from swarmkit.cache import eta_entries, human_age, human_size, kernel_entries

    kernels, eta = _folders()
    now = time.time()
    for title, folder, entries in (
        ("compiled kernels", kernels, kernel_entries(kernels)),
        ("ETA calibrations and dry runs", eta, eta_entries(eta)),
    ):
        total = sum(e.size for e in entries)
        print(f"{title}: {folder}: {len(entries)} entries, {human_size(total)}")
        for e in entries:
            used = human_age(now - e.last_used)
            print(f"  {e.kind:<11} {e.name}  {human_size(e.size)}, last use seen {used} ago; {e.detail}")
    return 0


def _prune(days_arg: str | None, dry_run: bool) -> int:
    from swarmkit.cache import (
        DEFAULT_DAYS,
        check_days,
        eta_entries,
        human_size,
        kernel_entries,
        remove,
        stale,
    )

    days = check_days(DEFAULT_DAYS if days_arg is None else days_arg)
    kernels, eta = _folders()
    old = stale([*kernel_entries(kernels), *eta_entries(eta)], days)
    verb = "would remove" if dry_run else "removed"
    for e in old:
        print(f"{verb} {e.kind} {e.name} ({human_size(e.size)}, {len(e.files)} file(s))")
    freed = sum(e.size for e in old) if dry_run else remove(old)
    print(f"{verb} {len(old)} entries not used for {days:g} days, {human_size(freed)}")
    return 0


def run(args: argparse.Namespace) -> int:
    if getattr(args, "cache_command", None) == "prune":
        return _prune(args.older_than, args.dry_run)
    return _show()
