# Model 1 (micro-macro network; swarmkit.steps.model1): training with its learning curve on VS1-VS3, its
# prediction on VS1 (Fig. 5) and the cross-case curves (Fig. 4).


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
        settings=step_args(Model1Settings, skip=("threads",)),
    threads: setting_value("model1.threads")
    priority: CHAIN_PRIORITY
    resources:
        mem_mb=4000,
    conda:
        "../envs/swarmkit.yaml"
    shell:
        "swarmkit train-model1 --train {params.train} --validate {params.validate} --names VS1 VS2 VS3"
        " {params.settings} --threads {threads} --out {output.model} 2> {log}"


if DESIRED_MEMBERS > 1:  # a rule needs an output; with one network there is none

    rule train_model1_members:
        """Model 1's recipe with K-1 more seeds, trained together: the evidence of the S_des confidence rule
        (docs/optimisation.md section 4). Not needed when desired.members is 1."""
        input:
            train=lambda w: dataset_tables(w.case, "train"),
            vs1=lambda w: dataset_tables(w.case, "vs1"),
        output:
            models=[f"{RESULTS}/{{case}}/model1/members/member{k}.pt" for k in range(1, DESIRED_MEMBERS)],
        log:
            f"{RESULTS}/{{case}}/logs/train_model1_members.log",
        params:
            train=lambda w: dataset_dir(w.case, "train"),
            vs1=lambda w: dataset_dir(w.case, "vs1"),
            out_dir=lambda w: f"{RESULTS}/{w.case}/model1/members",
            settings=step_args(Model1MembersSettings, skip=("threads",)),
        threads: setting_value("model1.threads")
        priority: CHAIN_PRIORITY
        resources:
            mem_mb=4000,
        conda:
            "../envs/swarmkit.yaml"
        shell:
            "swarmkit train-model1-members --train {params.train} --validate {params.vs1}"
            " {params.settings} --threads {threads} --out-dir {params.out_dir} > {log} 2>&1"


rule evaluate_model1:
    """Model 1 on one validation set: per-run correlations and one run's prediction (Fig. 5)."""
    input:
        model=rules.train_model1.output.model,
        data=lambda w: dataset_tables(w.case, "vs1"),
    output:
        f"{RESULTS}/{{case}}/model1/prediction_vs1.csv",
    log:
        f"{RESULTS}/{{case}}/logs/evaluate_model1.log",
    params:
        data=lambda w: dataset_dir(w.case, "vs1"),
    priority: CHAIN_PRIORITY
    conda:
        "../envs/swarmkit.yaml"
    shell:
        "swarmkit evaluate-model1 --model {input.model} --data {params.data} --prediction-out {output} 2> {log}"


rule cross_case_curve:
    """The partner case's Model 1 (same local states: B1 <-> B2) on this case's validation set, over its
    training snapshots: the dashed lines of Fig. 4."""
    input:
        model=lambda w: expand(rules.train_model1.output.model, case=cross_case(w.case)),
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
    priority: CHAIN_PRIORITY
    conda:
        "../envs/swarmkit.yaml"
    shell:
        "swarmkit evaluate-model1 --model {input.model} --data {params.data} --cross-case --curve"
        " --name '{params.name}' --out {output} 2> {log}"
