# PageRank policy optimisation (swarmkit.steps.optimize, paper Sec. 3.3): the configured method with the
# one-step blind spots pinned and with nothing pinned, the runs' choice between the two (the PR-based
# policy, swarmkit.steps.blind_spot_check), and the paper's method (the GA, nothing pinned) for Figs. 7-8.


rule optimize_policy:
    """The policy that maximises the PageRank of S_des in G = alpha H_pi + (1 - alpha) E: exact (or the GA),
    with the one-step blind-spot states kept at the training policy."""
    input:
        model2=rules.model2.output.model,
        evidence=rules.model2.output.evidence,
        desired=rules.desired_states.output[0],
    output:
        f"{RESULTS}/{{case}}/optimize/policy_pinned.yaml",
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


rule optimize_policy_unpinned:
    """The same optimisation with nothing pinned: the alternative check_blind_spots weighs."""
    input:
        model2=rules.model2.output.model,
        desired=rules.desired_states.output[0],
    output:
        f"{RESULTS}/{{case}}/optimize/policy_unpinned.yaml",
    log:
        f"{RESULTS}/{{case}}/logs/optimize_unpinned.log",
    params:
        settings=step_args(OptimizeSettings),
    priority: CHAIN_PRIORITY
    conda:
        "../envs/swarmkit.yaml"
    shell:
        "swarmkit optimize --model2 {input.model2} --desired {input.desired} {params.settings}"
        " --no-progress --out {output} 2> {log}"


rule check_blind_spots:
    """The PR-based policy: the pinned optimum, unless fresh runs (the same starts for both) show that the
    optimum with nothing pinned scores higher (optimize.blind_spots.check_runs, check_t)."""
    input:
        pinned=rules.optimize_policy.output[0],
        unpinned=rules.optimize_policy_unpinned.output[0],
    output:
        f"{RESULTS}/{{case}}/policy_pr.yaml",
    log:
        f"{RESULTS}/{{case}}/logs/check_blind_spots.log",
    params:
        settings=step_args(BlindSpotCheckSettings),
        case=lambda w: case_params_args(w.case),
    priority: CHAIN_PRIORITY
    conda:
        "../envs/swarmkit.yaml"
    shell:
        "swarmkit check-blind-spots {wildcards.case} --pinned {input.pinned} --unpinned {input.unpinned}"
        " {params.settings} {params.case} --no-progress --out {output} 2> {log}"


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
