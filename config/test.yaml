# Tiny configuration for CI: the whole DAG end to end in a few minutes on 2 cores. Every rule runs, each on as
# little work as still exercises it (one online run, one shard per validation set): at this size each job's
# start-up is most of its cost, so fewer jobs is what makes it tiny.
root_seed: 7
cases: [A, B1, B2, C]
case_overrides:
  A: {duration: 20}
  B1: {duration: 20}
  B2: {duration: 20}
  C: {duration: 40, train_max_robots: 8, benchmark_robots: 8}
datasets:
  train: {runs: 12, arena: square20, shards: 2}
  vs1: {runs: 4, arena: square20, shards: 1}
  vs2: {runs: 4, arena: square10, shards: 1}
  vs3: {runs: 4, arena: random, shards: 1}
  vs4: {runs: 4, arena: square20, shards: 1, engine: pymunk}
model1:
  epochs: 1
  batch_size: 16
  record_every: 4
  threads: 1
desired:
  method: auto
  query: mixture
  members: 3        # the confidence rule runs (train_model1_members); the tiny runs' networks learn little,
  confidence: 0.5   # so the level only asks that the networks' mean effect be positive
optimize:
  population: 8
  generations: 10
  epsilon: 0.0
  method: exact
  blind_spots: {pin: true, delta: 0.05}
benchmark:
  runs: 4
  random_policies: 4
  runs_per_random_policy: 1
evolution:
  standard_reps: 1
  model_based_reps: 1
  generations: {A: 2, B1: 2, B2: 2, C: 2}
  population: 6
  reruns: 2
  robots: [10, 19]
  arena: square20
  pr_population: 6
  pr_generations: 10
  model1_lr: 1.0e-3
  model1_batch_size: 256
  model1_max_samples: 50000
  pr_method: exact
  desired_generations: 100
  threads: 2

online:
  cases: [A, B1]
  runs: 1
  robots: 10
  duration: 20.0
  arena: square20
  nelder_mead: {iterations: 10, xatol: 1.0e-8, fatol: 1.0e-8}
  threads: 2
