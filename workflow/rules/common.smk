# Helpers shared by the rules: configuration validation, per-case settings, output paths.

import os
import sys
from pathlib import Path

from snakemake.utils import validate

from swarmkit.cases import CASES as KNOWN_CASES

validate(config, schema="../schemas/config.schema.yaml")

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
for _c in config.get("case_overrides", {}):
    if _c not in KNOWN_CASES:
        raise ValueError(f"config key 'case_overrides.{_c}': unknown case; expected one of {', '.join(KNOWN_CASES)}")
DATASETS = ["train", "vs1", "vs2", "vs3"] + (["vs4"] if "vs4" in config["datasets"] else [])
VALIDATION_SETS = ["vs1", "vs2", "vs3"]
TABLES = ["runs", "log", "transitions"]
#: Pairs of cases with the same local-state space whose Model 1 is cross-validated (paper Fig. 4).
CROSS_PAIRS = {"B1": "B2", "B2": "B1"}


wildcard_constraints:
    case="|".join(KNOWN_CASES),
    dataset="|".join(DATASETS),
    shard=r"\d+",


def case_setting(case, key):
    """A case's setting: the config's override, else the case module's default."""
    override = config.get("case_overrides", {}).get(case, {})
    if key in override:
        return override[key]
    return getattr(KNOWN_CASES[case], key)


def case_params_args(case):
    """`--param name=value` arguments for the case's controller-parameter overrides."""
    params = config.get("case_overrides", {}).get(case, {}).get("params", {})
    return " ".join(f"--param {k}={v}" for k, v in sorted(params.items()))


def dataset_setting(dataset, key, default=None):
    return config["datasets"][dataset].get(key, default)


def n_shards(dataset):
    return int(dataset_setting(dataset, "shards", 1))


def dataset_dir(case, dataset):
    return f"{RESULTS}/{case}/data/{dataset}"


def dataset_tables(case, dataset):
    return [f"{dataset_dir(case, dataset)}/{t}.parquet" for t in TABLES]


def cross_case(case):
    other = CROSS_PAIRS.get(case)
    return other if other in CASES else None


def figure(case, name):
    return f"{RESULTS}/{case}/figures/{name}.png"


FIGURES = {
    "fig4": "fig4_learning_curve",
    "fig5": "fig5_prediction",
    "fig6": "fig6_model_convergence",
    "fig7": "fig7_benchmark_box",
    "fig8": "fig8_benchmark_curves",
    "fig9": "fig9_pagerank_original",
    "fig10": "fig10_pagerank_change",
    "fig11": "fig11_evolution",
}


def sim2sim_outputs(case):
    """The sim-to-sim products of one case (workflow/rules/sim2sim.smk), when VS4 is configured."""
    if "vs4" not in config["datasets"]:
        return []
    return [f"{RESULTS}/{case}/sim2sim.csv", figure(case, "sim2sim_box")]


def case_outputs(case):
    """Every product of one case study."""
    return [figure(case, name) for name in FIGURES.values()] + [
        f"{RESULTS}/{case}/verification.md",
        f"{RESULTS}/{case}/verification.json",
        f"{RESULTS}/{case}/policy_pr.yaml",
    ] + inspect_outputs(case) + sim2sim_outputs(case) + online_outputs(case)


#: The pictures of `swarmkit inspect` (inspect.smk): a PNG and a PDF each, in results/<case>/inspect/.
INSPECT_PICTURES = ("policy_heatmap", "transition_graph", "counterexamples")


def inspect_outputs(case):
    """The policy and its transition graph as pictures (PNG, PDF) and the graph as DOT."""
    return [f"{RESULTS}/{case}/inspect/{name}.{ext}" for name in INSPECT_PICTURES for ext in ("png", "pdf")] + [
        f"{RESULTS}/{case}/inspect/transition_graph.dot"
    ]


#: Per-case edge thresholds when the config gives none: A's robots rarely leave a state (its transitions are
#: small), C's environment graph is dense (at 0.02 it has about 450 edges).
INSPECT_THRESHOLDS = {"A": 0.01, "B1": 0.02, "B2": 0.02, "C": 0.05}


def inspect_threshold(case):
    """The config's `inspect.threshold` (a number for every case, or a mapping case -> number)."""
    value = config.get("inspect", {}).get("threshold", INSPECT_THRESHOLDS)
    if isinstance(value, dict):
        return value.get(case, INSPECT_THRESHOLDS.get(case, 0.02))
    return value


def inspect_output(name, subcategory):
    return report(
        f"{RESULTS}/{{case}}/inspect/{name}.png",
        caption=f"../report/inspect_{name}.rst",
        category="{case}",
        subcategory=f"Inspect: {subcategory}",
    )


#: Figures that need the evolutions (the "Simulation-based" series and Fig. 11).
EVOLUTION_FIGURES = ("fig7", "fig8", "fig11")


def standalone_outputs(case):
    """The standalone pipeline of one case (paper Figs. 4-6, 9-10, Table 2, PR and random benchmarks):
    everything but the evolutions."""
    figs = [figure(case, name) for key, name in FIGURES.items() if key not in EVOLUTION_FIGURES]
    figs += [figure(case, f"{FIGURES[key]}_standalone") for key in ("fig7", "fig8")]
    return figs + [
        f"{RESULTS}/{case}/verification.md",
        f"{RESULTS}/{case}/verification.json",
        f"{RESULTS}/{case}/benchmark/pr.parquet",
        f"{RESULTS}/{case}/benchmark/pr_paper.parquet",
        f"{RESULTS}/{case}/benchmark/random.parquet",
    ] + inspect_outputs(case)


def all_case_outputs(cases):
    return [path for case in cases for path in case_outputs(case)]


def figure_output(name):
    return report(
        f"{RESULTS}/{{case}}/figures/{name}.png",
        caption=f"../report/{name.split('_')[0]}.rst",
        category="{case}",
        subcategory=name.split("_")[0].replace("fig", "Figure "),
    )


def learning_curve_inputs(wildcards):
    curves = [f"{RESULTS}/{wildcards.case}/model1/learning_curve.csv"]
    if cross_case(wildcards.case):
        curves += [f"{RESULTS}/{wildcards.case}/model1/cross_{vs}.csv" for vs in VALIDATION_SETS]
    if "vs4" in config["datasets"]:  # Model 1 on the pymunk validation set (workflow/rules/sim2sim.smk)
        curves.append(f"{RESULTS}/{wildcards.case}/model1/curve_vs4.csv")
    return curves


def standalone_benchmark_inputs(wildcards):
    """Benchmark tables of the standalone framework: random, PR-based, and the paper's method (GA, no pins)."""
    return [
        f"{RESULTS}/{wildcards.case}/benchmark/random.parquet",
        f"{RESULTS}/{wildcards.case}/benchmark/pr.parquet",
        f"{RESULTS}/{wildcards.case}/benchmark/pr_paper.parquet",
    ]


def benchmark_inputs(wildcards):
    """Every benchmark series of Figs. 7-8, the evolved policy ("Simulation-based") included."""
    return standalone_benchmark_inputs(wildcards) + [f"{RESULTS}/{wildcards.case}/benchmark/evolved.parquet"]


def blind_spot_args(wildcards):
    """`--blind-spot-delta` for `swarmkit optimize` when blind spots are pinned (config optimize.blind_spots)."""
    spots = config["optimize"].get("blind_spots", {})
    return f"--blind-spot-delta {spots.get('delta', 0.05)}" if spots.get("pin", True) else ""


# --- online learning (workflow/rules/online.smk, paper Fig. 12) ---
ONLINE = config.get("online")
ONLINE_CASES = [c for c in ONLINE.get("cases", ["A", "B1"]) if c in CASES] if ONLINE else []
ONLINE_VARIANTS = ["local", "shared"]


wildcard_constraints:
    variant="|".join(ONLINE_VARIANTS),


def online_outputs(case):
    """Fig. 12 of a case, when online learning is configured for it (added to case_outputs)."""
    return [figure(case, "fig12_online")] if case in ONLINE_CASES else []


def online_references(wildcards):
    """The benchmark tables whose mean F_g at the end is drawn as a reference line."""
    refs = [f"{RESULTS}/{wildcards.case}/benchmark/pr.parquet"]
    if wildcards.case == "A" and config.get("evolution"):
        refs.append(f"{RESULTS}/A/benchmark/evolved.parquet")
    return refs
