"""Model 2, the local transition model (paper section "Model 2"):

- :mod:`~swarmkit.model2.estimator`: the counts A_k, E, alpha and the estimator.

The package imports nothing itself: each module loads its own libraries (torch, numba, pandas) when
imported, so a command pays only for the modules it uses.
"""
