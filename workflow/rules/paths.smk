# Output paths, and the products of a case that the targets collect (the Snakefile's, figures.smk's and
# reproduction.smk's). The functions below that name `rules.<rule>.output` are called when the targets are
# built or a job's inputs are resolved, after every rule file is included.


def n_shards(dataset):
    """Jobs a dataset is split into (`datasets.<name>.shards`)."""
    return int(config["datasets"][dataset]["shards"])


def dataset_choice(names):
    """A wildcard pattern matching exactly these dataset names (none: a pattern that matches nothing)."""
    return "|".join(names) if names else "(?!)"


def dataset_dir(case, dataset):
    return f"{RESULTS}/{case}/data/{dataset}"


def dataset_tables(case, dataset):
    return [f"{dataset_dir(case, dataset)}/{t}.parquet" for t in TABLES]


#: The datasets of an imported case (`imports.<case>`: train, vs1, vs2, vs3; workflow/rules/import.smk), and a
#: wildcard pattern of the imported cases.
IMPORTED_DATASETS = ["train"] + VALIDATION_SETS
IMPORT_CASE_CHOICE = "|".join(IMPORTED_CASES) if IMPORTED_CASES else "(?!)"
#: The cases whose datasets are simulated (simulate.smk): the others, so that a missing table of an imported
#: case is an error of import_dataset, never a simulation.
SIMULATED_CASE_CHOICE = "|".join(c for c in KNOWN_CASES if c not in IMPORTED_CASES) or "(?!)"


def import_inputs(wildcards):
    """The input tables of one imported dataset: `table`, and `decisions` or `transitions` where given."""
    keys = ("table", "decisions", "transitions")
    paths = {k: import_table(config, wildcards.case, wildcards.dataset, k) for k in keys}
    return {k: p for k, p in paths.items() if p is not None}


def import_args(wildcards, input):
    """`--decisions FILE` / `--transitions FILE` of `swarmkit import`, where the dataset has one."""
    return " ".join(f"--{k} {shlex.quote(input[k])}" for k in ("decisions", "transitions") if k in input.keys())


#: Networks of the S_des confidence rule, Model 1 included (1: Model 1 alone; docs/optimisation.md §4).
DESIRED_MEMBERS = int(config["desired"]["members"])


def member_files(case):
    """Model 1's extra networks 1..K-1 of the S_des confidence rule (none when desired.members is 1)."""
    return [f"{RESULTS}/{case}/model1/members/member{k}.pt" for k in range(1, DESIRED_MEMBERS)]


def case_check(wildcards):
    """`swarmkit check-case`'s report of a case that swarmkit does not ship (none for a built-in case): an
    input of each job of the case that no other job of the case precedes (its datasets, imported or
    simulated, its random benchmarks, its evolutions), so that every job of the case waits for it and a
    faulty case module fails before anything is simulated (tests/test_workflow.py checks the DAG)."""
    if wildcards.case not in EXTERNAL_CASES:
        return []
    return expand(rules.check_case.output[0], case=wildcards.case)


def cross_case(case):
    other = CROSS_PAIRS.get(case)
    return other if other in CASES else None


#: Figures that need the evolutions (the "Simulation-based" series, Fig. 11, and Fig. 12's evolved reference
#: line of A); Figs. 7-8 and 12 also have a `_standalone` variant without it.
EVOLUTION_FIGURES = ("benchmark-box", "benchmark-curves", "evolution", "online")
#: Figures drawn from simulations (benchmarks, evolutions, online runs): none for a data-only case.
SIMULATION_FIGURES = EVOLUTION_FIGURES
STANDALONE_VARIANTS = ("benchmark-box", "benchmark-curves", "online")


def case_figures(case):
    """The registry's figures of one case that the workflow draws (workflow/rules/figures.smk): those the
    paper shows for it (every one, for a case not in the paper), Fig. 12 for the cases of `online.cases`."""
    from swarmkit.plots.registry import expected_for

    expected = {spec.name for spec in expected_for(case)}
    return [
        spec
        for spec in FIGURE_REGISTRY.values()
        if spec.name in FIGURE_INPUTS and (case in ONLINE_CASES if spec.name == "online" else spec.name in expected)
        and (case in SIMULATED_CASES or spec.name not in SIMULATION_FIGURES)
    ]


def figure_files(case, spec, suffix=""):
    """A figure's PNG and PDF (the figure rule of figures.smk)."""
    return expand(rules.figure.output, case=case, stem=spec.stem, suffix=suffix)


def sim2sim_outputs(case):
    """The sim-to-sim products of one case (workflow/rules/sim2sim.smk), when VS4 is configured."""
    if "vs4" not in config["datasets"] or case not in SIMULATED_CASES:
        return []
    return expand([rules.sim2sim_case.output.table, rules.sim2sim_case.output.png], case=case)


def made(paths):
    """``paths``, or in a report-only process (`snakemake --report`, common.smk's REPORT_ONLY) those of them
    that exist: the report of a partial run shows what it made."""
    return [p for p in paths if os.path.exists(p)] if REPORT_ONLY else list(paths)


def case_outputs(case):
    """Every product of one case study (in a report-only process, those that exist: `made`)."""
    return made(
        [path for spec in case_figures(case) for path in figure_files(case, spec)]
        + expand(
            [rules.verify_policy.output.md, rules.verify_policy.output.json, rules.check_blind_spots.output[0]],
            case=case,
        )
        + inspect_outputs(case)
        + sim2sim_outputs(case)
    )


#: The pictures of `swarmkit inspect` (inspect.smk): a PNG and a PDF each, in results/<case>/inspect/.
INSPECT_PICTURES = ("policy_heatmap", "transition_graph", "counterexamples")


def inspect_outputs(case):
    """The policy and its transition graph as pictures (PNG, PDF) and the graph as DOT (inspect.smk)."""
    return expand(list(rules.inspect_policy.output), case=case)


def inspect_output(name, subcategory):
    return report(
        f"{RESULTS}/{{case}}/inspect/{name}.png",
        caption=f"../report/inspect_{name}.rst",
        category="{case}",
        subcategory=f"Inspect: {subcategory}",
    )


def standalone_outputs(case):
    """The standalone pipeline of one case (paper Figs. 4-6, 9-10, Table 2, PR and random benchmarks):
    everything but the evolutions."""
    figs = [p for spec in case_figures(case) if spec.name not in EVOLUTION_FIGURES for p in figure_files(case, spec)]
    figs += [p for spec in case_figures(case) if spec.name in STANDALONE_VARIANTS for p in figure_files(case, spec, "_standalone")]
    tables = [rules.verify_policy.output.md, rules.verify_policy.output.json]
    if case in SIMULATED_CASES:
        tables += [rules.benchmark_pr.output[0], rules.benchmark_pr_paper.output[0], rules.benchmark_random.output[0]]
    return made(figs + expand(tables, case=case) + inspect_outputs(case))


def all_case_outputs(cases):
    return [path for case in cases for path in case_outputs(case)]


# ---------------------------------------------------------------- the inputs of a figure (figures.smk)


def evolution_logbooks(wildcards):
    """Every evolution's logbook of one case (Fig. 11)."""
    n = {"standard": config["evolution"]["standard_reps"], "model-based": config["evolution"]["model_based_reps"]}
    return [
        logbook
        for variant in n
        for logbook in expand(rules.evolve.output.logbook, case=wildcards.case, variant=variant, rep=range(n[variant]))
    ]


def learning_curve_inputs(wildcards):
    curves = expand(rules.train_model1.output.curve, case=wildcards.case)
    if cross_case(wildcards.case):
        curves += expand(rules.cross_case_curve.output[0], case=wildcards.case, vs=VALIDATION_SETS)
    if "vs4" in config["datasets"] and wildcards.case in SIMULATED_CASES:  # Model 1 on the pymunk set (sim2sim.smk)
        curves += expand(rules.model1_curve_pymunk.output[0], case=wildcards.case, dataset="vs4")
    return curves


def benchmark_inputs(wildcards):
    """Random, PR-based, the paper's method (GA, no pins) and, but for `_standalone`, the evolved policy."""
    tables = [rules.benchmark_random.output[0], rules.benchmark_pr.output[0], rules.benchmark_pr_paper.output[0]]
    if wildcards.suffix != "_standalone":
        tables.append(rules.benchmark_evolved.output[0])
    return expand(tables, case=wildcards.case)


def online_figure_inputs(wildcards):
    """Fig. 12's tables: both variants' runs, then the benchmarks drawn as reference lines (the PR-based
    policy, and for A the evolved policy when the evolutions are configured)."""
    tables = expand(
        rules.online.output.table,
        case=wildcards.case,
        method=ONLINE_METHODS,
        variant=["local", "shared"],
    )
    tables += expand(rules.benchmark_pr.output[0], case=wildcards.case)
    if wildcards.case == "A" and EVOLUTION_CONFIGURED and wildcards.suffix != "_standalone":
        tables += expand(rules.benchmark_evolved.output[0], case=wildcards.case)
    return tables


# ---------------------------------------------------------------- the task suite (suite.smk)


def suite_policy(wildcards):
    """The policy file of the suite's `pinned` or `unpinned` series."""
    made_by = rules.optimize_policy_unpinned if wildcards.blind == "unpinned" else rules.suite_optimize
    return expand(made_by.output[0], case=wildcards.case, blind=wildcards.blind)


def suite_inputs(case):
    """What the suite's table reads of one case: the benchmarks (not for a data-only case; the blind-spot
    rule the other way than the config's, suite.smk), S_des of each seed, the workflow's S_des, Table 2 and the
    PR-based policy (its blind-spot check)."""
    files = expand(rules.suite_desired_seeds.output, case=case)
    files += expand([rules.desired_states.output[0], rules.verify_policy.output.json], case=case)
    files += expand(rules.check_blind_spots.output[0], case=case)
    if KNOWN_CASES[case].simulable:
        files += expand(
            [rules.benchmark_random.output[0], rules.benchmark_pr.output[0], rules.benchmark_pr_paper.output[0]],
            case=case,
        )
        files += expand(rules.suite_benchmark.output[0], case=case, blind=SUITE_BLIND_OTHER)
        if EVOLUTION_CONFIGURED:
            files += expand(rules.benchmark_evolved.output[0], case=case)
    return files
