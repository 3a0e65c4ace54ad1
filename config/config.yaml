# swarmkit: paper-scale configuration (the default of `snakemake -j2 reproduce-paper`).
# Every key is validated against workflow/schemas/config.schema.yaml at start-up: an unknown or mistyped key
# fails before any job runs. Seeds of every run and every optimiser derive from `root_seed`, so results do not
# depend on -j, shard counts or execution order.

root_seed: 2020

# Case studies to run (each is a module under src/swarmkit/cases/).
cases: [A, B1, B2, C]

# Per-case overrides. Any key left out takes the case module's default.
#   duration: simulated time T [s] of training, validation and benchmark runs (A/B: 200, C: 500)
#   train_max_robots: training swarm sizes are U{1..train_max_robots} (A/B: 30, C: 20)
#   benchmark_robots: swarm size of benchmark runs (A/B: 30, C: 20)
#   params: controller parameters (see docs/fidelity.md and src/swarmkit/cases/<case>.py)
case_overrides:
  A: {}
  B1: {}
  B2: {}
  C: {}

# The datasets of every case (paper: 500 training runs; VS1-VS3 100 runs each). VS4 (not in the paper): the
# training set's settings under the pymunk engine (rigid discs), for the sim-to-sim products
# (workflow/rules/sim2sim.smk); leave it out to skip them.
datasets:
  train: {runs: 500, arena: square20, shards: 4}
  vs1: {runs: 100, arena: square20, shards: 1}
  vs2: {runs: 100, arena: square10, shards: 1}
  vs3: {runs: 100, arena: random, shards: 1}
  vs4: {runs: 100, arena: square20, shards: 1, engine: pymunk}

# Model 1 (micro-macro network). hidden/lr default to the paper's Table 1 per case.
model1:
  epochs: 10           # passes over each training run before the next (streaming; see docs/fidelity.md M2)
  batch_size: 32
  record_every: 10     # learning-curve point every this many training runs
  threads: 1           # torch threads; for this small network 1 is faster than 2

# Desired states S_des: "auto" = exhaustive when N <= 20, else DEAP GA.
desired:
  method: auto
  # How a candidate set B is put to Model 1 (docs/optimisation.md). "mixture": each state of B gets 1/n of
  # the robots, the rest stay spread as in training; it scores the sum of each state's effect relative to the
  # average state, which the data identify. It gives the paper's S_des for A ({1..5}) and B2 ({1..14}), B1
  # {1..15}; C's, from one network, depends on Model 1's seed (see the confidence rule below). "binary": the
  # raw 0/1 vector, as the original (its zero point is not identified: C's S_des then holds state 1, a big loss). "fractions": B / sum(B); its maximum is the single
  # best state (docs/fidelity.md, M8).
  query: mixture
  # The confidence rule (docs/optimisation.md §4): Model 1 and members - 1 more networks of its recipe and other
  # seeds each estimate every state's effect; a state may enter S_des only when its effect is positive with
  # one-sided confidence `confidence` over the networks (t bound), and the search runs on their mean. With
  # one network, C's S_des changed with the training seed and held big-loss states; 1 = Model 1 alone.
  members: 15
  confidence: 0.99

# PageRank policy optimisation (docs/optimisation.md). The "PR-based (paper's method)" series of Figs. 7-8 is
# always the GA without pinning, so the difference stays visible.
optimize:
  method: exact        # exact: policy iteration on F_pr's MDP (exact maximum); ga: the paper's GA
  population: 20       # GA sizes (the original's)
  generations: 500
  epsilon: 0.0         # lower bound on every policy entry (the paper's Remark); 0 = none, as the paper
  blind_spots:         # states where Model 2 shows no effect of the action keep the training policy
    pin: true
    delta: 0.05        # threshold on the bootstrap upper bound of max_k TV(A_k(s,.), pooled row)

# Benchmarks (Figs. 7-8): square20, case.benchmark_robots robots, case duration.
benchmark:
  runs: 100                 # runs of the PR-optimised (and evolved) policy
  random_policies: 100      # random policies
  runs_per_random_policy: 1
  threads: 1                # per job: on -j2 two run side by side, between the 1-thread evolutions

# Standard and model-based hybrid evolution (Fig. 11; the standard run rep 0 gives the evolved benchmark of
# Figs. 7-8). Paper scale: population 100, 5 reruns of U{10..19} robots per individual, T = case duration.
evolution:
  standard_reps: 3
  model_based_reps: 3
  generations: {A: 100, B1: 300, B2: 300, C: 100}
  population: 100
  reruns: 5
  robots: [10, 19]           # swarm sizes, inclusive (the original's np.random.randint(10, 20))
  arena: square20
  pr_population: 20          # the hybrid's PageRank GA (the original's sizes)
  pr_generations: 500
  model1_lr: 1.0e-3          # the hybrid's persistent Model 1 (docs/design.md)
  model1_batch_size: 256
  model1_max_samples: 50000
  pr_method: exact           # the hybrid's PageRank optimiser (exact: swarmkit.optimize.mdp; ga: the original's)
  desired_generations: 100
  trig_resync: 20            # headings' cos/sin exact every 20 steps, rotated in between: B/C ~10 % faster,
                             # other bits, same statistics (docs/fidelity.md V10); 1: the exact path
  threads: 1                 # per evolution job: -j2 runs two at once, and the hybrid's serial parts
                             # (Model 1, S_des) leave no core idle; results do not depend on it (tested)

# Online learning (Fig. 12, cases A and B1): each robot starts from a blank Model 2 and the initial policy
# (A: 0.5 per state, B1: uniform rows), counts its transitions and re-optimises its policy for S_des once per
# decision period with a few Nelder-Mead iterations warm-started from its policy (docs/online.md). Variants:
# local (one model per robot) and shared (one per swarm). Leave the section out to skip Fig. 12.
online:
  cases: [A, B1]
  runs: 10
  robots: 30
  duration: 200.0
  arena: square20
  nelder_mead:
    iterations: 10     # per optimisation (the original's ITER_MAX)
    xatol: 1.0e-8      # stop earlier when the simplex and its values are this close (scipy's test)
    fatol: 1.0e-8
  threads: 1           # per job, as the benchmarks' (a 2-thread job waits for two free cores on -j2)
