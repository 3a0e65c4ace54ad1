# PageRank policy optimisation (swarmkit.steps.optimize, paper Sec. 3.3): the configured method with the
# blind spots pinned, and the paper's method (the GA, nothing pinned) for Figs. 7-8.


rule optimize_policy:
    """The policy that maximises the PageRank of S_des in G = alpha H_pi + (1 - alpha) E: exact (or the GA),
    with the blind-spot states kept at the training policy."""
    input:
        model2=rules.model2.output.model,
        evidence=rules.model2.output.evidence,
        desired=rules.desired_states.output[0],
    output:
        f"{RESULTS}/{{case}}/policy_pr.yaml",
    log:
        f"{RESULTS}/{{case}}/logs/optimize.log",
    params:
        settings=step_args(OptimizeSettings),
        pin=blind_spot_args,
    priority: CHAIN_PRIORITY
    conda:
        "../envs/swarmkit.yaml"
    shell:
        "swarmkit optimize --model2 {input.model2} --desired {input.desired} {params.settings}"
        " --evidence {input.evidence} {params.pin} --no-progress --out {output} 2> {log}"


rule optimize_policy_paper:
    """The paper's method, for comparison in Figs. 7-8: the GA, every state optimised (no pinning)."""
    input:
        model2=rules.model2.output.model,
        desired=rules.desired_states.output[0],
    output:
        f"{RESULTS}/{{case}}/policy_pr_paper.yaml",
    log:
        f"{RESULTS}/{{case}}/logs/optimize_paper.log",
    params:
        settings=step_args(OptimizeSettings, skip=("method",)),
    priority: CHAIN_PRIORITY
    conda:
        "../envs/swarmkit.yaml"
    shell:
        "swarmkit optimize --model2 {input.model2} --desired {input.desired} --method ga {params.settings}"
        " --no-progress --out {output} 2> {log}"
