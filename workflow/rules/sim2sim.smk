# Sim-to-sim (swarmkit.steps.sim2sim): a second physics for the same controllers. VS4 and the benchmarks
# under the pymunk engine.
#
# VS4 (`datasets.vs4`, `engine: pymunk`): the training set's settings (square20, random policies, U{1..max}
# robots, the case's T) simulated with rigid discs; Model 1's correlation on it is one more line of Fig. 4.
# The PR-based, random and (with `evolution` configured) evolved benchmarks are rerun under pymunk with the
# same seeds as under numba (so the same spawns), and `swarmkit sim2sim` sets both side by side: a table per
# case, one for all cases (results/sim2sim.csv) and a box-plot figure per case.

#: Datasets simulated with the pymunk engine (config `datasets.<name>.engine: pymunk`).
PYMUNK_DATASETS = [d for d in config["datasets"] if config["datasets"][d]["engine"] == "pymunk"]
#: Series benchmarked under both engines: file stem (benchmark/<stem>.parquet) -> series name.
SIM2SIM_SERIES = {"pr": "PR-based", "random": "Random"}
if EVOLUTION_CONFIGURED:
    SIM2SIM_SERIES["evolved"] = "Simulation-based"
#: The numba benchmark of each series (workflow/rules/benchmark.smk).
NUMBA_SERIES = {
    "pr": rules.benchmark_pr.output[0],
    "random": rules.benchmark_random.output[0],
    "evolved": rules.benchmark_evolved.output[0],
}


rule model1_curve_pymunk:
    """Model 1 (trained on the numba training set) on a pymunk dataset, over its training snapshots: the
    "VS4, pymunk" line of Fig. 4."""
    input:
        model=rules.train_model1.output.model,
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
    priority: CHAIN_PRIORITY
    conda:
        "../envs/swarmkit.yaml"
    shell:
        "swarmkit evaluate-model1 --model {input.model} --data {params.data} --curve"
        " --name '{params.name}' --out {output} 2> {log}"


rule benchmark_pymunk:
    """A benchmark series (PR-based, random, evolved) rerun under pymunk, with the numba series' seeds."""
    input:
        check=case_check,
        policy=lambda w: {
            "pr": expand(rules.check_blind_spots.output[0], case=w.case),
            "evolved": expand(rules.evolve.output.policy, case=w.case, variant="standard", rep=0),
        }.get(w.series, []),
    output:
        f"{RESULTS}/{{case}}/benchmark/pymunk_{{series}}.parquet",
    log:
        f"{RESULTS}/{{case}}/logs/benchmark_pymunk_{{series}}.log",
    wildcard_constraints:
        series="|".join(SIM2SIM_SERIES),
    params:
        policy=lambda w, input: input.policy[0] if list(input.policy) else "random",
        name=lambda w: SIM2SIM_SERIES[w.series],
        runs=lambda w: setting_value(
            "benchmark.runs_per_random_policy" if w.series == "random" else "benchmark.runs"
        ),
        settings=step_args(BenchmarkSettings, skip=("runs",)),
        case=lambda w: case_params_args(w.case),
    threads: setting_value("benchmark.threads")
    priority: lambda w: 0 if w.series == "evolved" else CHAIN_PRIORITY
    conda:
        "../envs/swarmkit.yaml"
    shell:
        "swarmkit benchmark {wildcards.case} --engine pymunk --policy {params.policy} --series '{params.name}'"
        " --runs {params.runs} {params.settings} {params.case} --threads {threads} --no-progress --out {output} 2> {log}"


rule sim2sim_case:
    """The sim-to-sim table and box plot of one case: every series under numba and under pymunk."""
    input:
        lambda w: [expand(NUMBA_SERIES[s], case=w.case)[0] for s in SIM2SIM_SERIES]
        + expand(rules.benchmark_pymunk.output[0], case=w.case, series=list(SIM2SIM_SERIES)),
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
        expand(rules.sim2sim_case.output.table, case=SIMULATED_CASES),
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
        rules.sim2sim_all.output[0],
        expand(rules.sim2sim_case.output.png, case=SIMULATED_CASES),
        expand(rules.model1_curve_pymunk.output[0], case=SIMULATED_CASES, dataset=PYMUNK_DATASETS),
