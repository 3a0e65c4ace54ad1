# SLURM profile (README "On a cluster"):
#
#   pip install -e ".[cluster]"                    # snakemake-executor-plugin-slurm
#   snakemake --workflow-profile profiles/slurm reproduce-paper
#
# Use it as the *workflow* profile, as above: it then replaces profiles/default (local runs). With
# `--profile profiles/slurm` Snakemake still loads profiles/default as the workflow profile, and its
# settings win key by key: its default-resources would replace these (no runtime: jobs without --time).
# Site settings from your own global profile (`--profile ~/my-site`, partition, account...) combine
# with this one.
#
# Partition and account: the profile names neither, so jobs go where `sbatch` sends them by default: the
# cluster's default partition and your default account, or SBATCH_PARTITION / SBATCH_ACCOUNT when they
# are set in your environment (sbatch reads them itself). To name them here instead, add
# `slurm_partition: ...` and `slurm_account: ...` under default-resources.
executor: slurm
jobs: 100                     # SLURM jobs queued or running at once
# The most CPUs any one SLURM job asks for: rules' threads and grouped jobs (below) are capped to it, so no
# job asks for more than a node offers. Every rule uses at most 2 threads; on nodes with more CPUs, raise it
# (`--cores 16`) to let a group job run several simulation shards side by side.
cores: 2
rerun-incomplete: true
keep-going: true              # a failed job does not stop the independent ones; rerun to retry it
retries: 1                    # a job killed by SLURM (node failure, preemption) is resubmitted once
latency-wait: 60              # shared file systems can show outputs late
show-failed-logs: true
# SLURM's own logs (job stdout/stderr) of failed jobs: results/slurm-logs/rule_<rule>/<wildcards>/<jobid>.log
# (the rules' logs are in results/<case>/logs/ as in a local run).
slurm-logdir: results/slurm-logs
# The executor reads job states with `sacct` (SLURM accounting); it polls after this many seconds and then
# less often while nothing finishes (up to 180 s). A job cancelled with scancel ("CANCELLED by <uid>" in
# sacct) is not recognised by plugin 2.8.0 and waited for forever: see README "On a cluster"
# (--slurm-status-command squeue, or stop, unlock and rerun).
slurm-init-seconds-before-status-checks: 40
# Every job's runtime (minutes, sbatch --time) and memory (MB, sbatch --mem); rules that need more declare
# it (simulate_shard, combine_dataset, train_model1, evolve) or get it below. threads become
# --cpus-per-task.
default-resources:
  runtime: 30
  mem_mb: 1000
set-resources:
  train_model1:
    runtime: 120
  evolve:
    runtime: 240
  optimize_policy:
    runtime: 60
# Short jobs are grouped, to save SLURM scheduling rounds and Snakemake's start-up in each job (seconds):
# a "data" job makes 4 datasets (their simulation shards, then combine_dataset), a "figures" job 8 figures.
# A group job runs its jobs side by side as far as `cores` allows and the rest after; it asks for the
# widest layer's CPUs and memory and the sum of the layers' runtimes.
groups:
  simulate_shard: data
  combine_dataset: data
  fig4_learning_curve: figures
  fig5_prediction: figures
  fig6_model_convergence: figures
  fig7_benchmark_box: figures
  fig8_benchmark_curves: figures
  fig9_pagerank_original: figures
  fig10_pagerank_change: figures
  fig11_evolution: figures
group-components:
  data: 4
  figures: 8
