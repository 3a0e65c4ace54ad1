# The task suite (swarmkit.steps.suite; docs/task-suite.md): for every configured case, what the suite's
# table needs beyond the standalone framework, and the table itself (results/suite.md).
#
#   snakemake -j2 suite --configfile config/suite.yaml      the suite's tasks (examples/), declared there
#
# Each rule calls one `swarmkit` command: Model 1 networks of SUITE_SEEDS x desired.members - 1 more seeds
# (network 0 is model1.pt; train-model1-members), S_des of each seed's ensemble of desired.members networks,
# as the workflow's desired_states makes it (suite-desired), the PR-based policy optimised
# with the blind-spot rule set the other way than the config's and benchmarked, and the report (its inputs:
# paths.smk, suite_inputs). The random, PR-based, paper's-method and evolved benchmarks and Table 2 are
# benchmark.smk's, evolve.smk's and verify.smk's.

#: Model 1 networks whose S_des the table compares (issue 33: "S_des stable for >= 4 of 5 seeds").
SUITE_SEEDS = 5
#: The blind-spot rule's two settings, as the suite's files name them (pin or not).
BLIND_CHOICES = {"pinned": True, "unpinned": False}
#: The setting the config does not use: the suite optimises and benchmarks it beside the config's own
#: (benchmark_pr), so that the table shows what the rule costs or gains on each task.
SUITE_BLIND_OTHER = [
    b for b, pin in BLIND_CHOICES.items() if pin != lookup(dpath="optimize/blind_spots/pin", within=config)
]
#: The blind-spot rule's threshold when the suite pins (the config's `optimize.blind_spots.delta`).
SUITE_BLIND_DELTA = lookup(dpath="optimize/blind_spots/delta", within=config)


#: Networks the suite's S_des seeds need: SUITE_SEEDS ensembles of desired.members (network 0: model1.pt).
SUITE_NETWORKS = SUITE_SEEDS * DESIRED_MEMBERS


rule suite_model1_seeds:
    """Model 1's recipe with SUITE_NETWORKS - 1 more seeds (network 0 is model1.pt): the S_des seeds, each an
    ensemble of desired.members networks as the workflow's S_des is. Members 1..K-1 have the seeds of the
    workflow's model1/members/ and are not used (seed 0 is the workflow's own networks)."""
    input:
        train=lambda w: dataset_tables(w.case, "train"),
        vs1=lambda w: dataset_tables(w.case, "vs1"),
    output:
        models=[f"{RESULTS}/{{case}}/suite/members/member{k}.pt" for k in range(1, SUITE_NETWORKS)],
    log:
        f"{RESULTS}/{{case}}/logs/suite_model1_seeds.log",
    params:
        train=lambda w: dataset_dir(w.case, "train"),
        vs1=lambda w: dataset_dir(w.case, "vs1"),
        out_dir=lambda w: f"{RESULTS}/{w.case}/suite/members",
        settings=step_args(Model1MembersSettings, skip=("threads", "members")),
        members=SUITE_NETWORKS,
    threads: setting_value("model1.threads")
    resources:
        mem_mb=4000,
    conda:
        "../envs/swarmkit.yaml"
    shell:
        "swarmkit train-model1-members --train {params.train} --validate {params.vs1} --members {params.members}"
        " {params.settings} --threads {threads} --out-dir {params.out_dir} > {log} 2>&1"


rule suite_desired_seeds:
    """S_des of each seed g's ensemble (networks g*K .. g*K+K-1, K = desired.members), as desired_states
    makes it, in one process. Seed 0 is the workflow's own S_des: model1.pt and model1/members/ (a network
    trained in a batch of another size is not bit-equal: float rounding grows over training), the other
    seeds the suite's networks K..SUITE_NETWORKS-1."""
    input:
        models=lambda w: [
            *expand(rules.train_model1.output.model, case=w.case),
            *member_files(w.case),
            *expand(rules.suite_model1_seeds.output.models[DESIRED_MEMBERS - 1 :], case=w.case),
        ],
        train=lambda w: dataset_tables(w.case, "train"),
    output:
        [f"{RESULTS}/{{case}}/suite/desired_seed{k}.json" for k in range(SUITE_SEEDS)],
    log:
        f"{RESULTS}/{{case}}/logs/suite_desired_seeds.log",
    params:
        train=lambda w: dataset_dir(w.case, "train"),
        out_dir=lambda w: f"{RESULTS}/{w.case}/suite",
        settings=step_args(DesiredSettings),
        per_seed=DESIRED_MEMBERS,
    conda:
        "../envs/swarmkit.yaml"
    shell:
        "swarmkit suite-desired --models {input.models} --per-seed {params.per_seed} --train {params.train}"
        " {params.settings} --out-dir {params.out_dir} > {log} 2>&1"


rule suite_optimize:
    """The PR-based policy with the one-step blind spots pinned and unchecked, the suite's `pinned` series
    when the config does not pin (SUITE_BLIND_OTHER); its `unpinned` series is the workflow's own
    optimize_policy_unpinned (suite_policy)."""
    input:
        model2=rules.model2.output.model,
        evidence=rules.model2.output.evidence,
        desired=rules.desired_states.output[0],
    output:
        f"{RESULTS}/{{case}}/suite/policy_{{blind}}.yaml",
    log:
        f"{RESULTS}/{{case}}/logs/suite_optimize_{{blind}}.log",
    wildcard_constraints:
        blind="pinned",
    params:
        settings=step_args(OptimizeSettings),
        pin=lambda w: f"--blind-spot-delta {SUITE_BLIND_DELTA}" if BLIND_CHOICES[w.blind] else "",
    conda:
        "../envs/swarmkit.yaml"
    shell:
        "swarmkit optimize --model2 {input.model2} --desired {input.desired} {params.settings}"
        " --evidence {input.evidence} {params.pin} --no-progress --out {output} 2> {log}"


rule suite_benchmark:
    """The pinned or unpinned PR-based policy over `benchmark.runs` fresh runs."""
    input:
        suite_policy,
    output:
        f"{RESULTS}/{{case}}/suite/benchmark_{{blind}}.parquet",
    log:
        f"{RESULTS}/{{case}}/logs/suite_benchmark_{{blind}}.log",
    wildcard_constraints:
        blind="|".join(BLIND_CHOICES),
    params:
        settings=step_args(BenchmarkSettings),
        case=lambda w: case_params_args(w.case),
        series=lambda w: f"PR-based ({w.blind})",
    threads: setting_value("benchmark.threads")
    conda:
        "../envs/swarmkit.yaml"
    shell:
        "swarmkit benchmark {wildcards.case} --policy {input} --series '{params.series}' {params.settings}"
        " {params.case} --threads {threads} --no-progress --out {output} 2> {log}"


rule suite_report:
    """The suite's table: results/suite.md (and suite.json, its numbers)."""
    input:
        [path for case in CASES for path in suite_inputs(case)],
    output:
        md=f"{RESULTS}/suite.md",
        json=f"{RESULTS}/suite.json",
    log:
        f"{RESULTS}/logs/suite_report.log",
    params:
        results=lambda w, output: str(Path(output.md).parent),
        cases=" ".join(CASES),
        seed=ROOT_SEED,
    conda:
        "../envs/swarmkit.yaml"
    shell:
        "swarmkit suite-report --results {params.results} --cases {params.cases} --out {output.md}"
        " --json-out {output.json} --header \"command=$SWARMKIT_WORKFLOW_COMMAND\" --header 'root seed={params.seed}'"
        " 2> {log}"


rule suite:
    """The task suite's table of every configured case (`snakemake -j2 suite --configfile config/suite.yaml`)."""
    input:
        rules.suite_report.output.md,
