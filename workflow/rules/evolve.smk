# Standard and model-based hybrid evolution (swarmkit.steps.evolve; paper Fig. 11, and the evolved policy
# benchmarked in workflow/rules/benchmark.smk for Figs. 7-8).
#
# Per case: `evolution.standard_reps` standard and `evolution.model_based_reps` model-based evolutions
# (paper scale 3 + 3), each `evolution.generations` generations (a number, or a mapping case -> number: paper
# scale A 100, B1 300, B2 300, C 100). Every evolution writes a checkpoint after each generation beside its
# outputs; a job that was killed resumes from it when rerun (`--resume` is passed when the checkpoint exists).
# A checkpoint written with other settings (population, reruns, seed...) is refused with a clear error:
# delete it to start over.

rule evolve:
    """One evolution (standard or model-based) of one case: its logbook and its final best policy."""
    input:
        case_check,
    output:
        logbook=f"{RESULTS}/{{case}}/evolution/{{variant}}_{{rep}}.csv",
        policy=f"{RESULTS}/{{case}}/evolution/{{variant}}_{{rep}}.yaml",
    log:
        f"{RESULTS}/{{case}}/logs/evolve_{{variant}}_{{rep}}.log",
    params:
        checkpoint=lambda w, output: str(Path(output.policy).with_suffix(".ckpt")),
        settings=step_args(EvolutionSettings),
        case=lambda w: case_params_args(w.case),
    threads: setting_value("evolution.threads")
    priority: evolve_priority
    resources:
        mem_mb=4000,
    conda:
        "../envs/swarmkit.yaml"
    shell:
        "resume=''; if [ -f {params.checkpoint} ]; then resume=--resume; fi; swarmkit evolve {wildcards.case}"
        " --variant {wildcards.variant} --rep {wildcards.rep} {params.settings} {params.case}"
        " --checkpoint {params.checkpoint}"
        " $resume --out-logbook {output.logbook} --out-policy {output.policy} --threads {threads} --no-progress 2> {log}"
