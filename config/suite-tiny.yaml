# The tiny task suite: every job of `snakemake -j2 suite` on as little work as still exercises it, layered
# on config/suite.yaml (its tasks):
#
#   snakemake -j2 suite --configfile config/suite.yaml config/suite-tiny.yaml
#
# tests/test_task_suite.py runs it end to end (marked slow: CI's make test-slow) and checks the table.
check_case: # the quick check only (declarations, 1 s per engine): the check at a case's scale has its own
  quick: true # tests (tests/test_case_faults.py), and here it would cost CI up to its budget per task
datasets:
  train: {runs: 16, arena: square20, shards: 1}
  vs1: {runs: 4, arena: square20}
  vs2: {runs: 4, arena: square10}
  vs3: {runs: 4, arena: random}
model1: # two passes, small batches, a curve point every 4 runs
  epochs: 2
  batch_size: 16
  record_every: 4
optimize: # a tiny GA for the paper's-method series; the blind-spot check on 4 runs of each policy
  population: 8
  generations: 10
  blind_spots: {check_runs: 4}
benchmark:
  runs: 8
  random_policies: 8
evolution: # the one evolution the table benchmarks (standard, rep 0): 2 generations of 6 x 2 runs
  generations: 2
  population: 6
  reruns: 2
