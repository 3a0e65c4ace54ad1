# S_des (swarmkit.steps.desired): the set of observed local states that maximises Model 1 (paper Sec. 3.1).


rule desired_states:
    """S_des: the set of observed local states that maximises Model 1, among those whose effect Model 1 and
    its ensemble members agree is positive (desired.members > 1; docs/optimisation.md section 4)."""
    input:
        model=rules.train_model1.output.model,
        members=lambda w: member_files(w.case),
        train=lambda w: dataset_tables(w.case, "train"),
    output:
        f"{RESULTS}/{{case}}/desired.json",
    log:
        f"{RESULTS}/{{case}}/logs/desired_states.log",
    params:
        train=lambda w: dataset_dir(w.case, "train"),
        settings=step_args(DesiredSettings),
        members=lambda w, input: f"--members {' '.join(input.members)}" if input.members else "",
    priority: CHAIN_PRIORITY
    conda:
        "../envs/swarmkit.yaml"
    shell:
        "swarmkit desired-states --model {input.model} --train {params.train} {params.settings}"
        " {params.members} --out {output} 2> {log}"
