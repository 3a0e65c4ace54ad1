"""Model 1, the micro-macro network F_nn(P_s(t)) -> F_g(t) (paper section "Model 1"):

- :mod:`~swarmkit.model1.estimator`: the estimator (``fit`` / ``partial_fit`` / ``predict``);
- :mod:`~swarmkit.model1.network`: the network and its torch settings;
- :mod:`~swarmkit.model1.ensemble`: K networks trained side by side (the S_des confidence rule);
- :mod:`~swarmkit.model1.files`: weights and sidecar on disk.

The package imports nothing itself: each module loads its own libraries (torch, numba, pandas) when
imported, so a command pays only for the modules it uses.
"""
