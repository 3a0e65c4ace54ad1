# Transparent behaviours (swarmkit.steps.inspect): the optimised policy and its transition graph as
# pictures, per case. `swarmkit inspect` reads the same files as `swarmkit verify` plus its JSON report (static
# states, Table 2's counterexamples, blind spots); how to read the pictures: docs/inspect.md.


rule inspect_policy:
    """Policy heat map, transition graph of G under the policy (PNG, PDF, DOT) and Table 2 on that graph."""
    input:
        model2=rules.model2.output.model,
        policy=rules.check_blind_spots.output[0],
        desired=rules.desired_states.output[0],
        verification=rules.verify_policy.output.json,
    output:
        heatmap=inspect_output("policy_heatmap", "Policy heat map"),
        graph=inspect_output("transition_graph", "Transition graph"),
        counterexamples=inspect_output("counterexamples", "Counterexamples on the graph"),
        pdfs=[f"{RESULTS}/{{case}}/inspect/{name}.pdf" for name in INSPECT_PICTURES],
        dot=f"{RESULTS}/{{case}}/inspect/transition_graph.dot",
    log:
        f"{RESULTS}/{{case}}/logs/inspect.log",
    params:
        out=lambda w, output: str(Path(output.dot).parent),
        settings=step_args(InspectSettings),
    priority: CHAIN_PRIORITY
    conda:
        "../envs/swarmkit.yaml"
    shell:
        "swarmkit inspect {wildcards.case} --policy {input.policy} --model2 {input.model2}"
        " --desired {input.desired} --verification {input.verification} {params.settings}"
        " --out {params.out} > {log} 2>&1"


# One target over every configured case: `snakemake -j2 inspect`.
rule inspect:
    input:
        [path for c in CASES for path in inspect_outputs(c)],
