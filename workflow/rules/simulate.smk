# Simulation datasets (swarmkit.steps.simulate): a dataset of several shards is simulated shard by shard
# (independent jobs of many runs), then combined; a dataset of one shard is simulated straight into its folder
# (one job, not two: every job pays its start-up). A run's result depends only on (root_seed, case, dataset,
# run index), so the dataset is byte-identical whatever the number of shards.

#: Datasets simulated in one job, and those simulated by shards (`datasets.<name>.shards`).
ONE_SHARD = [d for d in DATASETS if n_shards(d) == 1]
SHARDED = [d for d in DATASETS if n_shards(d) > 1]


#: What a simulation job takes from the config (the dataset's runs, arena, engine; the case's duration; the
#: root seed) and from the case module (training swarm sizes, controller parameters), for both rules below.
SIMULATE_PARAMS = dict(settings=step_args(SimulateSettings), case=simulate_args)
SIMULATE_SHELL = (
    "swarmkit simulate {wildcards.case} --dataset {wildcards.dataset} {params.settings} {params.case}"
    " --policy random --threads {threads} --no-progress"
)


rule check_case:
    """`swarmkit check-case` of a configured case that swarmkit does not ship (from `case_modules` or an
    installed package's entry point), with its configured parameters: its declarations, a short run in both
    engines, then runs at the case's own scale as this config sets it (args.smk, check_case_scale_args)
    within `check_case.budget` seconds (none with `check_case.quick`). Its report is an input of every job of the case that nothing else of the case
    precedes (its datasets, random benchmarks, evolutions; paths.smk, case_check): the first job of the case."""
    output:
        f"{RESULTS}/{{case}}/check_case.txt",
    log:
        f"{RESULTS}/{{case}}/logs/check_case.log",
    params:
        settings=step_args(CheckCaseSettings),
        scale=check_case_scale_args,
        case=lambda w: case_params_args(w.case),
    priority: CHAIN_PRIORITY
    conda:
        "../envs/swarmkit.yaml"
    shell:
        "swarmkit check-case {wildcards.case} {params.settings} {params.scale} {params.case} --no-progress"
        " > {log} 2>&1"
        " && cp {log} {output}"


rule simulate_dataset:
    """A dataset of one shard, simulated by its engine straight into its folder (runs, log, transitions)."""
    wildcard_constraints:
        case=SIMULATED_CASE_CHOICE,  # not the imported cases (import.smk)
    input:
        case_check,
    output:
        [f"{RESULTS}/{{case}}/data/{{dataset,{dataset_choice(ONE_SHARD)}}}/{t}.parquet" for t in TABLES],
    log:
        f"{RESULTS}/{{case}}/logs/simulate_{{dataset}}.log",
    params:
        **SIMULATE_PARAMS,
        out=lambda w, output: str(Path(output[0]).parent),
    # One thread, as simulate_shard's.
    threads: 1
    priority: CHAIN_PRIORITY
    resources:
        mem_mb=2000,
    conda:
        "../envs/swarmkit.yaml"
    shell:
        f"{SIMULATE_SHELL} --out {{params.out}} 2> {{log}}"


rule simulate_shard:
    """One shard of one dataset of one case: a contiguous block of run indices, simulated by the dataset's
    engine (`datasets.<name>.engine`: numba, or pymunk for VS4; with pymunk, threads are worker processes)."""
    wildcard_constraints:
        case=SIMULATED_CASE_CHOICE,  # not the imported cases (import.smk)
    input:
        case_check,
    output:
        directory(f"{RESULTS}/{{case}}/data/{{dataset,{dataset_choice(SHARDED)}}}/shards/{{shard}}"),
    log:
        f"{RESULTS}/{{case}}/logs/simulate_{{dataset}}_{{shard}}.log",
    params:
        **SIMULATE_PARAMS,
        k=lambda w: n_shards(w.dataset),
    # One thread: while 1-thread evolutions hold the cores (-j2 runs two), a 2-thread shard would wait for
    # both to end at once, so the datasets, which everything but the evolutions waits for, would come last.
    # Two 1-thread shards run side by side instead; a run's result does not depend on threads.
    threads: 1
    priority: CHAIN_PRIORITY
    resources:
        mem_mb=2000,
    conda:
        "../envs/swarmkit.yaml"
    shell:
        f"{SIMULATE_SHELL} --shard {{wildcards.shard}}/{{params.k}} --out {{output}} 2> {{log}}"


rule combine_dataset:
    """The shards of a dataset, concatenated into one dataset (runs, log, transitions)."""
    input:
        lambda w: expand(
            rules.simulate_shard.output[0],
            case=w.case,
            dataset=w.dataset,
            shard=range(n_shards(w.dataset)),
        ),
    wildcard_constraints:
        case=SIMULATED_CASE_CHOICE,  # not the imported cases (import.smk)
    output:
        [f"{RESULTS}/{{case}}/data/{{dataset,{dataset_choice(SHARDED)}}}/{t}.parquet" for t in TABLES],
    log:
        f"{RESULTS}/{{case}}/logs/combine_{{dataset}}.log",
    params:
        out=lambda w, output: str(Path(output[0]).parent),
    priority: CHAIN_PRIORITY
    resources:
        mem_mb=2000,
    conda:
        "../envs/swarmkit.yaml"
    shell:
        "swarmkit combine --out {params.out} {input} 2> {log}"
