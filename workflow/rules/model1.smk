# Model 1 (micro-macro network): training with its learning curve on VS1-VS3, cross-case curves, and S_des.


rule train_model1:
    """Model 1 of a case, trained on its training set; learning curve on VS1-VS3 (Fig. 4)."""
    input:
        train=lambda w: dataset_tables(w.case, "train"),
        validate=lambda w: [p for vs in VALIDATION_SETS for p in dataset_tables(w.case, vs)],
    output:
        model=f"{RESULTS}/{{case}}/model1/model1.pt",
        sidecar=f"{RESULTS}/{{case}}/model1/model1.json",
        curve=f"{RESULTS}/{{case}}/model1/learning_curve.csv",
    log:
        f"{RESULTS}/{{case}}/logs/train_model1.log",
    params:
        train=lambda w: dataset_dir(w.case, "train"),
        validate=lambda w: " ".join(dataset_dir(w.case, vs) for vs in VALIDATION_SETS),
        epochs=config["model1"].get("epochs", 1),
        batch=config["model1"].get("batch_size", 32),
        every=config["model1"].get("record_every", 10),
        seed=config["root_seed"],
    threads: config["model1"].get("threads", 2)
    resources:
        mem_mb=4000,
    conda:
        "../envs/swarmkit.yaml"
    shell:
        "swarmkit train-model1 --train {params.train} --validate {params.validate} --names VS1 VS2 VS3"
        " --epochs {params.epochs} --batch-size {params.batch} --record-every {params.every}"
        " --seed {params.seed} --threads {threads} --out {output.model} 2> {log}"


rule evaluate_model1:
    """Model 1 on one validation set: per-run correlations and one run's prediction (Fig. 5)."""
    input:
        model=f"{RESULTS}/{{case}}/model1/model1.pt",
        data=lambda w: dataset_tables(w.case, "vs1"),
    output:
        f"{RESULTS}/{{case}}/model1/prediction_vs1.csv",
    log:
        f"{RESULTS}/{{case}}/logs/evaluate_model1.log",
    params:
        data=lambda w: dataset_dir(w.case, "vs1"),
    conda:
        "../envs/swarmkit.yaml"
    shell:
        "swarmkit evaluate-model1 --model {input.model} --data {params.data} --prediction-out {output} 2> {log}"


rule desired_states:
    """S_des: the binary set of local states that maximises Model 1."""
    input:
        model=f"{RESULTS}/{{case}}/model1/model1.pt",
        train=lambda w: dataset_tables(w.case, "train"),
    output:
        f"{RESULTS}/{{case}}/desired.json",
    log:
        f"{RESULTS}/{{case}}/logs/desired_states.log",
    params:
        train=lambda w: dataset_dir(w.case, "train"),
        method=config["desired"].get("method", "auto"),
        query=config["desired"].get("query", "binary"),
        seed=config["root_seed"],
    conda:
        "../envs/swarmkit.yaml"
    shell:
        "swarmkit desired-states --model {input.model} --train {params.train} --method {params.method}"
        " --query {params.query}"
        " --seed {params.seed} --out {output} 2> {log}"


rule cross_case_curve:
    """The partner case's Model 1 (same local states: B1 <-> B2) on this case's validation set, over its
    training snapshots: the dashed lines of Fig. 4."""
    input:
        model=lambda w: f"{RESULTS}/{cross_case(w.case)}/model1/model1.pt",
        data=lambda w: dataset_tables(w.case, w.vs),
    output:
        f"{RESULTS}/{{case}}/model1/cross_{{vs}}.csv",
    log:
        f"{RESULTS}/{{case}}/logs/cross_case_curve_{{vs}}.log",
    wildcard_constraints:
        vs="|".join(VALIDATION_SETS),
    params:
        data=lambda w: dataset_dir(w.case, w.vs),
        name=lambda w: f"{w.vs.upper()} ({cross_case(w.case)} model)",
    conda:
        "../envs/swarmkit.yaml"
    shell:
        "swarmkit evaluate-model1 --model {input.model} --data {params.data} --cross-case --curve"
        " --name '{params.name}' --out {output} 2> {log}"
