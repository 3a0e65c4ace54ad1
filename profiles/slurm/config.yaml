# SLURM profile: `snakemake --profile profiles/slurm reproduce-paper`
# Needs `pip install snakemake-executor-plugin-slurm` (the `cluster` extra: pip install -e ".[cluster]").
executor: slurm
jobs: 100                 # concurrent SLURM jobs
rerun-incomplete: true
latency-wait: 60
retries: 1
default-resources:
  slurm_partition: "compute"     # change to your cluster's partition
  slurm_account: ""              # set if your cluster needs one
  runtime: 30                    # minutes
  mem_mb: 2000
  cpus_per_task: 1
# Simulation shards are short: group them so one SLURM job runs several (per-job overhead is seconds on SLURM).
groups:
  simulate_shard: sim
group-components:
  sim: 8
set-resources:
  train_model1:
    runtime: 60
    mem_mb: 4000
  optimize_policy:
    runtime: 30
