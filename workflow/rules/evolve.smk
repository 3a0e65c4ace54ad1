# Standard and model-based hybrid evolution (paper Fig. 11) and the evolved-policy benchmark (Figs. 7-8).
#
# Per case: `evolution.standard_reps` standard and `evolution.model_based_reps` model-based evolutions
# (paper scale 3 + 3), each `evolution.generations[case]` generations (A 100, B1 300, B2 300, C 100). Every
# evolution writes a checkpoint after each generation beside its outputs; a job that was killed resumes from
# it when rerun (`--resume` is passed when the checkpoint exists). A checkpoint written with other settings
# (population, reruns, seed...) is refused with a clear error: delete it to start over.

EVOLUTION = config.get("evolution", {})
#: Repetitions per variant (paper scale 3 + 3).
EVOLUTION_REPS = {
    "standard": int(EVOLUTION.get("standard_reps", 3)),
    "model-based": int(EVOLUTION.get("model_based_reps", 3)),
}
#: Generations per case: a mapping case -> number, or one number for every case.
EVOLUTION_GENERATIONS = EVOLUTION.get("generations", {"A": 100, "B1": 300, "B2": 300, "C": 100})
EVOLUTION_ROBOTS = "-".join(str(int(n)) for n in EVOLUTION.get("robots", [10, 19]))


rule evolve:
    """One evolution (standard or model-based) of one case: its logbook and its final best policy."""
    output:
        logbook=f"{RESULTS}/{{case}}/evolution/{{variant}}_{{rep}}.csv",
        policy=f"{RESULTS}/{{case}}/evolution/{{variant}}_{{rep}}.yaml",
    log:
        f"{RESULTS}/{{case}}/logs/evolve_{{variant}}_{{rep}}.log",
    wildcard_constraints:
        variant="standard|model-based",
        rep=r"\d+",
    params:
        checkpoint=lambda w: f"{RESULTS}/{w.case}/evolution/{w.variant}_{w.rep}.ckpt",
        generations=lambda w: (
            EVOLUTION_GENERATIONS.get(w.case, 100)
            if isinstance(EVOLUTION_GENERATIONS, dict)
            else EVOLUTION_GENERATIONS
        ),
        population=EVOLUTION.get("population", 100),
        reruns=EVOLUTION.get("reruns", 5),
        robots=EVOLUTION_ROBOTS,
        arena=EVOLUTION.get("arena", "square20"),
        pr_population=EVOLUTION.get("pr_population", 20),
        pr_generations=EVOLUTION.get("pr_generations", 500),
        model1_lr=EVOLUTION.get("model1_lr", 1e-3),
        model1_batch=EVOLUTION.get("model1_batch_size", 256),
        model1_max=EVOLUTION.get("model1_max_samples", 200000),
        duration=lambda w: case_setting(w.case, "duration"),
        extra=lambda w: case_params_args(w.case),
        seed=config["root_seed"],
    threads: EVOLUTION.get("threads", 2)
    resources:
        mem_mb=4000,
    conda:
        "../envs/swarmkit.yaml"
    shell:
        "resume=''; if [ -f {params.checkpoint} ]; then resume=--resume; fi; "
        "swarmkit evolve {wildcards.case} --variant {wildcards.variant} --generations {params.generations}"
        " --population {params.population} --reruns {params.reruns} --robots {params.robots}"
        " --duration {params.duration} --arena {params.arena} --seed {params.seed} --rep {wildcards.rep}"
        " --pr-population {params.pr_population} --pr-generations {params.pr_generations}"
        " --model1-lr {params.model1_lr} --model1-batch-size {params.model1_batch}"
        " --model1-max-samples {params.model1_max}"
        " --checkpoint {params.checkpoint} $resume --out-logbook {output.logbook} --out-policy {output.policy}"
        " --threads {threads} --no-progress {params.extra} 2> {log}"


rule benchmark_evolved:
    """The best policy of the standard evolution rep 0 over `benchmark.runs` fresh runs (series
    "Simulation-based" of Figs. 7-8), benchmark_robots robots, square20, the case's duration."""
    input:
        f"{RESULTS}/{{case}}/evolution/standard_0.yaml",
    output:
        f"{RESULTS}/{{case}}/benchmark/evolved.parquet",
    log:
        f"{RESULTS}/{{case}}/logs/benchmark_evolved.log",
    params:
        runs=config["benchmark"].get("runs", 100),
        robots=lambda w: case_setting(w.case, "benchmark_robots"),
        duration=lambda w: case_setting(w.case, "duration"),
        extra=lambda w: case_params_args(w.case),
        seed=config["root_seed"],
    threads: 2
    conda:
        "../envs/swarmkit.yaml"
    shell:
        "swarmkit benchmark {wildcards.case} --policy {input} --series Simulation-based --runs {params.runs}"
        " --robots {params.robots} --duration {params.duration} --seed {params.seed}"
        " --threads {threads} --no-progress {params.extra} --out {output} 2> {log}"


rule fig11_evolution:
    """Fig. 11: mean population fitness per generation, standard against model-based (log generation axis)."""
    input:
        lambda w: [
            f"{RESULTS}/{w.case}/evolution/{variant}_{rep}.csv"
            for variant, reps in EVOLUTION_REPS.items()
            for rep in range(reps)
        ],
    output:
        figure_output(FIGURES["fig11"]),
    log:
        f"{RESULTS}/{{case}}/logs/fig11.log",
    params:
        out=lambda w, output: output[0][: -len(".png")],
    conda:
        "../envs/swarmkit.yaml"
    shell:
        "swarmkit figure evolution --case {wildcards.case} --out {params.out} {input} 2> {log}"
