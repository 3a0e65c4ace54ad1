# Tiny configuration for CI: the whole DAG end to end in a few minutes on 2 cores. Every rule runs, each on as
# little work as still exercises it (one online run, one shard per validation set): at this size each job's
# start-up is most of its cost, so fewer jobs is what makes it tiny. It is a whole config: with `--directory`
# elsewhere (CI, the end-to-end test) config/config.yaml is not read, and from the repository root it only
# updates that file's keys with its own. What it does not set is its setting's default
# (workflow/schemas/config.schema.yaml); it sets the paper config's non-defaults too (query, method).
root_seed: 7
cases: [A, B1, B2, C]
case_overrides: # runs of 20 s (C: 40 s, 8 robots) instead of the case modules' 200 s (C: 500 s, 20 robots)
  A: {duration: 20}
  B1: {duration: 20}
  B2: {duration: 20}
  C: {duration: 40, train_max_robots: 8, benchmark_robots: 8}
check_case: # a case that swarmkit does not ship (none here; a task's tiny config adds one) is checked at its
  budget: 30 # own scale for at most 30 s (the default: 300 s) before its first job
datasets: # a few runs each; the training set in 2 shards, so that simulate_shard and combine run
  train: {runs: 12, arena: square20, shards: 2}
  vs1: {runs: 4, arena: square20}
  vs2: {runs: 4, arena: square10}
  vs3: {runs: 4, arena: random}
  vs4: {runs: 4, arena: square20, engine: pymunk}
model1: # one pass, small batches, a curve point every 4 runs
  epochs: 1
  batch_size: 16
  record_every: 4
desired:
  query: mixture # as config/config.yaml
  members: 3 # the confidence rule runs (train_model1_members); the tiny runs' networks learn little,
  confidence: 0.5 # so the level only asks that the networks' mean effect be positive
optimize:
  method: exact # as config/config.yaml
  population: 8 # a tiny GA (the paper's-method series)
  generations: 10
  blind_spots: {check_runs: 4} # the check of B1's and B2's blind spots on 4 runs of each policy
benchmark: # 4 runs, 4 random policies
  runs: 4
  random_policies: 4
evolution: # one evolution of each variant, 2 generations of 6 individuals x 2 runs; a tiny hybrid GA
  standard_reps: 1
  model_based_reps: 1
  generations: {A: 2, B1: 2, B2: 2, C: 2}
  population: 6
  reruns: 2
  pr_population: 6
  pr_generations: 10
  threads: 2
online: # one run of 10 robots for 20 s per variant
  cases: [A, B1]
  runs: 1
  robots: 10
  duration: 20.0
  threads: 2
