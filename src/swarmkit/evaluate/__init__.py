"""Evaluation of policies by simulation (paper Figs. 7-8, the sim-to-sim comparison):

- :mod:`~swarmkit.evaluate.benchmark`: benchmarks of policies, F_g(t) of every run;
- :mod:`~swarmkit.evaluate.sim2sim`: the same policies under both engines;
- :mod:`~swarmkit.evaluate.stats`: two-sample tests;
- :mod:`~swarmkit.evaluate.animate`: one run as an animation;
- :mod:`~swarmkit.evaluate.check_case`: a case module's declarations and a short run in both engines
  (``swarmkit check-case``).

The package imports nothing itself: each module loads its own libraries (torch, numba, pandas) when
imported, so a command pays only for the modules it uses.
"""
