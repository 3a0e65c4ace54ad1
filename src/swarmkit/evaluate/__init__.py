"""Evaluation of policies by simulation (paper Figs. 7-8, the sim-to-sim comparison):

- :mod:`~swarmkit.evaluate.benchmark`: benchmarks of policies, F_g(t) of every run;
- :mod:`~swarmkit.evaluate.sim2sim`: the same policies under both engines;
- :mod:`~swarmkit.evaluate.stats`: two-sample tests;
- :mod:`~swarmkit.evaluate.animate`: one run as an animation.

The package imports nothing itself: each module loads its own libraries (torch, numba, pandas) when
imported, so a command pays only for the modules it uses.
"""
