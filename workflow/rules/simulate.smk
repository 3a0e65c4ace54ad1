# Simulation datasets: each dataset is split into shards (independent jobs of many runs), then combined.
# A run's result depends only on (root_seed, case, dataset, run index), so the combined dataset is
# byte-identical whatever the number of shards.


rule simulate_shard:
    """One shard of one dataset of one case: a contiguous block of run indices, simulated by the dataset's
    engine (`datasets.<name>.engine`: numba, or pymunk for VS4; with pymunk, threads are worker processes)."""
    output:
        directory(f"{RESULTS}/{{case}}/data/{{dataset}}/shards/{{shard}}"),
    log:
        f"{RESULTS}/{{case}}/logs/simulate_{{dataset}}_{{shard}}.log",
    params:
        runs=lambda w: dataset_setting(w.dataset, "runs"),
        arena=lambda w: dataset_setting(w.dataset, "arena"),
        k=lambda w: n_shards(w.dataset),
        duration=lambda w: case_setting(w.case, "duration"),
        max_robots=lambda w: case_setting(w.case, "train_max_robots"),
        extra=lambda w: case_params_args(w.case),
        engine=lambda w: dataset_setting(w.dataset, "engine", "numba"),
        seed=config["root_seed"],
    threads: 2
    resources:
        mem_mb=2000,
    conda:
        "../envs/swarmkit.yaml"
    shell:
        "swarmkit simulate {wildcards.case} --engine {params.engine} --dataset {wildcards.dataset}"
        " --runs {params.runs}"
        " --robots 1-{params.max_robots} --duration {params.duration} --arena {params.arena}"
        " --policy random --seed {params.seed} --shard {wildcards.shard}/{params.k}"
        " --threads {threads} --no-progress {params.extra} --out {output} 2> {log}"


rule combine_dataset:
    """The shards of a dataset, concatenated into one dataset (runs, log, transitions)."""
    input:
        lambda w: expand(
            f"{RESULTS}/{{case}}/data/{{dataset}}/shards/{{shard}}",
            case=w.case,
            dataset=w.dataset,
            shard=range(n_shards(w.dataset)),
        ),
    output:
        [f"{RESULTS}/{{case}}/data/{{dataset}}/{t}.parquet" for t in TABLES],
    log:
        f"{RESULTS}/{{case}}/logs/combine_{{dataset}}.log",
    params:
        out=lambda w: dataset_dir(w.case, w.dataset),
    resources:
        mem_mb=2000,
    conda:
        "../envs/swarmkit.yaml"
    shell:
        "swarmkit combine --out {params.out} {input} 2> {log}"
