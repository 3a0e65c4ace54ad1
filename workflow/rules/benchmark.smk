# Benchmarks (swarmkit.steps.benchmark; Figs. 7-8): the PR-optimised policies, the evolved policy and random
# policies over fresh runs, case.benchmark_robots robots, square20, the case's duration.


rule benchmark_pr:
    """The PR-optimised policy over `benchmark.runs` fresh runs."""
    input:
        rules.optimize_policy.output[0],
    output:
        f"{RESULTS}/{{case}}/benchmark/pr.parquet",
    log:
        f"{RESULTS}/{{case}}/logs/benchmark_pr.log",
    params:
        runs=lookup(dpath="benchmark/runs", within=config),
        case=benchmark_case_args,
    threads: lookup(dpath="benchmark/threads", within=config)
    priority: CHAIN_PRIORITY
    conda:
        "../envs/swarmkit.yaml"
    shell:
        "swarmkit benchmark {wildcards.case} --policy {input} --series PR-based --runs {params.runs}"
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
        runs=lookup(dpath="benchmark/runs", within=config),
        case=benchmark_case_args,
    threads: lookup(dpath="benchmark/threads", within=config)
    priority: CHAIN_PRIORITY
    conda:
        "../envs/swarmkit.yaml"
    shell:
        "swarmkit benchmark {wildcards.case} --policy {input} --series \"PR-based (paper's method)\""
        " --runs {params.runs} {params.case} --threads {threads} --no-progress --out {output} 2> {log}"


rule benchmark_random:
    """`benchmark.random_policies` random policies, `runs_per_random_policy` runs each."""
    output:
        f"{RESULTS}/{{case}}/benchmark/random.parquet",
    log:
        f"{RESULTS}/{{case}}/logs/benchmark_random.log",
    params:
        policies=lookup(dpath="benchmark/random_policies", within=config),
        per=lookup(dpath="benchmark/runs_per_random_policy", within=config),
        case=benchmark_case_args,
    threads: lookup(dpath="benchmark/threads", within=config)
    priority: CHAIN_PRIORITY
    conda:
        "../envs/swarmkit.yaml"
    shell:
        "swarmkit benchmark {wildcards.case} --policy random --series Random"
        " --random-policies {params.policies} --runs {params.per}"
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
        runs=lookup(dpath="benchmark/runs", within=config),
        case=benchmark_case_args,
    threads: lookup(dpath="benchmark/threads", within=config)
    conda:
        "../envs/swarmkit.yaml"
    shell:
        "swarmkit benchmark {wildcards.case} --policy {input} --series Simulation-based --runs {params.runs}"
        " {params.case} --threads {threads} --no-progress --out {output} 2> {log}"
