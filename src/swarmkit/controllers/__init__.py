"""The built-in controllers and fitness functions, for the paper's cases and for reuse in one's own.

Each module holds one controller's compiled parts and its :class:`swarmkit.sim.controller.Controller`
(and the fitness functions that go with it): :mod:`.aggregation` (case A; also the n/clusters fitness of
A, B1 and B2), :mod:`.pfsm` (B1, B2), :mod:`.forage` (C). A new case may reuse one with its own states,
parameters or fitness (docs/own-task.md, levels 1 and 2).
"""
