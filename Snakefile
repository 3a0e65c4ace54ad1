# swarmkit workflow: the figures of Coppola et al. (2020) that swarmkit.plots.registry lists (Figs. 4-11 per
# case study; Fig. 12, online learning, for the cases of `online.cases`) and Table 2, per case study.
#
#   snakemake -j2 reproduce-paper            everything, paper scale (config/config.yaml)
#   snakemake -j2 case_B2                    one case study
#   snakemake -j2 fig7                       one figure type, every case
#   snakemake -j2 standalone                 everything but the evolutions (minutes, not hours)
#   snakemake -j2 suite --configfile config/suite.yaml    the task suite's table (docs/task-suite.md)
#   snakemake -j2 reproduce-paper --configfile config/test.yaml    the tiny CI configuration
#
# Rules are thin: each calls one `swarmkit <step>` command, and each rule file mirrors one module of
# swarmkit.steps, whose Settings are the one declaration of its settings: the config schema is generated from
# them (`swarmkit config-schema`) and a rule's arguments are built from them (workflow/rules/args.smk).
# The shared files, by job: common.smk (config validation, start-up checks), paths.smk (paths and outputs),
# args.smk (rule arguments), priorities.smk (priorities).
# See README.md, docs/design.md (module layout, how to add a figure / a case / a step) and docs/architecture.md.

from snakemake.utils import min_version

min_version("8.10")


configfile: "config/config.yaml"


include: "workflow/rules/common.smk"
include: "workflow/rules/paths.smk"
include: "workflow/rules/args.smk"
include: "workflow/rules/priorities.smk"
include: "workflow/rules/simulate.smk"
include: "workflow/rules/import.smk"
include: "workflow/rules/model1.smk"
include: "workflow/rules/desired.smk"
include: "workflow/rules/model2.smk"
include: "workflow/rules/optimize.smk"
include: "workflow/rules/verify.smk"
include: "workflow/rules/evolve.smk"
include: "workflow/rules/online.smk"
include: "workflow/rules/benchmark.smk"
include: "workflow/rules/sim2sim.smk"
include: "workflow/rules/inspect.smk"
include: "workflow/rules/figures.smk"
include: "workflow/rules/reproduction.smk"
include: "workflow/rules/environment.smk"
include: "workflow/rules/suite.smk"


localrules:
    reproduce_paper,
    standalone,
    summary,
    reproduction_report,
    reproduction_report_standalone,
    environment,
    suite,
    suite_report,


rule reproduce_paper:
    """The main job: every figure and report of every configured case, and the summary page."""
    input:
        all_case_outputs(CASES),
        made(
            [rules.summary.output[0], rules.environment.output[0]]
            + ([rules.reproduction_report.output[0]] if SIMULATED_CASES else [])
            + ([rules.sim2sim_all.output[0]] if "vs4" in config["datasets"] and SIMULATED_CASES else [])
        ),
    output:
        touch("reproduce-paper"),


rule standalone:
    """The standalone framework for every configured case, without the evolutions (which take hours at paper
    scale): datasets, Model 1, S_des, Model 2, PR optimisation, verification, PR and random benchmarks,
    Figs. 4-6, 9-10 and Table 2."""
    input:
        [path for case in CASES for path in standalone_outputs(case)],
        made(
            [rules.environment.output[0]]
            + ([rules.reproduction_report_standalone.output[0]] if SIMULATED_CASES else [])
        ),
