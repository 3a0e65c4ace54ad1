# Model 2 (transition model; swarmkit.steps.model2) and its convergence over training runs (Fig. 6).


rule model2:
    """Per-action and environment transition counts summed over the training runs; alpha; the per-state
    evidence that the action matters (blind spots)."""
    input:
        lambda w: dataset_tables(w.case, "train"),
    output:
        model=f"{RESULTS}/{{case}}/model2/model2.json",
        convergence=f"{RESULTS}/{{case}}/model2/convergence.parquet",
        evidence=f"{RESULTS}/{{case}}/model2/action_evidence.json",
    log:
        f"{RESULTS}/{{case}}/logs/model2.log",
    params:
        data=lambda w: dataset_dir(w.case, "train"),
        settings=step_args(Model2Settings),
    priority: CHAIN_PRIORITY
    conda:
        "../envs/swarmkit.yaml"
    shell:
        "swarmkit model2 --dataset {params.data} --out {output.model}"
        " --convergence-out {output.convergence} --evidence-out {output.evidence} {params.settings}"
        " 2> {log}"
