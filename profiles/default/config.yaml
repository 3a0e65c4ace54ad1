# Used automatically by `snakemake` run from the repository root (Snakemake >= 8 picks up
# profiles/default). Local execution on the cores given with -j.
rerun-incomplete: true
printshellcmds: false
show-failed-logs: true
keep-going: false
latency-wait: 5
# Rules without their own resources declare these (simulation, training and evolution rules set more).
default-resources:
  mem_mb: 1000
