# Benchmarks (Figs. 7-8): the PR-optimised policy and random policies, benchmark_robots robots, square20.


rule benchmark_pr:
    """The PR-optimised policy over `benchmark.runs` fresh runs."""
    input:
        f"{RESULTS}/{{case}}/policy_pr.yaml",
    output:
        f"{RESULTS}/{{case}}/benchmark/pr.parquet",
    log:
        f"{RESULTS}/{{case}}/logs/benchmark_pr.log",
    params:
        runs=config["benchmark"].get("runs", 100),
        robots=lambda w: case_setting(w.case, "benchmark_robots"),
        duration=lambda w: case_setting(w.case, "duration"),
        extra=lambda w: case_params_args(w.case),
        seed=config["root_seed"],
    threads: 2
    conda:
        "../envs/swarmkit.yaml"
    shell:
        "swarmkit benchmark {wildcards.case} --policy {input} --series PR-based --runs {params.runs}"
        " --robots {params.robots} --duration {params.duration} --seed {params.seed}"
        " --threads {threads} --no-progress {params.extra} --out {output} 2> {log}"


rule benchmark_pr_paper:
    """The paper's method (GA, no pinning) over `benchmark.runs` fresh runs."""
    input:
        rules.optimize_policy_paper.output,
    output:
        f"{RESULTS}/{{case}}/benchmark/pr_paper.parquet",
    log:
        f"{RESULTS}/{{case}}/logs/benchmark_pr_paper.log",
    params:
        runs=config["benchmark"].get("runs", 100),
        robots=lambda w: case_setting(w.case, "benchmark_robots"),
        duration=lambda w: case_setting(w.case, "duration"),
        extra=lambda w: case_params_args(w.case),
        seed=config["root_seed"],
    threads: 2
    conda:
        "../envs/swarmkit.yaml"
    shell:
        "swarmkit benchmark {wildcards.case} --policy {input} --series \"PR-based (paper's method)\""
        " --runs {params.runs} --robots {params.robots} --duration {params.duration} --seed {params.seed}"
        " --threads {threads} --no-progress {params.extra} --out {output} 2> {log}"


rule benchmark_random:
    """`benchmark.random_policies` random policies, `runs_per_random_policy` runs each."""
    output:
        f"{RESULTS}/{{case}}/benchmark/random.parquet",
    log:
        f"{RESULTS}/{{case}}/logs/benchmark_random.log",
    params:
        policies=config["benchmark"].get("random_policies", 100),
        per=config["benchmark"].get("runs_per_random_policy", 1),
        robots=lambda w: case_setting(w.case, "benchmark_robots"),
        duration=lambda w: case_setting(w.case, "duration"),
        extra=lambda w: case_params_args(w.case),
        seed=config["root_seed"],
    threads: 2
    conda:
        "../envs/swarmkit.yaml"
    shell:
        "swarmkit benchmark {wildcards.case} --policy random --series Random"
        " --random-policies {params.policies} --runs {params.per}"
        " --robots {params.robots} --duration {params.duration} --seed {params.seed}"
        " --threads {threads} --no-progress {params.extra} --out {output} 2> {log}"
