"""Sub-commands of the ``swarmkit`` CLI: the registration list, one line per command.

Each entry names where its command is declared, ``"module:NAME"`` or ``"module"``: an object (or module) with
``add_arguments(parser)`` and ``run(args) -> int``. A step's command is its
:class:`~swarmkit.cli_steps.StepCommand`, declared in the step's module beside the ``Settings``, ``Inputs``
and ``Outputs`` it is built from; the modules of this package are the few commands that are no step
(``estimate``, ``progress``, ``check-case``, ``config show``, ``config-schema``, ``policy show``, ``cache``)
and ``online``, whose step module declares no argument fields. The list holds what the CLI needs before it
imports one: the name, the declaration's place and the one-line help. Why a list and not discovery by
importing every module: a step's module brings its libraries (torch for Model 1, numba for the engine,
pandas for tables), and ``swarmkit --help`` or a dataset shard must not pay for all of them at start-up
(every workflow job starts one ``swarmkit`` process; docs/performance.md, "Job start-up").
"""

from __future__ import annotations

import importlib
from typing import Any, NamedTuple


class Command(NamedTuple):
    """One sub-command: where it is declared (``"module:NAME"`` or a module) and the help line of
    ``swarmkit --help``."""

    target: str
    help: str

    @property
    def module(self) -> str:
        """The module the command's declaration is in (imported for its ``--help``)."""
        return self.target.partition(":")[0]


def load(target: str) -> Any:
    """The declaration ``"module:NAME"`` (or the module ``"module"``), with ``add_arguments`` and ``run``."""
    module, _, name = target.partition(":")
    loaded = importlib.import_module(module)
    return getattr(loaded, name) if name else loaded


S = "swarmkit.steps."
C = "swarmkit.commands."

COMMANDS: dict[str, Command] = {
    "simulate": Command(
        S + "simulate:CLI",
        "simulate a dataset of runs (random or fixed policy) into a folder of Parquet tables",
    ),
    "import": Command(
        S + "import_data:CLI",
        "import one's own runs (a CSV or Parquet table of another simulator or of robots) as a dataset",
    ),
    "combine": Command(
        S + "simulate:COMBINE",
        "combine the shard folders of one dataset into a dataset (byte-identical to a single job's)",
    ),
    "policy": Command(C + "policy", "inspect policy files (show: a labelled table of the probabilities)"),
    "animate": Command(
        S + "animate:CLI",
        "simulate one run and animate it (.gif; .mp4 if ffmpeg is installed; .png for one frame)",
    ),
    "train-model1": Command(
        S + "model1:CLI",
        "Train Model 1 (the micro-macro network) and record its learning curve on validation sets (Fig. 4).",
    ),
    "train-model1-members": Command(
        S + "model1:MEMBERS",
        "Train Model 1's recipe with K-1 more seeds, together, for the S_des confidence rule "
        "(docs/optimisation.md section 4).",
    ),
    "evaluate-model1": Command(
        S + "model1:EVALUATE",
        "Evaluate a saved Model 1 on a dataset: per-run correlations or the learning curve, "
        "and one run's F_g.",
    ),
    "desired-states": Command(
        S + "desired:CLI",
        "Extract the desired local states S_des by maximising Model 1 over sets of observed states.",
    ),
    "model2": Command(
        S + "model2:CLI", "build Model 2 (transition model) from a dataset's transition counts"
    ),
    "optimize": Command(
        S + "optimize:CLI", "optimise a policy for the desired states by the PageRank fitness F_pr on Model 2"
    ),
    "check-blind-spots": Command(
        S + "blind_spot_check:CLI",
        "keep a policy's blind-spot pins unless fresh runs score the optimum with nothing pinned higher",
    ),
    "verify": Command(
        S + "verify:CLI",
        "verify a policy on Model 2: static states, Propositions 1 and 2 (Table 2, Markdown and JSON)",
    ),
    "inspect": Command(
        S + "inspect:CLI",
        "draw a policy and its transition graph (heat map, graph of G with Table 2's counterexamples, DOT)",
    ),
    "benchmark": Command(
        S + "benchmark:CLI",
        "benchmark a policy file (or random policies) by simulation: F_g(t) of every run (Figs. 7-8)",
    ),
    "evolve": Command(
        S + "evolve:CLI",
        "evolve a policy by simulation: standard GA or the model-based hybrid (Fig. 11), checkpointed",
    ),
    "online": Command(
        C + "online:CLI",
        "online learning: robots learn Model 2 during the run and re-optimise their policies (Fig. 12)",
    ),
    "compare-engines": Command(
        S + "sim2sim:COMPARE_ENGINES",
        "final fitness of reference policies under both engines, with Welch's t and Mann-Whitney (CSV)",
    ),
    "sim2sim": Command(
        S + "sim2sim:CLI",
        "sim-to-sim table (CSV) and box plot: the same policies' final fitness under numba and pymunk",
    ),
    "figure": Command(
        S + "figures:CLI",
        "Draw one of the paper's figures (PNG and PDF) from result tables (CSV or Parquet).",
    ),
    "suite-desired": Command(
        S + "suite:SEEDS_CLI",
        "S_des of each of several Model 1 networks alone, in one process (the task suite's seeds)",
    ),
    "suite-report": Command(
        S + "suite:CLI",
        "write the task suite's table (results/suite.md): each task's benchmarks, S_des over seeds, Table 2",
    ),
    "summary": Command(
        S + "figures:SUMMARY",
        "write the summary page (results/index.md) listing every figure and verification report",
    ),
    "estimate": Command(
        C + "estimate",
        "project a workflow target's wall time on this machine (a short calibration, cached), before it runs",
    ),
    "progress": Command(
        C + "progress",
        "a running workflow's progress weighted by each job's projected cost, with an ETA (reads its files)",
    ),
    "cache": Command(
        C + "cache",
        "what the compiled-kernel and ETA caches hold, and their size; prune: remove what nobody used lately",
    ),
    "reproduction": Command(
        S + "reproduction:CLI",
        "write the reproduction report (results/reproduction.md): every claim of the paper, ours, a verdict",
    ),
    "check-case": Command(
        C + "check_case",
        "check a case study (--case-module adds one): its declarations, short runs, then runs at its scale",
    ),
    "config": Command(
        C + "config_show",
        "show the merged config a run will use: config/config.yaml, your --configfile, defaults, cases",
    ),
    "config-schema": Command(
        C + "config_schema",
        "write the workflow's config schema (workflow/schemas/config.schema.yaml) from the steps' Settings",
    ),
}
