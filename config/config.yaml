# swarmkit: paper-scale configuration (the default of `snakemake -j2 reproduce-paper`).
#
# Only what differs from a default is here, each with its reason: every other setting takes the default of
# its `setting()` declaration in src/swarmkit/steps/ (the one place a default lives), which the schema
# workflow/schemas/config.schema.yaml (generated: `swarmkit config-schema`) lists with its range and meaning,
# and the workflow fills in at start-up. An unknown or mistyped key fails before any job runs. Seeds of every
# run and every optimiser derive from `root_seed`, so results do not depend on -j, shard counts or order.
#
# Per-case values (duration, swarm sizes, controller parameters) are the case modules'
# (src/swarmkit/cases/<case>.py); `case_overrides: {<case>: {duration: ..., params: {...}}}` changes them.

root_seed: 2020 # required: the root of every seed
cases: [A, B1, B2, C] # required: the paper's four case studies

# Required: the paper's datasets (500 training runs; VS1-VS3 100 runs each). VS4, not in the paper, is the
# training set's settings under the pymunk engine for the sim-to-sim products (workflow/rules/sim2sim.smk);
# leave it out to skip them.
datasets:
  train: {runs: 500, arena: square20, shards: 4} # 500 runs as 4 one-thread jobs side by side (same bytes)
  vs1: {runs: 100, arena: square20}
  vs2: {runs: 100, arena: square10}
  vs3: {runs: 100, arena: random}
  vs4: {runs: 100, arena: square20, engine: pymunk} # rigid discs: the sim-to-sim validation set

desired:
  # "mixture" gives the paper's S_des for A ({1..5}) and B2 ({1..14}), B1 {1..15}; the default "fractions"
  # can only pick the single best state, "binary" (the original's) puts a big-loss state into C's S_des
  # (docs/optimisation.md; docs/fidelity.md, M8).
  query: mixture
  # members (5) and resolve (mean) keep their defaults: S_des is the best set of the mean of 5 networks, the
  # same for >= 4 of 5 seeds on every measured task, its near-tie reported (docs/optimisation.md section 4c).

optimize:
  method: exact # the exact maximum of F_pr (policy iteration); the paper's GA stays the Figs. 7-8 comparison

# The evolutions run (Fig. 11 and the evolved benchmark of Figs. 7-8), every setting at its default (paper
# scale: population 100, 5 reruns of U{10..19} robots, the case modules' generations). The section's presence
# is what adds the evolved series to the sim-to-sim products and Fig. 12 (workflow/rules/common.smk).
evolution: {}

# Online learning (Fig. 12, cases A and B1; docs/online.md): leave the section out to skip the figure.
online:
  cases: [A, B1] # required: the paper's online cases
  threads: 1 # required: per job, as the benchmarks' (a 2-thread job waits for two free cores on -j2)
