"""Sub-commands of the ``swarmkit`` CLI: the registration list, one line per command.

Each command module defines ``add_arguments(parser)`` and ``run(args) -> int``; this list holds what the CLI
needs before it imports one: the command's name, its module and its one-line help. Why a list and not
discovery by importing every module: a step's module brings its libraries (torch for Model 1, numba for
the engine, pandas for tables), and ``swarmkit --help`` or a dataset shard must not pay for all of them at
start-up (every workflow job starts one ``swarmkit`` process; docs/performance.md, "Job start-up").
"""

from __future__ import annotations

from typing import NamedTuple


class Command(NamedTuple):
    """One sub-command: its module in this package and the help line of ``swarmkit --help``."""

    module: str
    help: str


COMMANDS: dict[str, Command] = {
    "simulate": Command(
        "simulate", "simulate a dataset of runs (random or fixed policy) into a folder of Parquet tables"
    ),
    "import": Command(
        "import_data",
        "import one's own runs (a CSV or Parquet table of another simulator or of robots) as a dataset",
    ),
    "combine": Command(
        "combine",
        "combine the shard folders of one dataset into a dataset (byte-identical to a single job's)",
    ),
    "policy": Command("policy", "inspect policy files (show: a labelled table of the probabilities)"),
    "animate": Command(
        "animate", "simulate one run and animate it (.gif; .mp4 if ffmpeg is installed; .png for one frame)"
    ),
    "train-model1": Command(
        "train_model1",
        "Train Model 1 (the micro-macro network) and record its learning curve on validation sets (Fig. 4).",
    ),
    "train-model1-members": Command(
        "train_model1_members",
        "Train Model 1's recipe with K-1 more seeds, together, for the S_des confidence rule "
        "(docs/optimisation.md section 4).",
    ),
    "evaluate-model1": Command(
        "evaluate_model1",
        "Evaluate a saved Model 1 on a dataset: per-run correlations or the learning curve, "
        "and one run's F_g.",
    ),
    "desired-states": Command(
        "desired_states",
        "Extract the desired local states S_des by maximising Model 1 over sets of observed states.",
    ),
    "model2": Command("model2", "build Model 2 (transition model) from a dataset's transition counts"),
    "optimize": Command(
        "optimize", "optimise a policy for the desired states by the PageRank fitness F_pr on Model 2"
    ),
    "verify": Command(
        "verify",
        "verify a policy on Model 2: static states, Propositions 1 and 2 (Table 2, Markdown and JSON)",
    ),
    "inspect": Command(
        "inspect",
        "draw a policy and its transition graph (heat map, graph of G with Table 2's counterexamples, DOT)",
    ),
    "benchmark": Command(
        "benchmark",
        "benchmark a policy file (or random policies) by simulation: F_g(t) of every run (Figs. 7-8)",
    ),
    "evolve": Command(
        "evolve",
        "evolve a policy by simulation: standard GA or the model-based hybrid (Fig. 11), checkpointed",
    ),
    "online": Command(
        "online",
        "online learning: robots learn Model 2 during the run and re-optimise their policies (Fig. 12)",
    ),
    "compare-engines": Command(
        "compare_engines",
        "final fitness of reference policies under both engines, with Welch's t and Mann-Whitney (CSV)",
    ),
    "sim2sim": Command(
        "sim2sim",
        "sim-to-sim table (CSV) and box plot: the same policies' final fitness under numba and pymunk",
    ),
    "figure": Command(
        "figure", "Draw one of the paper's figures (PNG and PDF) from result tables (CSV or Parquet)."
    ),
    "summary": Command(
        "summary", "write the summary page (results/index.md) listing every figure and verification report"
    ),
    "estimate": Command(
        "estimate",
        "project a workflow target's wall time on this machine (a short calibration, cached), before it runs",
    ),
    "progress": Command(
        "progress",
        "a running workflow's progress weighted by each job's projected cost, with an ETA (reads its files)",
    ),
    "reproduction": Command(
        "reproduction",
        "write the reproduction report (results/reproduction.md): every claim of the paper, ours, a verdict",
    ),
    "check-case": Command(
        "check_case",
        "check a case study (--case-module adds one): its declarations, then a short run in both engines",
    ),
    "config-schema": Command(
        "config_schema",
        "write the workflow's config schema (workflow/schemas/config.schema.yaml) from the steps' Settings",
    ),
}
