# Helpers shared by the rules: configuration validation and start-up checks, per-case settings, output paths.
#
# Settings: every value a rule passes to a `swarmkit` command is read with `lookup(dpath=..., within=config)`
# after `validate(..., set_default=True)` has filled the schema's defaults; each schema default equals the
# default of its `swarmkit.steps.<step>.Settings` field (tests/test_settings.py), the one home of a default.
# What a case module holds (duration, swarm sizes, controller parameters) comes from the case module unless
# `case_overrides` names it.

import os
import sys
from pathlib import Path

from snakemake.utils import validate

from swarmkit.cases import CASES as KNOWN_CASES
from swarmkit.errors import SwarmkitError
from swarmkit.plots.registry import FIGURES as FIGURE_REGISTRY

#: Whether the config has an `evolution` section of its own (validation adds an empty one with defaults): the
#: sim-to-sim products include the evolved series only then (workflow/rules/sim2sim.smk).
EVOLUTION_CONFIGURED = "evolution" in config

validate(config, schema="../schemas/config.schema.yaml", set_default=True)


envvars:
    "PATH",


# The rules call `swarmkit`: make the one installed beside this Snakemake found even when Snakemake was started
# by its path (.venv/bin/snakemake) without activating the environment.
_bin = os.path.dirname(sys.executable)
if _bin not in os.environ.get("PATH", "").split(os.pathsep):
    os.environ["PATH"] = _bin + os.pathsep + os.environ.get("PATH", "")

RESULTS = "results"
CASES = list(config["cases"])
_unknown = [c for c in CASES if c not in KNOWN_CASES]
if _unknown:
    raise ValueError(
        f"config key 'cases': unknown case(s) {', '.join(_unknown)}; expected some of {', '.join(KNOWN_CASES)}"
    )
# Controller-parameter names are checked against the case modules here, at start-up, before any job runs.
for _c, _override in config["case_overrides"].items():
    if _c not in KNOWN_CASES:
        raise ValueError(f"config key 'case_overrides.{_c}': unknown case; expected one of {', '.join(KNOWN_CASES)}")
    try:
        KNOWN_CASES[_c].with_params(**_override.get("params", {}))
    except SwarmkitError as _err:
        raise ValueError(f"config key 'case_overrides.{_c}.params': {_err}") from None


def per_case(path, case):
    """A setting that is one value for every case or a mapping case -> value (`evolution.generations`)."""
    value = lookup(dpath=path, within=config)
    return value[case] if isinstance(value, dict) else value


# A per-case mapping must name every configured case (no fallback value: that would be a second default).
for _path in ("inspect/threshold", "evolution/generations"):
    _value = lookup(dpath=_path, within=config, default=None)  # absent: the case modules' values
    _missing = [c for c in CASES if isinstance(_value, dict) and c not in _value]
    _key = ".".join(_path.split("/"))
    if _missing:
        raise ValueError(
            f"config key '{_key}': no value for case(s) {', '.join(_missing)}; "
            "give one number for every case or a mapping that names every configured case"
        )

DATASETS = ["train", "vs1", "vs2", "vs3"] + (["vs4"] if "vs4" in config["datasets"] else [])
VALIDATION_SETS = ["vs1", "vs2", "vs3"]
TABLES = ["runs", "log", "transitions"]
#: Pairs of cases with the same local-state space whose Model 1 is cross-validated (paper Fig. 4).
CROSS_PAIRS = {"B1": "B2", "B2": "B1"}
ROOT_SEED = config["root_seed"]


wildcard_constraints:
    case="|".join(KNOWN_CASES),
    dataset="|".join(DATASETS),
    shard=r"\d+",
    variant="standard|model-based|local|shared",  # evolve.smk, online.smk
    rep=r"\d+",


def case_setting(case, key):
    """A case's setting: the config's override, else the case module's default."""
    override = config["case_overrides"].get(case, {})
    if key in override:
        return override[key]
    return getattr(KNOWN_CASES[case], key)


def case_params_args(case):
    """`--param name=value` arguments for the case's controller-parameter overrides."""
    params = config["case_overrides"].get(case, {}).get("params", {})
    return " ".join(f"--param {k}={v}" for k, v in sorted(params.items()))


def n_shards(dataset):
    return int(lookup(dpath=f"datasets/{dataset}/shards", within=config))


#: Datasets simulated in one job, and those simulated by shards (`datasets.<name>.shards`).
ONE_SHARD = [d for d in DATASETS if n_shards(d) == 1]
SHARDED = [d for d in DATASETS if n_shards(d) > 1]


def dataset_choice(names):
    """A wildcard pattern matching exactly these dataset names (none: a pattern that matches nothing)."""
    return "|".join(names) if names else "(?!)"


#: What a simulation job needs from the config and the case module: simulate_dataset's and simulate_shard's
#: (simulate.smk).
SIMULATE_PARAMS = dict(
    runs=lookup(dpath="datasets/{dataset}/runs", within=config),
    arena=lookup(dpath="datasets/{dataset}/arena", within=config),
    engine=lookup(dpath="datasets/{dataset}/engine", within=config),
    duration=lambda w: case_setting(w.case, "duration"),
    max_robots=lambda w: case_setting(w.case, "train_max_robots"),
    extra=lambda w: case_params_args(w.case),
    seed=lookup(dpath="root_seed", within=config),
)
SIMULATE_SHELL = (
    "swarmkit simulate {wildcards.case} --engine {params.engine} --dataset {wildcards.dataset}"
    " --runs {params.runs}"
    " --robots 1-{params.max_robots} --duration {params.duration} --arena {params.arena}"
    " --policy random --seed {params.seed} --threads {threads} --no-progress {params.extra}"
)


def dataset_dir(case, dataset):
    return f"{RESULTS}/{case}/data/{dataset}"


def dataset_tables(case, dataset):
    return [f"{dataset_dir(case, dataset)}/{t}.parquet" for t in TABLES]


#: Networks of the S_des confidence rule, Model 1 included (1: Model 1 alone; docs/optimisation.md §4).
DESIRED_MEMBERS = int(lookup(dpath="desired/members", within=config))


def member_files(case):
    """Model 1's extra networks 1..K-1 of the S_des confidence rule (none when desired.members is 1)."""
    return [f"{RESULTS}/{case}/model1/members/member{k}.pt" for k in range(1, DESIRED_MEMBERS)]


def cross_case(case):
    other = CROSS_PAIRS.get(case)
    return other if other in CASES else None


#: Figures that need the evolutions (the "Simulation-based" series, Fig. 11, and Fig. 12's evolved reference
#: line of A); Figs. 7-8 and 12 also have a `_standalone` variant without it.
EVOLUTION_FIGURES = ("benchmark-box", "benchmark-curves", "evolution", "online")
STANDALONE_VARIANTS = ("benchmark-box", "benchmark-curves", "online")


def case_figures(case):
    """The registry's figures of one case that the workflow draws (workflow/rules/figures.smk)."""
    from swarmkit.plots.registry import expected_for

    return [
        spec
        for spec in expected_for(case)
        if spec.name in FIGURE_INPUTS and (spec.name != "online" or case in ONLINE_CASES)
    ]


# The products of a case, by rule outputs. These are called when the targets are built (figures.smk,
# reproduction.smk, the Snakefile), after the rules they name are defined.


def figure_files(case, spec, suffix=""):
    """A figure's PNG and PDF (the figure rule of figures.smk)."""
    return expand(rules.figure.output, case=case, stem=spec.stem, suffix=suffix)


def sim2sim_outputs(case):
    """The sim-to-sim products of one case (workflow/rules/sim2sim.smk), when VS4 is configured."""
    if "vs4" not in config["datasets"]:
        return []
    return expand([rules.sim2sim_case.output.table, rules.sim2sim_case.output.png], case=case)


def case_outputs(case):
    """Every product of one case study."""
    return (
        [path for spec in case_figures(case) for path in figure_files(case, spec)]
        + expand(
            [rules.verify_policy.output.md, rules.verify_policy.output.json, rules.optimize_policy.output[0]],
            case=case,
        )
        + inspect_outputs(case)
        + sim2sim_outputs(case)
    )


#: The pictures of `swarmkit inspect` (inspect.smk): a PNG and a PDF each, in results/<case>/inspect/.
INSPECT_PICTURES = ("policy_heatmap", "transition_graph", "counterexamples")


def inspect_outputs(case):
    """The policy and its transition graph as pictures (PNG, PDF) and the graph as DOT (inspect.smk)."""
    return expand(list(rules.inspect_policy.output), case=case)


def inspect_output(name, subcategory):
    return report(
        f"{RESULTS}/{{case}}/inspect/{name}.png",
        caption=f"../report/inspect_{name}.rst",
        category="{case}",
        subcategory=f"Inspect: {subcategory}",
    )


def standalone_outputs(case):
    """The standalone pipeline of one case (paper Figs. 4-6, 9-10, Table 2, PR and random benchmarks):
    everything but the evolutions."""
    figs = [p for spec in case_figures(case) if spec.name not in EVOLUTION_FIGURES for p in figure_files(case, spec)]
    figs += [p for spec in case_figures(case) if spec.name in STANDALONE_VARIANTS for p in figure_files(case, spec, "_standalone")]
    tables = [rules.verify_policy.output.md, rules.verify_policy.output.json]
    tables += [rules.benchmark_pr.output[0], rules.benchmark_pr_paper.output[0], rules.benchmark_random.output[0]]
    return figs + expand(tables, case=case) + inspect_outputs(case)


def all_case_outputs(cases):
    return [path for case in cases for path in case_outputs(case)]


# ---------------------------------------------------------------- rule helpers (by rule file)
# They refer to `rules.<name>.output` when called, i.e. after every rule file is included.


def blind_spot_args(wildcards):
    """`--blind-spot-delta` for `swarmkit optimize` when blind spots are pinned (config optimize.blind_spots)."""
    spots = lookup(dpath="optimize/blind_spots", within=config)
    return f"--blind-spot-delta {spots['delta']}" if spots["pin"] else ""


#: `swarmkit evolve` options taken as they are from the config's `evolution` section.
EVOLUTION_FLAGS = {
    "--population": "population",
    "--reruns": "reruns",
    "--arena": "arena",
    "--pr-population": "pr_population",
    "--pr-generations": "pr_generations",
    "--model1-lr": "model1_lr",
    "--model1-batch-size": "model1_batch_size",
    "--model1-max-samples": "model1_max_samples",
    "--pr-method": "pr_method",
    "--desired-generations": "desired_generations",
    "--trig-resync": "trig_resync",
}


def evolve_args(wildcards):
    """The settings of one evolution as `swarmkit evolve` options."""
    args = [f"{flag} {lookup(dpath=f'evolution/{key}', within=config)}" for flag, key in EVOLUTION_FLAGS.items()]
    robots = "-".join(str(int(n)) for n in lookup(dpath="evolution/robots", within=config))
    args += [
        f"--robots {robots}",
        f"--duration {case_setting(wildcards.case, 'duration')}",
        f"--seed {ROOT_SEED}",
        case_params_args(wildcards.case),
    ]
    if "generations" in config["evolution"]:  # else the case module's (swarmkit.cases, paper Fig. 11)
        args.append(f"--generations {per_case('evolution/generations', wildcards.case)}")
    return " ".join(a for a in args if a)


def evolve_priority_of(case, variant):
    """The longest evolutions first, so that on -j2 no long one starts late and leaves a tail: by generations
    x T (B1/B2 300 x 200 s, C 100 x 500 s, A 100 x 200 s), the hybrid's a little before the standard one.
    Positive, above the other jobs' default 0 (snakemake's MILP scheduler would leave a job of negative
    priority unscheduled while it could); benchmarks/bench_reproduce.py schedules with these priorities."""
    if "generations" in config["evolution"]:
        gens = int(per_case("evolution/generations", case))
    else:
        gens = int(KNOWN_CASES[case].evolution_generations)
    size = gens * float(case_setting(case, "duration")) / 1000.0
    return max(1, int(size)) + (1 if variant == "model-based" else 0)


def evolve_priority(wildcards):
    """The evolve rule's priority (see evolve_priority_of)."""
    return evolve_priority_of(wildcards.case, wildcards.variant)


#: The priority of every job that does not wait for an evolution: the datasets, Model 1 and its ensemble
#: members, and the whole standalone framework after them (Model 2, S_des, the optimisers, verification,
#: the PR-based and random benchmarks under both engines, online learning, the figures that need no
#: evolution). On -j2 they run first and the 24 evolutions fill the cores around and after them: C's
#: 12-minute members training does not wait for the last evolution, and a user sees Table 2 and the figures
#: that need no evolution early in the run instead of at its end (docs/performance.md, "Scheduling").
#: Snakemake's scheduler maximises the SUM of the priorities of the jobs it starts together, so such a job
#: must outrank any two evolutions together (with 100 against two evolutions of 61, a measured run started
#: the evolutions first). Such jobs also run on one thread (`benchmark.threads`, `online.threads`): a
#: 2-thread job waits for two free cores at once, which two 1-thread evolutions rarely leave.
CHAIN_PRIORITY = 1 + 2 * max(evolve_priority_of(c, v) for c in CASES for v in ("standard", "model-based"))


def figure_priority(wildcards):
    """CHAIN_PRIORITY for a figure drawn from no evolution's output, so that it is drawn as soon as its
    tables exist; 0 for one that needs an evolution (Fig. 11, the benchmarks with the evolved series,
    A's Fig. 12), which waits for it anyway. FIGURE_INPUTS and _BY_STEM are figures.smk's."""
    evolved = set(evolution_logbooks(wildcards)) | set(expand(rules.benchmark_evolved.output[0], case=wildcards.case))
    needs_evolution = not evolved.isdisjoint(FIGURE_INPUTS[_BY_STEM[wildcards.stem].name](wildcards))
    return 0 if needs_evolution else CHAIN_PRIORITY


def evolution_logbooks(wildcards):
    """Every evolution's logbook of one case (Fig. 11)."""
    reps = {"standard": "standard_reps", "model-based": "model_based_reps"}
    n = {variant: lookup(dpath=f"evolution/{key}", within=config) for variant, key in reps.items()}
    return [
        logbook
        for variant in reps
        for logbook in expand(rules.evolve.output.logbook, case=wildcards.case, variant=variant, rep=range(n[variant]))
    ]


def benchmark_case_args(wildcards):
    """The case's swarm size, duration, root seed and controller parameters as `swarmkit benchmark` options."""
    return (
        f"--robots {case_setting(wildcards.case, 'benchmark_robots')}"
        f" --duration {case_setting(wildcards.case, 'duration')} --seed {ROOT_SEED}"
    ) + (f" {case_params_args(wildcards.case)}" if case_params_args(wildcards.case) else "")


def learning_curve_inputs(wildcards):
    curves = expand(rules.train_model1.output.curve, case=wildcards.case)
    if cross_case(wildcards.case):
        curves += expand(rules.cross_case_curve.output[0], case=wildcards.case, vs=VALIDATION_SETS)
    if "vs4" in config["datasets"]:  # Model 1 on the pymunk validation set (workflow/rules/sim2sim.smk)
        curves += expand(rules.model1_curve_pymunk.output[0], case=wildcards.case, dataset="vs4")
    return curves


def benchmark_inputs(wildcards):
    """Random, PR-based, the paper's method (GA, no pins) and, but for `_standalone`, the evolved policy."""
    tables = [rules.benchmark_random.output[0], rules.benchmark_pr.output[0], rules.benchmark_pr_paper.output[0]]
    if wildcards.suffix != "_standalone":
        tables.append(rules.benchmark_evolved.output[0])
    return expand(tables, case=wildcards.case)


# --- online learning (workflow/rules/online.smk, paper Fig. 12) ---
#: Whether the config has an `online` section of its own (validation adds none): Fig. 12 is drawn only then.
ONLINE_CASES = [c for c in lookup(dpath="online/cases", within=config) if c in CASES] if "online" in config else []


def online_figure_inputs(wildcards):
    """Fig. 12's tables: both variants' runs, then the benchmarks drawn as reference lines (the PR-based
    policy, and for A the evolved policy when the evolutions are configured)."""
    tables = expand(rules.online.output.table, case=wildcards.case, variant=["local", "shared"])
    tables += expand(rules.benchmark_pr.output[0], case=wildcards.case)
    if wildcards.case == "A" and EVOLUTION_CONFIGURED and wildcards.suffix != "_standalone":
        tables += expand(rules.benchmark_evolved.output[0], case=wildcards.case)
    return tables


def online_args(wildcards):
    """The `online` section's settings as `swarmkit online` options."""
    nm = lookup(dpath="online/nelder_mead", within=config)
    args = [f"--{key} {lookup(dpath=f'online/{key}', within=config)}" for key in ("runs", "robots", "duration", "arena")]
    args += [f"--{key} {nm[key]}" for key in ("iterations", "xatol", "fatol")]
    args += [f"--seed {ROOT_SEED}", case_params_args(wildcards.case)]
    return " ".join(a for a in args if a)
