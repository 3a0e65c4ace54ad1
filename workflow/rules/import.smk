# Imported datasets (swarmkit.steps.import_data): a case named in `imports` gets its training and validation
# sets from tables of its own runs (another simulator's, or robots' logs; docs/formats.md, "Importing your own
# runs") instead of from simulate.smk, whose rules leave the imported cases out (so a missing table is this
# rule's error, never a simulation); everything downstream reads them as it reads simulated ones. The steps
# that need a simulator (benchmarks, evolutions, VS4 and sim-to-sim, online learning) are left out for a
# data-only case (paths.smk: SIMULATION_FIGURES, sim2sim_outputs, standalone_outputs).


rule import_dataset:
    """One dataset of an imported case: the user's table checked, its transitions counted, written as the
    three tables of a dataset (runs, log, transitions)."""
    input:
        unpack(import_inputs),
        check=case_check,
    output:
        [
            f"{RESULTS}/{{case,{IMPORT_CASE_CHOICE}}}/data/{{dataset,{dataset_choice(IMPORTED_DATASETS)}}}/{t}.parquet"
            for t in TABLES
        ],
    log:
        f"{RESULTS}/{{case}}/logs/import_{{dataset}}.log",
    params:
        out=lambda w, output: str(Path(output[0]).parent),
        extra=import_args,
    priority: CHAIN_PRIORITY
    resources:
        mem_mb=2000,
    conda:
        "../envs/swarmkit.yaml"
    shell:
        "swarmkit import {input.table} --case {wildcards.case} --dataset {wildcards.dataset} {params.extra}"
        " --out {params.out} > {log} 2>&1"

