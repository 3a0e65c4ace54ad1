# The byod example through the workflow (examples/byod/README.md): the data-only case BYOD, its four
# datasets imported from the CSV tables of examples/byod/make_data.py instead of simulated. A whole config
# (with --directory elsewhere config/config.yaml is not read; from the repository root this file updates its
# keys); the table paths are relative to the working directory.
#
#   python examples/byod/make_data.py byod-tables
#   SWARMKIT_CASE_MODULES=examples/byod/byod_case.py snakemake -j2 case_BYOD --configfile examples/byod/config.yaml
root_seed: 0
cases: [BYOD]
datasets: # required by the schema; an imported case simulates none of them
  train: {runs: 1, arena: square20}
  vs1: {runs: 1, arena: square20}
  vs2: {runs: 1, arena: square10}
  vs3: {runs: 1, arena: random}
imports: # train, vs1, vs2, vs3: one table each (docs/formats.md, "Importing your own runs")
  BYOD:
    train: byod-tables/train.csv
    vs1: byod-tables/vs1.csv
    vs2: byod-tables/vs2.csv
    vs3: byod-tables/vs3.csv
inspect:
  threshold: 0.01 # one value for every case (config/config.yaml's mapping names the paper's cases only)
model1:
  record_every: 5
desired: # as the command-line run (run.py): Model 1 alone, its single best state
  query: fractions
  members: 1
optimize:
  method: exact # as config/config.yaml and run.py
