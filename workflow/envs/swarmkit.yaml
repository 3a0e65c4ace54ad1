# Software environment of every rule, for `snakemake --sdm conda`: swarmkit and its dependencies.
# Without --sdm conda (the default) the rules use the environment snakemake runs in (`make setup`'s .venv).
channels:
  - conda-forge
  - nodefaults
dependencies:
  - python=3.11
  - pip
  - pip:
      - -e ../..
