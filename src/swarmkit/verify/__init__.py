"""Verification and inspection of a policy (paper section "Model-based analysis and verification"):

- :mod:`~swarmkit.verify.propositions`: static states, Propositions 1 and 2 (Table 2);
- :mod:`~swarmkit.verify.inspection`: the policy and its transition graph as pictures.

The package imports nothing itself: each module loads its own libraries (torch, numba, pandas) when
imported, so a command pays only for the modules it uses.
"""
