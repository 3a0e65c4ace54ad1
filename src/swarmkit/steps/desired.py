"""The ``desired-states`` step (paper Sec. 3.1): S_des, the set of observed local states that Model 1 rates
best, from a saved Model 1 and its training dataset (docs/optimisation.md); with ensemble members, the mean
network's best set, the near-tie the members cannot resolve reported (``desired.resolve: mean``,
docs/optimisation.md § 4c), that near-tie resolved by what the members agree on (``tie``), or the best set
among the states whose effect the networks agree is positive (the confidence rule, § 4)."""

from __future__ import annotations

import os
from dataclasses import dataclass
from typing import TYPE_CHECKING

from swarmkit.cli_steps import Call, StepCommand, arg
from swarmkit.settings import setting

if TYPE_CHECKING:
    from swarmkit.desired.search import DesiredStates

Path_ = str | os.PathLike[str]


@dataclass(frozen=True)
class Settings:
    method: str = setting(
        "auto",
        "exhaustive (every set), ga (DEAP, the original's settings) or auto (exhaustive up to 20 states)",
        config="desired.method",
        choices=("auto", "exhaustive", "ga"),
    )
    query: str = setting(
        "fractions",
        "how a set B is put to Model 1: B/sum(B), raw 0/1 (the original), or mixed into the mean P_s",
        config="desired.query",
        choices=("fractions", "binary", "mixture"),
    )
    seed: int = setting(
        0,
        "root seed (the GA's seed is seeding.step_seed(root, case, 'desired'))",
        config="root_seed",
        minimum=0,
    )
    top: int = setting(10, "how many best sets to report", config="desired.top", minimum=1)
    confidence: float = setting(
        0.99,
        "with --members: one-sided t level of the members' agreement (a state's effect positive; for the tie "
        "rule also a set's score below the best)",
        config="desired.confidence",
        minimum=0.5,
        exclusive_maximum=1,
    )
    resolve: str = setting(
        "mean",
        "with --members: mean (the mean network's best set; a near-tie, the sets the members cannot tell "
        "from it, is reported), tie (the near-tie resolved by the states every tied set holds and the "
        "confident ones), confidence (search the confident states only); docs/optimisation.md section 4c",
        config="desired.resolve",
        choices=("mean", "tie", "confidence"),
    )


@dataclass(frozen=True)
class Inputs:
    #: Model 1's weights (model1.pt, with its JSON sidecar beside it).
    model: Path_ = arg("weights file (model1.pt)", flag="--model", metavar="FILE")
    #: The training dataset folder (its observed states and mean distribution).
    train: Path_ = arg("training dataset (observed states)", flag="--train", metavar="DIR")
    #: More Model 1 networks of the same recipe and other seeds (``train-model1-members``): with them a state
    #: may enter S_des only when the networks agree its effect is positive (docs/optimisation.md §4).
    members: tuple[Path_, ...] = arg(
        "more Model 1 networks of other seeds (train-model1-members): a state may enter S_des only when "
        "its effect is positive with --confidence over --model and these (mixture query; "
        "docs/optimisation.md section 4)",
        flag="--members",
        nargs="+",
        metavar="FILE",
        default=(),
    )


@dataclass(frozen=True)
class Outputs:
    desired: Path_ = arg("output file (desired.json)", flag="--out", metavar="JSON")


def run(settings: Settings, inputs: Inputs, outputs: Outputs) -> DesiredStates:
    """S_des of a saved model (and its ensemble members) over the states observed in its training data.

    Every model must be of the dataset's case. The JSON output is written atomically, only after the search
    succeeded; it records whether Model 1 was trained on this very dataset (runs hash) and the members.
    """
    import json

    from swarmkit.atomic import atomic_path
    from swarmkit.data.runs import load_runs
    from swarmkit.desired.ensemble import desired_states_ensemble
    from swarmkit.desired.search import desired_states, mean_distribution, observed_states
    from swarmkit.errors import SwarmkitError
    from swarmkit.model1.ensemble import check_members
    from swarmkit.model1.estimator import MicroMacroModel, check_case
    from swarmkit.model1.files import read_sidecar
    from swarmkit.seeding import int_seed, step_seed

    if inputs.members and settings.query != "mixture":
        raise SwarmkitError(
            f"--members needs --query mixture (got {settings.query!r}): the confidence rule ranks the "
            "states' mixture effects"
        )
    meta = read_sidecar(inputs.model)
    runs = load_runs(inputs.train)
    models = []
    for path in (inputs.model, *inputs.members):
        model = MicroMacroModel.load(path, case=runs.case)
        check_case(model, runs, what="training dataset")
        models.append(model)
    check_members(models, [str(p) for p in (inputs.model, *inputs.members)])
    # The GA's own stream: every case gets another seed from the one root seed.
    seed = int_seed(step_seed(settings.seed, runs.case, "desired"))
    observed = observed_states(runs, models[0].n_states)
    reference = mean_distribution(runs) if settings.query == "mixture" else None
    if inputs.members:
        result = desired_states_ensemble(
            models,
            observed,
            reference=reference,
            level=settings.confidence,
            resolve=settings.resolve,
            method=settings.method,
            seed=seed,
            top=settings.top,
        )
    else:
        result = desired_states(
            models[0],
            observed,
            method=settings.method,
            seed=seed,
            top=settings.top,
            query=settings.query,
            reference=reference,
        )
    payload = result.to_dict()
    payload["model"] = str(inputs.model)
    if inputs.members:
        payload["members"] = [str(p) for p in inputs.members]
    payload["training_data"] = {"path": str(inputs.train), "runs_hash": runs.runs_hash, "n_runs": runs.n_runs}
    trained_on = (meta.get("training_data") or {}).get("runs_hash")
    payload["model_trained_on_this_data"] = trained_on == runs.runs_hash
    with atomic_path(outputs.desired) as tmp:
        tmp.write_text(json.dumps(payload, indent=2, ensure_ascii=False) + "\n", encoding="utf-8")
    return result


def _report(result: DesiredStates, c: Call) -> list[str]:
    tie = ""
    if result.tie and len(result.tie["sets"]) > 1:
        tie = f"; a near-tie of {len(result.tie['sets'])} sets, resolved: {result.tie['resolved']}"
    lines = [
        f"S_des = {list(result.desired)} (predicted F_g {result.predicted_fitness:.3f}, {result.method}{tie})"
    ]
    if result.confidence:
        lines.append(
            f"confident over {len(result.confidence['members'])} networks at "
            f"{result.confidence['level']}: {result.confidence['confident']}"
        )
    if tie:
        lines.append(tie_line(result.tie))
    return lines


def tie_line(tie: dict) -> str:
    """The near-tie in one line: the tied sets, their scores and spread, and how it was resolved."""
    sets = tie["sets"]
    shown = "; ".join(
        f"{s['states']} {s['predicted_fitness']:.4f} (-{s['below_best']:.4f} ± {s['se']:.4f})"
        for s in sets[:4]
    )
    more = f"; +{len(sets) - 4} more" if len(sets) > 4 else ""
    return (
        f"near-tie (score, below the best ± its standard error over the members): {shown}{more}; "
        f"they differ in {tie['differing']} -> {tie['desired']}"
    )


#: ``swarmkit desired-states`` (swarmkit.cli_steps).
CLI = StepCommand(run, Settings, Inputs, Outputs, report=_report)
