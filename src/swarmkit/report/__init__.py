"""The reproduction report (results/reproduction.md): the paper's claims against ours:

- :mod:`~swarmkit.report.reproduction`: claims, verdicts and the rendering;
- :mod:`~swarmkit.report.collect`: the numbers gathered from a results folder.

The package imports nothing itself: each module loads its own libraries (torch, numba, pandas) when
imported, so a command pays only for the modules it uses.
"""
