"""Online learning (paper section "Framework implementation with online learning"): robots that estimate
Model 2 while they run and re-optimise their own policy for the desired states S_des of Model 1.

- :mod:`swarmkit.online.nelder_mead`: the compiled per-robot optimisation (F_pr of the robot's model,
  Nelder-Mead warm-started from its policy, kept in the policy space);
- :mod:`swarmkit.online.loop`: the experiment (batched engine in chunks of one decision period, every robot
  of every run optimised between chunks), local or shared models.

See docs/online.md for the method, the settings and the measured results.
"""

from swarmkit.online.loop import VARIANTS, OnlineResult, initial_policy, run_online

__all__ = ["VARIANTS", "OnlineResult", "initial_policy", "run_online"]
