# The reproduction report (swarmkit.steps.reproduction): every claim of the paper, ours beside it, and a
# verdict computed from the numbers, for the simulated cases (a data-only case has no claim of the paper; a
# plain summary of the results for a simulated case not in the paper). Its header names the command that ran
# the workflow: SWARMKIT_WORKFLOW_COMMAND, set by common.smk from this Snakemake's own arguments (an
# environment variable, not a parameter: running the same workflow with other options does not make the
# report out of date).


rule reproduction_report:
    """results/reproduction.md after the whole paper (evolutions included)."""
    input:
        all_case_outputs(SIMULATED_CASES),
    output:
        report(
            f"{RESULTS}/reproduction.md",
            caption="../report/reproduction.rst",
            category="Reproduction",
        ),
    log:
        f"{RESULTS}/logs/reproduction.log",
    params:
        results=lambda w, output: str(Path(output[0]).parent),
        cases=" ".join(SIMULATED_CASES),
        seed=ROOT_SEED,
    conda:
        "../envs/swarmkit.yaml"
    shell:
        "swarmkit reproduction --results {params.results} --cases {params.cases} --out {output}"
        " --header \"command=$SWARMKIT_WORKFLOW_COMMAND\" --header 'root seed={params.seed}' 2> {log}"


rule reproduction_report_standalone:
    """results/reproduction_standalone.md after the standalone framework (claims on evolutions: not run)."""
    input:
        [path for case in SIMULATED_CASES for path in standalone_outputs(case)],
    output:
        report(
            f"{RESULTS}/reproduction_standalone.md",
            caption="../report/reproduction.rst",
            category="Reproduction",
        ),
    log:
        f"{RESULTS}/logs/reproduction_standalone.log",
    params:
        results=lambda w, output: str(Path(output[0]).parent),
        cases=" ".join(SIMULATED_CASES),
        seed=ROOT_SEED,
    conda:
        "../envs/swarmkit.yaml"
    shell:
        "swarmkit reproduction --results {params.results} --cases {params.cases} --out {output}"
        " --header \"command=$SWARMKIT_WORKFLOW_COMMAND\" --header 'root seed={params.seed}' 2> {log}"
