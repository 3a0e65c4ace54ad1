# Figures (PNG + PDF) per case, the summary page, and the per-case and per-figure targets.


rule fig4_learning_curve:
    input:
        learning_curve_inputs,
    output:
        figure_output(FIGURES["fig4"]),
    log:
        f"{RESULTS}/{{case}}/logs/fig4.log",
    params:
        out=lambda w, output: output[0][: -len(".png")],
    conda:
        "../envs/swarmkit.yaml"
    shell:
        "swarmkit figure learning-curve --case {wildcards.case} --out {params.out} {input} 2> {log}"


rule fig5_prediction:
    input:
        f"{RESULTS}/{{case}}/model1/prediction_vs1.csv",
    output:
        figure_output(FIGURES["fig5"]),
    log:
        f"{RESULTS}/{{case}}/logs/fig5.log",
    params:
        out=lambda w, output: output[0][: -len(".png")],
    conda:
        "../envs/swarmkit.yaml"
    shell:
        "swarmkit figure prediction --case {wildcards.case} --out {params.out} {input} 2> {log}"


rule fig6_model_convergence:
    input:
        f"{RESULTS}/{{case}}/model2/convergence.parquet",
    output:
        figure_output(FIGURES["fig6"]),
    log:
        f"{RESULTS}/{{case}}/logs/fig6.log",
    params:
        out=lambda w, output: output[0][: -len(".png")],
    conda:
        "../envs/swarmkit.yaml"
    shell:
        "swarmkit figure model-convergence --case {wildcards.case} --out {params.out} {input} 2> {log}"


rule fig7_benchmark_box:
    input:
        benchmark_inputs,
    output:
        figure_output(FIGURES["fig7"]),
    log:
        f"{RESULTS}/{{case}}/logs/fig7.log",
    params:
        out=lambda w, output: output[0][: -len(".png")],
    conda:
        "../envs/swarmkit.yaml"
    shell:
        "swarmkit figure benchmark-box --case {wildcards.case} --out {params.out} {input} 2> {log}"


rule fig8_benchmark_curves:
    input:
        benchmark_inputs,
    output:
        figure_output(FIGURES["fig8"]),
    log:
        f"{RESULTS}/{{case}}/logs/fig8.log",
    params:
        out=lambda w, output: output[0][: -len(".png")],
    conda:
        "../envs/swarmkit.yaml"
    shell:
        "swarmkit figure benchmark-curves --case {wildcards.case} --out {params.out} {input} 2> {log}"


rule fig7_benchmark_box_standalone:
    """Fig. 7 without the evolutions: random, PR-based and the paper's method (the `standalone` target)."""
    input:
        standalone_benchmark_inputs,
    output:
        figure_output(f"{FIGURES['fig7']}_standalone"),
    log:
        f"{RESULTS}/{{case}}/logs/fig7_standalone.log",
    params:
        out=lambda w, output: output[0][: -len(".png")],
    conda:
        "../envs/swarmkit.yaml"
    shell:
        "swarmkit figure benchmark-box --case {wildcards.case} --out {params.out} {input} 2> {log}"


rule fig8_benchmark_curves_standalone:
    """Fig. 8 without the evolutions: random, PR-based and the paper's method (the `standalone` target)."""
    input:
        standalone_benchmark_inputs,
    output:
        figure_output(f"{FIGURES['fig8']}_standalone"),
    log:
        f"{RESULTS}/{{case}}/logs/fig8_standalone.log",
    params:
        out=lambda w, output: output[0][: -len(".png")],
    conda:
        "../envs/swarmkit.yaml"
    shell:
        "swarmkit figure benchmark-curves --case {wildcards.case} --out {params.out} {input} 2> {log}"


rule fig9_pagerank_original:
    input:
        f"{RESULTS}/{{case}}/pagerank_analysis.csv",
    output:
        figure_output(FIGURES["fig9"]),
    log:
        f"{RESULTS}/{{case}}/logs/fig9.log",
    params:
        out=lambda w, output: output[0][: -len(".png")],
    conda:
        "../envs/swarmkit.yaml"
    shell:
        "swarmkit figure pagerank-original --case {wildcards.case} --out {params.out} {input} 2> {log}"


rule fig10_pagerank_change:
    input:
        f"{RESULTS}/{{case}}/pagerank_analysis.csv",
    output:
        figure_output(FIGURES["fig10"]),
    log:
        f"{RESULTS}/{{case}}/logs/fig10.log",
    params:
        out=lambda w, output: output[0][: -len(".png")],
    conda:
        "../envs/swarmkit.yaml"
    shell:
        "swarmkit figure pagerank-change --case {wildcards.case} --out {params.out} {input} 2> {log}"


rule summary:
    """The summary page: every figure and Table 2, per case."""
    input:
        all_case_outputs(CASES),
    output:
        f"{RESULTS}/index.md",
    log:
        f"{RESULTS}/logs/summary.log",
    params:
        results=lambda w, output: str(Path(output[0]).parent),
    conda:
        "../envs/swarmkit.yaml"
    shell:
        "swarmkit summary --results {params.results} --out {output} 2> {log}"


# One target per case study: `snakemake -j2 case_B2`.
for _case in KNOWN_CASES:

    rule:
        name:
            f"case_{_case}"
        input:
            case_outputs(_case),


# One target per figure type, over every configured case: `snakemake -j2 fig7`, `snakemake -j2 table2`.
for _key, _name in FIGURES.items():

    rule:
        name:
            _key
        input:
            [figure(c, _name) for c in CASES],


rule table2:
    input:
        [f"{RESULTS}/{c}/verification.md" for c in CASES],
