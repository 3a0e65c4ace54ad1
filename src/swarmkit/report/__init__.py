"""The reproduction report (results/reproduction.md): the paper's claims against ours:

- :mod:`~swarmkit.report.claims`: the paper's claims, one row each, from the numbers;
- :mod:`~swarmkit.report.verdicts`: the verdict rules (pure functions of samples and sets);
- :mod:`~swarmkit.report.render`: the Markdown;
- :mod:`~swarmkit.report.collect`: the numbers gathered from a results folder.

The package imports nothing itself: each module loads its own libraries (torch, numba, pandas) when
imported, so a command pays only for the modules it uses.
"""
