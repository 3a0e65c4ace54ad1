"""The desired local states S_des (paper section "Model 1"; docs/optimisation.md):

- :mod:`~swarmkit.desired.search`: the set of states Model 1 rates best;
- :mod:`~swarmkit.desired.ensemble`: the confidence rule over an ensemble of networks.

The package imports nothing itself: each module loads its own libraries (torch, numba, pandas) when
imported, so a command pays only for the modules it uses.
"""
