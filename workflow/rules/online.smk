# Online learning (paper Fig. 12, section "Framework implementation with online learning"): per configured
# case (A, B1) and variant (local, shared), `online.runs` runs of `online.robots` robots that learn Model 2
# from a blank model and re-optimise their policies for S_des during the run; then Fig. 12 with the reference
# lines of the paper's caption from our own benchmarks (A: the evolved policy, when `evolution` is
# configured; both cases: the PR-based policy). Its helpers are at the end of common.smk.

rule online:
    """One online-learning experiment: F_g(t) of every run, and each robot's final policy and model."""
    input:
        desired=f"{RESULTS}/{{case}}/desired.json",
    output:
        table=f"{RESULTS}/{{case}}/online/{{variant}}.parquet",
        npz=f"{RESULTS}/{{case}}/online/{{variant}}.npz",
    log:
        f"{RESULTS}/{{case}}/logs/online_{{variant}}.log",
    params:
        runs=ONLINE["runs"] if ONLINE else 0,
        robots=ONLINE["robots"] if ONLINE else 0,
        duration=ONLINE["duration"] if ONLINE else 0,
        arena=ONLINE["arena"] if ONLINE else "",
        nm=(
            "--iterations {iterations} --xatol {xatol} --fatol {fatol}".format(**ONLINE["nelder_mead"])
            if ONLINE
            else ""
        ),
        extra=lambda w: case_params_args(w.case),
        seed=config["root_seed"],
    threads: ONLINE["threads"] if ONLINE else 1
    conda:
        "../envs/swarmkit.yaml"
    shell:
        "swarmkit online {wildcards.case} --variant {wildcards.variant} --runs {params.runs}"
        " --robots {params.robots} --duration {params.duration} --arena {params.arena} {params.nm}"
        " --seed {params.seed} --threads {threads} {params.extra} --desired {input.desired}"
        " --out {output.table} --npz {output.npz} 2> {log}"


rule fig12_online:
    input:
        online=expand(f"{RESULTS}/{{{{case}}}}/online/{{variant}}.parquet", variant=ONLINE_VARIANTS),
        references=online_references,
    output:
        figure_output("fig12_online"),
    log:
        f"{RESULTS}/{{case}}/logs/fig12.log",
    params:
        out=lambda w, output: output[0][: -len(".png")],
    conda:
        "../envs/swarmkit.yaml"
    shell:
        "swarmkit figure online --case {wildcards.case} --out {params.out} {input.online} {input.references}"
        " 2> {log}"


rule fig12:
    """Fig. 12 of every configured online case: `snakemake -j2 fig12`."""
    input:
        [figure(c, "fig12_online") for c in ONLINE_CASES],
