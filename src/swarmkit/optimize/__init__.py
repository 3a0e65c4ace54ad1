"""Model-based policy optimisation (paper section "Model-based policy optimization"):

- :mod:`~swarmkit.optimize.pagerank`: PageRank of G and the fitness F_pr;
- :mod:`~swarmkit.optimize.mdp`: F_pr's exact maximum by policy iteration;
- :mod:`~swarmkit.optimize.blindspots`: states where Model 2 has no evidence that a choice matters;
- :mod:`~swarmkit.optimize.ga`: the original's genetic algorithm (shared with the evolutions);
- :mod:`~swarmkit.optimize.optimizer`: the optimiser that puts them together.

The package imports nothing itself: each module loads its own libraries (torch, numba, pandas) when
imported, so a command pays only for the modules it uses.
"""
