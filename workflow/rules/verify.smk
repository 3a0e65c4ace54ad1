# Verification (swarmkit.steps.verify, paper Sec. 3.4): Table 2 and the PageRank analysis of Figs. 9-10.


rule verify_policy:
    """Propositions 1-2 and the deadlock analysis of the optimised policy (Table 2), and the PageRank analysis."""
    input:
        model2=rules.model2.output.model,
        policy=rules.check_blind_spots.output[0],
        desired=rules.desired_states.output[0],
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
    params:
        settings=step_args(VerifySettings),
    priority: CHAIN_PRIORITY
    conda:
        "../envs/swarmkit.yaml"
    shell:
        "swarmkit verify --model2 {input.model2} --policy {input.policy} --desired {input.desired}"
        " {params.settings} --out-md {output.md} --out-json {output.json} --pagerank-out {output.pagerank} 2> {log}"


rule table2:
    """Table 2 of every configured case: `snakemake -j2 table2`."""
    input:
        expand(rules.verify_policy.output.md, case=CASES),
