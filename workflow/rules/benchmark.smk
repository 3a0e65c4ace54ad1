# Benchmarks (swarmkit.steps.benchmark; Figs. 7-8): the PR-optimised policies, the evolved policy and random
# policies over fresh runs, case.benchmark_robots robots, square20, the case's duration.


rule benchmark_pr:
    """The PR-optimised policy over `benchmark.runs` fresh runs."""
    input:
        rules.check_blind_spots.output[0],
    output:
        f"{RESULTS}/{{case}}/benchmark/pr.parquet",
    log:
        f"{RESULTS}/{{case}}/logs/benchmark_pr.log",
    params:
        settings=step_args(BenchmarkSettings),
        case=lambda w: case_params_args(w.case),
    threads: setting_value("benchmark.threads")
    priority: CHAIN_PRIORITY
    conda:
        "../envs/swarmkit.yaml"
    shell:
        "swarmkit benchmark {wildcards.case} --policy {input} --series PR-based {params.settings}"
        " {params.case} --threads {threads} --no-progress --out {output} 2> {log}"


rule benchmark_pr_paper:
    """The paper's method (GA, no pinning) over `benchmark.runs` fresh runs."""
    input:
        rules.optimize_policy_paper.output[0],
    output:
        f"{RESULTS}/{{case}}/benchmark/pr_paper.parquet",
    log:
        f"{RESULTS}/{{case}}/logs/benchmark_pr_paper.log",
    params:
        settings=step_args(BenchmarkSettings),
        case=lambda w: case_params_args(w.case),
    threads: setting_value("benchmark.threads")
    priority: CHAIN_PRIORITY
    conda:
        "../envs/swarmkit.yaml"
    shell:
        "swarmkit benchmark {wildcards.case} --policy {input} --series \"PR-based (paper's method)\""
        " {params.settings} {params.case} --threads {threads} --no-progress --out {output} 2> {log}"


rule benchmark_random:
    """`benchmark.random_policies` random policies, `runs_per_random_policy` runs each."""
    input:
        case_check,
    output:
        f"{RESULTS}/{{case}}/benchmark/random.parquet",
    log:
        f"{RESULTS}/{{case}}/logs/benchmark_random.log",
    params:
        settings=step_args(BenchmarkSettings, skip=("runs",)),
        per=setting_value("benchmark.runs_per_random_policy"),
        case=lambda w: case_params_args(w.case),
    threads: setting_value("benchmark.threads")
    priority: CHAIN_PRIORITY
    conda:
        "../envs/swarmkit.yaml"
    shell:
        "swarmkit benchmark {wildcards.case} --policy random --series Random"
        " {params.settings} --runs {params.per}"
        " {params.case} --threads {threads} --no-progress --out {output} 2> {log}"


rule benchmark_evolved:
    """The best policy of the standard evolution rep 0 over `benchmark.runs` fresh runs (series
    "Simulation-based" of Figs. 7-8)."""
    input:
        expand(rules.evolve.output.policy, variant="standard", rep=0, allow_missing=True),
    output:
        f"{RESULTS}/{{case}}/benchmark/evolved.parquet",
    log:
        f"{RESULTS}/{{case}}/logs/benchmark_evolved.log",
    params:
        settings=step_args(BenchmarkSettings),
        case=lambda w: case_params_args(w.case),
    threads: setting_value("benchmark.threads")
    conda:
        "../envs/swarmkit.yaml"
    shell:
        "swarmkit benchmark {wildcards.case} --policy {input} --series Simulation-based {params.settings}"
        " {params.case} --threads {threads} --no-progress --out {output} 2> {log}"
