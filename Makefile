# Two entry points for a fresh machine (see README.md):
#   make reproduce   set up .venv, print this machine's projection (swarmkit estimate), run the main job
#                    (snakemake -j2 reproduce-paper, config/config.yaml)
#   make test        set up .venv and run the test suite (make test-slow: the tests marked slow)
#   make test-slurm  the SLURM profile end to end on a local single-node SLURM cluster (root, Debian; README
#                    "On a cluster")
#   make lock        refresh requirements.lock (pip-compile: the newest versions pyproject.toml allows)
#   make test-latest the test suite against the newest allowed versions in .venv-latest, and what moved
VENV ?= .venv
PY := $(VENV)/bin/python
# The exact versions make setup installs (every extra: test and cluster); `make lock` writes it.
LOCK ?= requirements.lock
PIP_SPEC ?= pip==26.3.1
# torch first: on the project's machines this pin takes a local CPU build (2.13.0+cpu, the lock's); elsewhere
# give pip the PyTorch CPU wheel index as an extra index (PIP_EXTRA_INDEX_URL).
TORCH_SPEC ?= torch==2.13.0
JOBS ?= 2
LOCK_VENV ?= .venv-lock
LATEST_VENV ?= .venv-latest
# make test-latest keeps requirements.in's lines as constraints: torch stays the CPU build (an eager upgrade
# otherwise takes the registry's CUDA build and its nvidia packages, 2026-12-24), and the resolver hint holds.
# LATEST_PYTEST_ARGS: pytest's arguments there (empty: the whole suite, as make test).
LATEST_PYTEST_ARGS ?=

.PHONY: setup test test-all test-slow test-slurm test-latest lock reproduce tiny lint bench bench-smoke clean

setup: $(VENV)/.installed

# The lock's exact versions, then swarmkit itself without dependencies (editable), then pip check: an
# environment that is not the lock's fails here rather than in a test.
$(VENV)/.installed: pyproject.toml $(LOCK)
	python3 -m venv $(VENV)
	$(PY) -m pip install --quiet "$(PIP_SPEC)"
	$(PY) -m pip install --quiet "$(TORCH_SPEC)"
	$(PY) -m pip install --quiet -r $(LOCK)
	$(PY) -m pip install --quiet --no-deps --no-build-isolation -e .
	$(PY) -m pip check
	$(PY) -m swarmkit.environment --diff $(LOCK)
	touch $@

# pip-compile in its own venv; --upgrade takes the newest allowed versions (LOCK_UPGRADE= keeps the current
# pins and only adds or drops what pyproject.toml changed).
LOCK_UPGRADE ?= --upgrade
lock:
	test -x $(LOCK_VENV)/bin/pip-compile || { python3 -m venv $(LOCK_VENV) && \
		$(LOCK_VENV)/bin/python -m pip install --quiet "$(PIP_SPEC)" pip-tools==7.7.0; }
	CUSTOM_COMPILE_COMMAND="make lock" $(LOCK_VENV)/bin/pip-compile --quiet $(LOCK_UPGRADE) --strip-extras \
		--allow-unsafe --no-emit-index-url --no-emit-find-links --extra test --extra cluster \
		--output-file $(LOCK) pyproject.toml requirements.in
	sha256sum $(LOCK)

# A scheduled-style check: a fresh venv with the newest versions pyproject.toml allows, what moved since the
# lock, then the test suite there. A failure here, with the lock's suite green, names a release that breaks us.
test-latest:
	rm -rf $(LATEST_VENV)
	python3 -m venv $(LATEST_VENV)
	$(LATEST_VENV)/bin/python -m pip install --quiet --upgrade pip
	$(LATEST_VENV)/bin/python -m pip install --quiet "$(TORCH_SPEC)"
	$(LATEST_VENV)/bin/python -m pip install --quiet --upgrade --upgrade-strategy eager -c requirements.in \
		-e ".[test,cluster]"
	$(LATEST_VENV)/bin/python -m swarmkit.environment --diff $(LOCK)
	$(LATEST_VENV)/bin/pytest -p no:cacheprovider $(LATEST_PYTEST_ARGS)

# Two pytest workers (pytest-xdist): the suite is mostly one process at a time, and its longest test (the tiny
# end-to-end run, tests/conftest.py LONG_FIRST) starts at once on one of them. TEST_WORKERS=0: one process.
TEST_WORKERS ?= 2
test: setup
	$(VENV)/bin/pytest -n $(TEST_WORKERS) --dist worksteal

test-all: setup
	$(VENV)/bin/pytest -m "" -n $(TEST_WORKERS) --dist worksteal

# Only the tests marked slow (make test deselects them): the trig_resync statistics docs/fidelity.md V10 cites,
# the arena-escape property's long run, case D's standalone end to end. CI runs them after make test
# (tests/test_doc_citations.py fails when a document cites a slow test and CI stops running this).
test-slow: setup
	$(VENV)/bin/pytest -m slow -n $(TEST_WORKERS) --dist worksteal

# The lock holds the cluster extra too (snakemake-executor-plugin-slurm): this only checks it is there.
$(VENV)/.installed-cluster: $(VENV)/.installed
	$(PY) -c "import snakemake_executor_plugin_slurm"
	touch $@

# Starts scripts/slurm-local.sh (installs Debian's SLURM packages if missing), runs the tiny configuration
# locally and through profiles/slurm, compares the results, stops the cluster.
test-slurm: $(VENV)/.installed-cluster
	PATH=$(abspath $(VENV))/bin:$$PATH SNAKEMAKE=$(abspath $(VENV))/bin/snakemake scripts/test-slurm.sh

# The projection for this machine first (a calibration of under a minute, cached per machine and code).
# A failed estimate stops here, with its reason above: the same workflow and code would fail in the run
# (a broken config, case module or install), hours later. NO_ESTIMATE=1 skips it.
reproduce: setup
	@if [ -z "$(NO_ESTIMATE)" ]; then \
		PATH=$(abspath $(VENV))/bin:$$PATH $(VENV)/bin/swarmkit estimate reproduce-paper -j $(JOBS) || { \
		echo "make reproduce: stopped: swarmkit estimate failed (its error is above); the workflow was not" \
			"started (NO_ESTIMATE=1 make reproduce runs it without the projection)" >&2; exit 1; }; fi
	PATH=$(abspath $(VENV))/bin:$$PATH $(VENV)/bin/snakemake -j$(JOBS) reproduce-paper

tiny: setup
	PATH=$(abspath $(VENV))/bin:$$PATH $(VENV)/bin/snakemake -j$(JOBS) reproduce-paper --configfile config/test.yaml

lint: setup
	$(VENV)/bin/ruff check src tests benchmarks scripts examples
	PATH=$(abspath $(VENV))/bin:$$PATH $(VENV)/bin/snakemake --lint

# Each benchmark at its smallest size (tests/test_benchmarks.py; minutes, so not in make test nor CI).
bench-smoke: setup
	$(VENV)/bin/pytest -m bench

# Every benchmark at its default size. bench_startup and bench_decisions read a finished run of the tiny
# configuration (its jobs, its PR policies): `make tiny` writes one to results/ (BENCH_RESULTS=DIR for another).
BENCH_RESULTS ?= results
bench: setup
	@test -f $(BENCH_RESULTS)/index.md || { echo "make bench: bench_startup.py and bench_decisions.py need a" \
		"finished run of config/test.yaml in $(BENCH_RESULTS)/ (make tiny; or BENCH_RESULTS=DIR)" >&2; exit 1; }
	for b in benchmarks/bench_*.py; do \
		case $$b in */bench_startup.py|*/bench_decisions.py) set -- --results $(BENCH_RESULTS);; *) set --;; esac; \
		echo "== $$b $$*"; $(PY) $$b "$$@" || exit 1; done

clean:
	rm -rf results .snakemake
