"""The case type, where case authors import it from: ``from swarmkit.cases.base import CaseStudy``.

It lives beside the controller types in :mod:`swarmkit.sim.case` (the simulator needs it and must not
import the registry above it); this module only names it for case modules (docs/own-task.md).
"""

from swarmkit.sim.case import CaseStudy, PolicyKind

__all__ = ["CaseStudy", "PolicyKind"]
