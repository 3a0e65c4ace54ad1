# PageRank policy optimisation, then verification (Table 2) and the PageRank analysis (Figs. 9-10).


rule optimize_policy:
    """The policy that maximises the PageRank of S_des in G = alpha H_pi + (1 - alpha) E: exact (or the GA),
    with the blind-spot states kept at the training policy."""
    input:
        model2=rules.model2.output.model,
        evidence=rules.model2.output.evidence,
        desired=f"{RESULTS}/{{case}}/desired.json",
    output:
        f"{RESULTS}/{{case}}/policy_pr.yaml",
    log:
        f"{RESULTS}/{{case}}/logs/optimize.log",
    params:
        population=config["optimize"].get("population", 20),
        gens=config["optimize"].get("generations", 500),
        eps=config["optimize"].get("epsilon", 0.0),
        method=config["optimize"].get("method", "exact"),
        pin=blind_spot_args,
        seed=config["root_seed"],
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
        desired=f"{RESULTS}/{{case}}/desired.json",
    output:
        f"{RESULTS}/{{case}}/policy_pr_paper.yaml",
    log:
        f"{RESULTS}/{{case}}/logs/optimize_paper.log",
    params:
        population=config["optimize"].get("population", 20),
        gens=config["optimize"].get("generations", 500),
        eps=config["optimize"].get("epsilon", 0.0),
        seed=config["root_seed"],
    conda:
        "../envs/swarmkit.yaml"
    shell:
        "swarmkit optimize --model2 {input.model2} --desired {input.desired} --method ga"
        " --population {params.population} --generations {params.gens} --epsilon {params.eps}"
        " --seed {params.seed} --no-progress --out {output} 2> {log}"


rule verify_policy:
    """Propositions 1-2 and the deadlock analysis of the optimised policy (Table 2), and the PageRank analysis."""
    input:
        model2=f"{RESULTS}/{{case}}/model2/model2.json",
        policy=f"{RESULTS}/{{case}}/policy_pr.yaml",
        desired=f"{RESULTS}/{{case}}/desired.json",
    output:
        md=report(
            f"{RESULTS}/{{case}}/verification.md",
            caption="../report/table2.rst",
            category="{case}",
            subcategory="Table 2",
        ),
        json=f"{RESULTS}/{{case}}/verification.json",
        pagerank=f"{RESULTS}/{{case}}/pagerank_analysis.csv",
    log:
        f"{RESULTS}/{{case}}/logs/verify.log",
    conda:
        "../envs/swarmkit.yaml"
    shell:
        "swarmkit verify --model2 {input.model2} --policy {input.policy} --desired {input.desired}"
        " --out-md {output.md} --out-json {output.json} --pagerank-out {output.pagerank} 2> {log}"
