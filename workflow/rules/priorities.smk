# The jobs' priorities on -j2 (docs/performance.md, "Scheduling"; benchmarks/bench_reproduce.py schedules
# with them). figure_priority names rules.<rule>.output, so it is called after every rule file is included.


def evolution_generations(case):
    """The generations of the case's evolutions: the config's (a number, or a mapping case -> number), else
    the case module's (swarmkit.cases, paper Fig. 11)."""
    value = config_value(config, "evolution.generations.{case}", case=case)
    return int(value if value is not None else KNOWN_CASES[case].evolution_generations)


def evolve_priority_of(case, variant):
    """The longest evolutions first, so that on -j2 no long one starts late and leaves a tail: by generations
    x T (B1/B2 300 x 200 s, C 100 x 500 s, A 100 x 200 s), the hybrid's a little before the standard one.
    Positive, above the other jobs' default 0 (snakemake's MILP scheduler would leave a job of negative
    priority unscheduled while it could); benchmarks/bench_reproduce.py schedules with these priorities."""
    size = evolution_generations(case) * float(case_setting(case, "duration")) / 1000.0
    return max(1, int(size)) + (1 if variant == "model-based" else 0)


def evolve_priority(wildcards):
    """The evolve rule's priority (see evolve_priority_of)."""
    return evolve_priority_of(wildcards.case, wildcards.variant)


#: The priority of every job that does not wait for an evolution: the datasets, Model 1 and its ensemble
#: members, and the whole standalone framework after them (Model 2, S_des, the optimisers, verification,
#: the PR-based and random benchmarks under both engines, online learning, the figures that need no
#: evolution). On -j2 they run first and the 24 evolutions fill the cores around and after them: C's
#: 12-minute members training does not wait for the last evolution, and a user sees Table 2 and the figures
#: that need no evolution early in the run instead of at its end (docs/performance.md, "Scheduling").
#: Snakemake's scheduler maximises the SUM of the priorities of the jobs it starts together, so such a job
#: must outrank any two evolutions together (with 100 against two evolutions of 61, a measured run started
#: the evolutions first). Such jobs also run on one thread (`benchmark.threads`, `online.threads`): a
#: 2-thread job waits for two free cores at once, which two 1-thread evolutions rarely leave.
CHAIN_PRIORITY = 1 + 2 * max(evolve_priority_of(c, v) for c in CASES for v in ("standard", "model-based"))


def figure_priority(wildcards):
    """CHAIN_PRIORITY for a figure drawn from no evolution's output, so that it is drawn as soon as its
    tables exist; 0 for one that needs an evolution (Fig. 11, the benchmarks with the evolved series,
    A's Fig. 12), which waits for it anyway. FIGURE_INPUTS and _BY_STEM are figures.smk's."""
    evolved = set(evolution_logbooks(wildcards)) | set(expand(rules.benchmark_evolved.output[0], case=wildcards.case))
    needs_evolution = not evolved.isdisjoint(FIGURE_INPUTS[_BY_STEM[wildcards.stem].name](wildcards))
    return 0 if needs_evolution else CHAIN_PRIORITY
