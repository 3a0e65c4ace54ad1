# swarmkit on a task that is not in the paper: dispersion with half-plane sensors (examples/dispersion).
#
#   pip install -e examples/dispersion
#   snakemake -j2 standalone --configfile examples/dispersion/config.yaml
#
# The case's own module (swarmkit_dispersion.py) holds its duration, swarm sizes, Model 1 settings and
# parameters; every per-case setting of the workflow falls back to it. The case is found through the entry
# point the package installs; without installing it, `case_modules: [examples/dispersion/swarmkit_dispersion.py]`
# does the same. This config is small enough for 2 cores in a few minutes (the paper's scale is 500 runs).
root_seed: 11
cases: [Disp]
datasets:
  train: {runs: 120, arena: square20}
  vs1: {runs: 30, arena: square20}
  vs2: {runs: 30, arena: square10}
  vs3: {runs: 30, arena: random}
model1:
  epochs: 30
optimize:
  method: exact
  # The blind-spot rule's defaults: the desired state itself ("none") is a one-step blind spot (turning
  # rather than driving changes the next local state by only 1.1 % per decision), and the check on fresh
  # runs drops its pin, since it is what keeps isolated robots isolated (examples/dispersion/README.md).
benchmark:
  runs: 50
  random_policies: 50
