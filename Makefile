# Two entry points for a fresh machine (see README.md):
#   make reproduce   set up .venv, print this machine's projection (swarmkit estimate), run the main job
#                    (snakemake -j2 reproduce-paper, config/config.yaml)
#   make test        set up .venv and run the test suite
#   make test-slurm  the SLURM profile end to end on a local single-node SLURM cluster (root, Debian; README
#                    "On a cluster")
VENV ?= .venv
PY := $(VENV)/bin/python
# torch first: on the project's machines this pin takes a local CPU build; elsewhere it comes from the registry.
TORCH_SPEC ?= torch==2.13.0
JOBS ?= 2

.PHONY: setup test test-all test-slurm reproduce tiny lint bench clean

setup: $(VENV)/.installed

$(VENV)/.installed: pyproject.toml
	python3 -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet "$(TORCH_SPEC)"
	$(PY) -m pip install --quiet -e ".[test]"
	touch $@

test: setup
	$(VENV)/bin/pytest

test-all: setup
	$(VENV)/bin/pytest -m ""

$(VENV)/.installed-cluster: $(VENV)/.installed
	$(PY) -m pip install --quiet -e ".[test,cluster]"
	touch $@

# Starts scripts/slurm-local.sh (installs Debian's SLURM packages if missing), runs the tiny configuration
# locally and through profiles/slurm, compares the results, stops the cluster.
test-slurm: $(VENV)/.installed-cluster
	PATH=$(abspath $(VENV))/bin:$$PATH SNAKEMAKE=$(abspath $(VENV))/bin/snakemake scripts/test-slurm.sh

# The projection for this machine first (a calibration of under a minute, cached per machine and code):
# a failed estimate says so and the run goes on.
reproduce: setup
	-PATH=$(abspath $(VENV))/bin:$$PATH $(VENV)/bin/swarmkit estimate reproduce-paper -j $(JOBS) \
		|| echo "make reproduce: the estimate failed (above); running the workflow anyway"
	PATH=$(abspath $(VENV))/bin:$$PATH $(VENV)/bin/snakemake -j$(JOBS) reproduce-paper

tiny: setup
	PATH=$(abspath $(VENV))/bin:$$PATH $(VENV)/bin/snakemake -j$(JOBS) reproduce-paper --configfile config/test.yaml

lint: setup
	$(VENV)/bin/ruff check src tests benchmarks
	PATH=$(abspath $(VENV))/bin:$$PATH $(VENV)/bin/snakemake --lint

bench: setup
	for b in benchmarks/bench_*.py; do $(PY) $$b || exit 1; done

clean:
	rm -rf results .snakemake
