# The workflow's start-up: the configuration validated (the schema's defaults filled in) and checked against
# the case modules before any job runs, and the names every rule file uses (cases, datasets, wildcards).
#
# The other shared files, by job (included from the Snakefile in this order, before the rule files):
#   paths.smk       output paths and the products of a case (what the targets collect)
#   args.smk        each rule's `swarmkit` arguments, from the steps' Settings (one helper: step_args)
#   priorities.smk  the jobs' priorities on -j2
#
# Every setting's default is its `setting()` declaration in src/swarmkit/steps/ (the one place it lives):
# workflow/schemas/config.schema.yaml is generated from those (`swarmkit config-schema`; a test fails when it
# is stale), and validation fills its defaults into `config`. What a case module holds (duration, swarm sizes,
# controller parameters) comes from the case module unless `case_overrides` names it.
#
# Case studies: the built-in ones, those of installed packages (entry points `swarmkit.cases`) and the config's
# `case_modules`, loaded here and exported as SWARMKIT_CASE_MODULES to every job (local or SLURM: sbatch
# exports the environment) and to the jobs' worker processes, so that they all find the same cases. A case
# that is not built in is checked by `swarmkit check-case` before any other job of it (simulate.smk).

import copy
import os
import sys
from pathlib import Path

import yaml

from swarmkit.cases import CASES as KNOWN_CASES
from swarmkit.cases import is_builtin
from swarmkit.workflow_config import (
    SCHEMA_PATH,
    check_at_start_up,
    cross_case_partners,
    export_workflow_command,
    import_table,
    import_warnings,
    report_only,
    snakemake_layers,
)
from swarmkit.plots.registry import FIGURES as FIGURE_REGISTRY

#: Whether the config has an `evolution` section of its own (validation adds an empty one with defaults): the
#: sim-to-sim products include the evolved series only then (workflow/rules/sim2sim.smk).
EVOLUTION_CONFIGURED = "evolution" in config

#: The config as Snakemake merged its files (and --config), before validation fills the defaults in: the run
#: record keeps it (below), so that a dry run given it builds this run's DAG.
RUN_CONFIG = copy.deepcopy(config)

# The config validated against the schema (its defaults filled in), its case modules loaded (exported in
# SWARMKIT_CASE_MODULES), and every name it refers to checked (cases, controller parameters, imports, the
# cases of per-case mappings, arenas and wall files): one line per problem, naming the key, the file it came
# from and what was expected, then exit 1 before the DAG is built (swarmkit.workflow_config.layers).
check_at_start_up(
    config,
    snakemake_layers(workflow),
    yaml.safe_load(Path(workflow.basedir, SCHEMA_PATH).read_text(encoding="utf-8")),
)


# The command that runs this workflow, as typed, in SWARMKIT_WORKFLOW_COMMAND: the reproduction report's
# header (its rule is a local rule, run by this process; an environment variable and no rule parameter, so
# that a rerun with other options reruns nothing).
export_workflow_command(sys.argv)
# SWARMKIT_CASE_MODULES: the config's case modules (check_at_start_up loaded them); empty: none but the
# installed ones.
os.environ.setdefault("SWARMKIT_CASE_MODULES", "")


envvars:
    "PATH",
    "SWARMKIT_CASE_MODULES",


# The rules call `swarmkit`: make the one installed beside this Snakemake found even when Snakemake was started
# by its path (.venv/bin/snakemake) without activating the environment.
_bin = os.path.dirname(sys.executable)
if _bin not in os.environ.get("PATH", "").split(os.pathsep):
    os.environ["PATH"] = _bin + os.pathsep + os.environ.get("PATH", "")

RESULTS = "results"
#: Whether this process only writes Snakemake's HTML report (`snakemake --report FILE [TARGET]`): the targets
#: then collect only the products that exist (paths.smk, `made`), so that a report after a partial run shows
#: what it made instead of failing on the first figure it did not make.
REPORT_ONLY = report_only(sys.argv)
CASES = list(config["cases"])
#: Cases whose datasets are imported (workflow/rules/import.smk), the data-only ones (no controller: the steps
#: that need a simulator are left out for them, paths.smk) and the others.
IMPORTED_CASES = [c for c in CASES if c in config["imports"]]
DATA_ONLY_CASES = [c for c in CASES if not KNOWN_CASES[c].simulable]
SIMULATED_CASES = [c for c in CASES if c not in DATA_ONLY_CASES]
# An imported training set without transitions (no action column, no decisions or counts given): said now,
# before the first job, and not only when its model2 job stops (swarmkit.workflow_config.import_warnings).
for _line in import_warnings(config):
    print(_line, file=sys.stderr)
for _case in DATA_ONLY_CASES:
    print(f"case {_case} is data-only (datasets imported): no benchmarks, evolutions, VS4 and sim-to-sim, "
          "or online learning for it", file=sys.stderr)
#: The configured cases that swarmkit does not ship: `swarmkit check-case` runs before their other jobs.
EXTERNAL_CASES = [c for c in CASES if not is_builtin(c)]

DATASETS = ["train", "vs1", "vs2", "vs3"] + (["vs4"] if "vs4" in config["datasets"] else [])
VALIDATION_SETS = ["vs1", "vs2", "vs3"]
TABLES = ["runs", "log", "transitions"]
#: Each case's partner with the same local-state space, whose Model 1 is cross-validated on it (paper Fig. 4:
#: B1 <-> B2): the first other configured case with the same state labels.
CROSS_PAIRS = cross_case_partners(CASES, KNOWN_CASES)
ROOT_SEED = config["root_seed"]
#: Whether the config has an `online` section of its own (validation adds none): Fig. 12 is drawn only then.
ONLINE_CASES = [c for c in config["online"]["cases"] if c in CASES] if "online" in config else []
#: The online optimisers run for each of them and drawn in Fig. 12 (`online.methods`).
ONLINE_METHODS = config["online"]["methods"] if "online" in config else []


# The run's own record, results/logs/run.json: its targets, -j, config files and config, written when its
# jobs start (a dry run writes none), so that `swarmkit progress results/` follows this run without being told
# its target or config (swarmkit.eta.record.write_run_record). Never an input: no output depends on it.
onstart:
    from swarmkit.eta.record import write_run_record

    write_run_record(RESULTS, workflow, RUN_CONFIG)


wildcard_constraints:
    case="|".join(KNOWN_CASES),
    dataset="|".join(DATASETS),
    shard=r"\d+",
    variant="standard|model-based|local|shared",  # evolve.smk, online.smk
    method="exact|nelder-mead",  # online.smk
    rep=r"\d+",

# The task suite (workflow/rules/suite.smk, docs/task-suite.md).
#: Model 1 networks whose S_des the table compares (issue 33: "S_des stable for >= 4 of 5 seeds").
SUITE_SEEDS = 5
#: The blind-spot rule's two settings, as the suite's files name them.
BLIND_CHOICES = {"pinned": True, "unpinned": False}
