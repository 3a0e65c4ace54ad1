# Figures (PNG + PDF) per case, driven by the plot registry (swarmkit.plots.registry: the only list of figures),
# the summary page, and the per-case and per-figure targets.
#
# One rule draws every figure: results/<case>/figures/<stem><suffix>.{png,pdf}, <stem> the registry entry's
# (fig4_learning_curve ...), <suffix> "" or "_standalone" (Figs. 7-8 without the evolved series, for the
# `standalone` target). FIGURE_INPUTS says which tables each figure is drawn from; Fig. 12 is drawn for the cases of
# `online.cases` when the config has an `online` section.


#: The input tables of each figure of the registry (by name), as a function of the wildcards.
FIGURE_INPUTS = {
    "learning-curve": learning_curve_inputs,
    "prediction": lambda w: expand(rules.evaluate_model1.output[0], case=w.case),
    "model-convergence": lambda w: expand(rules.model2.output.convergence, case=w.case),
    "benchmark-box": benchmark_inputs,
    "benchmark-curves": benchmark_inputs,
    "pagerank-original": lambda w: expand(rules.verify_policy.output.pagerank, case=w.case),
    "pagerank-change": lambda w: expand(rules.verify_policy.output.pagerank, case=w.case),
    "evolution": evolution_logbooks,
    "online": online_figure_inputs,
}
_BY_STEM = {spec.stem: spec for spec in FIGURE_REGISTRY.values() if spec.name in FIGURE_INPUTS}


rule figure:
    """One figure of the registry for one case (`swarmkit figure <name>`), PNG and PDF."""
    input:
        lambda w: FIGURE_INPUTS[_BY_STEM[w.stem].name](w),
    output:
        report(
            multiext(f"{RESULTS}/{{case}}/figures/{{stem}}{{suffix}}", ".png", ".pdf"),
            caption="../report/figure.rst",
            category="{case}",
            subcategory="{stem}",
        ),
    log:
        f"{RESULTS}/{{case}}/logs/{{stem}}{{suffix}}.log",
    wildcard_constraints:
        stem="|".join(_BY_STEM),
        suffix="|_standalone",
    params:
        name=lambda w: _BY_STEM[w.stem].name,
        caption=lambda w: _BY_STEM[w.stem].report,
        out=lambda w, output: output[0][: -len(".png")],
    priority: figure_priority
    conda:
        "../envs/swarmkit.yaml"
    shell:
        "swarmkit figure {params.name} --case {wildcards.case} --out {params.out} {input} 2> {log}"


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


# Every run that ends well ends with the summary page of what results/ holds, as a full run does: a partial
# one (`case_A`, `standalone`, `fig7`, a suite of one's own cases) rewrites results/index.md, whose `summary`
# rule needs every configured case. The page is a function of the folder alone (swarmkit.plots.summary), so
# after a full run this writes nothing (the text is the same) and the rule's record stays.
onsuccess:
    from swarmkit.plots.summary import refresh_index

    if refresh_index(RESULTS, rules.summary.output[0]):
        print(f"{rules.summary.output[0]}: the summary page of what {RESULTS}/ holds", file=sys.stderr)


# One target per case study: `snakemake -j2 case_B2`.
for _case in KNOWN_CASES:

    rule:
        name:
            f"case_{_case}"
        input:
            case_outputs(_case),


# One target per figure of the registry, over every configured case: `snakemake -j2 fig7`.
for _spec in _BY_STEM.values():

    rule:
        name:
            f"fig{_spec.paper_figure}"
        input:
            made([p for c in CASES if _spec in case_figures(c) for p in figure_files(c, _spec)]),
