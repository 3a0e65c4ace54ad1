# The task suite (docs/task-suite.md): swarm tasks beyond the paper's four, each an installable case package
# in examples/, run through the framework with the defaults and put in one table (results/suite.md).
#
#   snakemake -j2 suite --configfile config/suite.yaml                          the suite at this scale
#   snakemake -j2 suite --configfile config/suite.yaml config/suite-tiny.yaml   the tiny suite (make test-slow)
#
# This file is the suite's one declaration: its tasks (`cases`) and where their modules are (`case_modules`,
# paths from the repository root, so no pip install is needed). Everything else is config/config.yaml's,
# which --configfile layers this on from the repository root: the paper's scale (500 training runs, VS1-VS3
# 100 runs each, the evolution's population 100 x 5 reruns), `desired.query: mixture`, the exact optimiser,
# and every setting's default, the blind-spot rule's included: the table is what a new task gets today.
root_seed: 33
cases: [Cons, Photo, Pairs, Disp]
case_modules:
  - examples/consensus/swarmkit_consensus.py # the paper's own example (section 3.1): agree with your neighbours
  - examples/phototaxis/swarmkit_phototaxis.py # a local state read from the environment (a lamp's light)
  - examples/pairs/swarmkit_pairs.py # a stop action as well as two motions
  - examples/dispersion/swarmkit_dispersion.py # dispersion with half-plane sensors
