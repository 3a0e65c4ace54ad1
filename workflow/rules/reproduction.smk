# The reproduction report (swarmkit.steps.reproduction): every claim of the paper, ours beside it, and a
# verdict computed from the numbers; of the simulated cases (a data-only case has no claim of the paper).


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
        " --header 'command=snakemake -j2 reproduce-paper' --header 'root seed={params.seed}' 2> {log}"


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
        " --header 'command=snakemake -j2 standalone' --header 'root seed={params.seed}' 2> {log}"
