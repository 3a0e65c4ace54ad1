# The task suite at a reduced scale that fits a shared 2-core machine (about 20 CPU-minutes), layered on
# config/suite.yaml (its tasks): the table in docs/task-suite.md was made with it.
#
#   snakemake -j2 suite --configfile config/suite.yaml config/suite-small.yaml
#
# Against the paper's scale (config/config.yaml): 200 training runs instead of 500, 30 runs per validation
# set instead of 100, 50 benchmark runs and 50 random policies instead of 100 each, and the evolution (the
# table's simulation-based series) 10 generations of 20 policies x 2 runs instead of 20 x 100 x 5. Model 1,
# S_des, the optimisers and the blind-spot rule keep their defaults.
datasets:
  train: {runs: 200, arena: square20, shards: 2}
  vs1: {runs: 30, arena: square20}
  vs2: {runs: 30, arena: square10}
  vs3: {runs: 30, arena: random}
benchmark:
  runs: 50
  random_policies: 50
evolution:
  generations: 10
  population: 20
  reruns: 2
