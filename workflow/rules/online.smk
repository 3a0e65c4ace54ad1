# Online learning (swarmkit.steps.online; paper Fig. 12, section "Framework implementation with online
# learning"): per case of `online.cases`, method of `online.methods` (exact, nelder-mead) and variant (local,
# shared), `online.runs` runs of `online.robots` robots that learn Model 2 from a blank model and re-optimise
# their policies for S_des during the run.
# Fig. 12 itself is drawn by the figure rule (workflow/rules/figures.smk; inputs: paths.smk's
# online_figure_inputs). Leave the `online` section out of the config to skip both.


rule online:
    """One online-learning experiment: F_g(t) of every run, and each robot's final policy and model."""
    input:
        desired=rules.desired_states.output[0],
    output:
        table=f"{RESULTS}/{{case}}/online/{{method}}/{{variant}}.parquet",
        npz=f"{RESULTS}/{{case}}/online/{{method}}/{{variant}}.npz",
    log:
        f"{RESULTS}/{{case}}/logs/online_{{method}}_{{variant}}.log",
    params:
        settings=step_args(OnlineSettings),
        case=lambda w: case_params_args(w.case),
    threads: config["online"]["threads"] if "online" in config else 1
    priority: CHAIN_PRIORITY
    conda:
        "../envs/swarmkit.yaml"
    shell:
        "swarmkit online {wildcards.case} --method {wildcards.method} --variant {wildcards.variant}"
        " {params.settings} {params.case}"
        " --threads {threads}"
        " --desired {input.desired} --out {output.table} --npz {output.npz} 2> {log}"
