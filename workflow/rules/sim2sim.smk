# Sim-to-sim (a second physics for the same controllers): VS4 and the benchmarks under the pymunk engine.
#
# VS4 (`datasets.vs4`, `engine: pymunk`): the training set's settings (square20, random policies, U{1..max}
# robots, the case's T) simulated with rigid discs; Model 1's correlation on it is one more line of Fig. 4.
# The PR-based, random and (with `evolution` configured) evolved benchmarks are rerun under pymunk with the
# same seeds as under numba (so the same spawns), and `swarmkit sim2sim` sets both side by side: a table per
# case, one for all cases (results/sim2sim.csv) and a box-plot figure per case.

#: Datasets simulated with the pymunk engine (config `datasets.<name>.engine: pymunk`).
PYMUNK_DATASETS = [d for d, s in config["datasets"].items() if s.get("engine", "numba") == "pymunk"]
#: Series benchmarked under both engines: file stem (benchmark/<stem>.parquet) -> series name.
SIM2SIM_SERIES = {"pr": "PR-based", "random": "Random"}
if "evolution" in config:
    SIM2SIM_SERIES["evolved"] = "Simulation-based"


rule model1_curve_pymunk:
    """Model 1 (trained on the numba training set) on a pymunk dataset, over its training snapshots: the
    "VS4, pymunk" line of Fig. 4."""
    input:
        model=f"{RESULTS}/{{case}}/model1/model1.pt",
        data=lambda w: dataset_tables(w.case, w.dataset),
    output:
        f"{RESULTS}/{{case}}/model1/curve_{{dataset}}.csv",
    log:
        f"{RESULTS}/{{case}}/logs/model1_curve_{{dataset}}.log",
    wildcard_constraints:
        dataset="|".join(PYMUNK_DATASETS) or "(?!)",
    params:
        data=lambda w: dataset_dir(w.case, w.dataset),
        name=lambda w: f"{w.dataset.upper()}, pymunk",
    conda:
        "../envs/swarmkit.yaml"
    shell:
        "swarmkit evaluate-model1 --model {input.model} --data {params.data} --curve"
        " --name '{params.name}' --out {output} 2> {log}"


rule benchmark_pymunk:
    """A benchmark series (PR-based, random, evolved) rerun under pymunk, with the numba series' seeds."""
    input:
        lambda w: {
            "pr": [f"{RESULTS}/{w.case}/policy_pr.yaml"],
            "evolved": [f"{RESULTS}/{w.case}/evolution/standard_0.yaml"],
        }.get(w.series, []),
    output:
        f"{RESULTS}/{{case}}/benchmark/pymunk_{{series}}.parquet",
    log:
        f"{RESULTS}/{{case}}/logs/benchmark_pymunk_{{series}}.log",
    wildcard_constraints:
        series="|".join(SIM2SIM_SERIES),
    params:
        policy=lambda w, input: input[0] if input else "random",
        name=lambda w: SIM2SIM_SERIES[w.series],
        runs=lambda w: (
            config["benchmark"].get("runs_per_random_policy", 1)
            if w.series == "random"
            else config["benchmark"].get("runs", 100)
        ),
        policies=config["benchmark"].get("random_policies", 100),
        robots=lambda w: case_setting(w.case, "benchmark_robots"),
        duration=lambda w: case_setting(w.case, "duration"),
        extra=lambda w: case_params_args(w.case),
        seed=config["root_seed"],
    threads: 2
    conda:
        "../envs/swarmkit.yaml"
    shell:
        "swarmkit benchmark {wildcards.case} --engine pymunk --policy {params.policy} --series '{params.name}'"
        " --runs {params.runs} --random-policies {params.policies}"
        " --robots {params.robots} --duration {params.duration} --seed {params.seed}"
        " --threads {threads} --no-progress {params.extra} --out {output} 2> {log}"


rule sim2sim_case:
    """The sim-to-sim table and box plot of one case: every series under numba and under pymunk."""
    input:
        lambda w: [f"{RESULTS}/{w.case}/benchmark/{s}.parquet" for s in SIM2SIM_SERIES]
        + [f"{RESULTS}/{w.case}/benchmark/pymunk_{s}.parquet" for s in SIM2SIM_SERIES],
    output:
        table=f"{RESULTS}/{{case}}/sim2sim.csv",
        png=f"{RESULTS}/{{case}}/figures/sim2sim_box.png",
        pdf=f"{RESULTS}/{{case}}/figures/sim2sim_box.pdf",
    log:
        f"{RESULTS}/{{case}}/logs/sim2sim.log",
    params:
        out=lambda w, output: output.png[: -len(".png")],
    conda:
        "../envs/swarmkit.yaml"
    shell:
        "swarmkit sim2sim --case {wildcards.case} --out {output.table} --figure {params.out} {input} 2> {log}"


rule sim2sim_all:
    """The sim-to-sim tables of every configured case in one CSV (same columns, cases in config order)."""
    input:
        [f"{RESULTS}/{case}/sim2sim.csv" for case in CASES],
    output:
        f"{RESULTS}/sim2sim.csv",
    log:
        f"{RESULTS}/logs/sim2sim_all.log",
    conda:
        "../envs/swarmkit.yaml"
    shell:
        "swarmkit sim2sim --combine --out {output} {input} 2> {log}"


rule sim2sim:
    """Every sim-to-sim product: `snakemake -j2 sim2sim`."""
    input:
        f"{RESULTS}/sim2sim.csv",
        [f"{RESULTS}/{case}/figures/sim2sim_box.png" for case in CASES],
        [f"{RESULTS}/{case}/model1/curve_{vs}.csv" for case in CASES for vs in PYMUNK_DATASETS],
