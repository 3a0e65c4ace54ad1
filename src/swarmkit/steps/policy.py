"""The ``policy show`` step: a policy file as a labelled table (states as rows, actions as columns)."""

from __future__ import annotations

import os
from dataclasses import dataclass

from swarmkit.settings import setting

Path_ = str | os.PathLike[str]


@dataclass(frozen=True)
class Settings:
    decimals: int = setting(3, "decimals shown")


def run(settings: Settings, policy: Path_, *, case: str | None = None) -> str:
    """The table of the policy file (a SwarmkitError unless it is for ``case``, when given)."""
    from swarmkit.policy import format_policy, read_policy

    return format_policy(read_policy(policy, case=case), decimals=settings.decimals)
