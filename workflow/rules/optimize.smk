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
        population=lookup(dpath="optimize/population", within=config),
        gens=lookup(dpath="optimize/generations", within=config),
        eps=lookup(dpath="optimize/epsilon", within=config),
        method=lookup(dpath="optimize/method", within=config),
        pin=blind_spot_args,
        seed=lookup(dpath="root_seed", within=config),
    priority: CHAIN_PRIORITY
    conda:
        "../envs/swarmkit.yaml"
    shell:
        "swarmkit optimize --model2 {input.model2} --desired {input.desired} --method {params.method}"
        " --population {params.population} --generations {params.gens} --epsilon {params.eps}"
        " --evidence {input.evidence} {params.pin} --seed {params.seed} --no-progress --out {output} 2> {log}"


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
        population=lookup(dpath="optimize/population", within=config),
        gens=lookup(dpath="optimize/generations", within=config),
        eps=lookup(dpath="optimize/epsilon", within=config),
        seed=lookup(dpath="root_seed", within=config),
    priority: CHAIN_PRIORITY
    conda:
        "../envs/swarmkit.yaml"
    shell:
        "swarmkit optimize --model2 {input.model2} --desired {input.desired} --method ga"
        " --population {params.population} --generations {params.gens} --epsilon {params.eps}"
        " --seed {params.seed} --no-progress --out {output} 2> {log}"
