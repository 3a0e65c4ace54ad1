"""The ``model2`` step (paper Sec. 3.2): a dataset's transition counts -> Model 2, its Fig. 6 convergence
table and the per-state action evidence (blind spots, docs/optimisation.md).

Everything is computed before anything is written; each output is written atomically.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from typing import TYPE_CHECKING

from swarmkit.cli_steps import Call, StepCommand, arg
from swarmkit.settings import setting

if TYPE_CHECKING:
    from swarmkit.model2.estimator import TransitionModel

Path_ = str | os.PathLike[str]


@dataclass(frozen=True)
class Settings:
    seed: int = setting(0, "root seed of the evidence bootstrap", config="root_seed", minimum=0)


@dataclass(frozen=True)
class Inputs:
    dataset: Path_ = arg("dataset folder (runs, log, transitions)", flag="--dataset")


@dataclass(frozen=True)
class Outputs:
    model: Path_ = arg("model file (JSON; the counts go beside it as .npz)", flag="--out")
    #: The Fig. 6 table (Parquet, or CSV when the name ends in ``.csv``), or None.
    convergence: Path_ | None = arg(
        "optional Fig. 6 table (Parquet, or CSV by extension): estimate after i runs minus final",
        flag="--convergence-out",
        default=None,
    )
    #: The action-evidence file (JSON) for blind spots, or None.
    evidence: Path_ | None = arg(
        "optional action-evidence file (JSON): per-state effect of the action, for blind spots",
        flag="--evidence-out",
        default=None,
    )


def run(settings: Settings, inputs: Inputs, outputs: Outputs) -> TransitionModel:
    """Sum the dataset's transition counts into Model 2 and write the requested outputs.

    The evidence bootstrap is seeded from ``step_seed(seed, case, "model2/evidence")``.
    """
    from swarmkit.atomic import atomic_path
    from swarmkit.cases import get_case
    from swarmkit.data import read_dataset
    from swarmkit.data.samples import count_arrays
    from swarmkit.errors import SwarmkitError
    from swarmkit.model2.estimator import TransitionModel, convergence

    ds = read_dataset(inputs.dataset)
    case = get_case(ds.case)
    counts = count_arrays(ds.transitions, case.n_states, case.n_actions, run_ids=ds.run_ids)
    if counts.shape[0] == 0 or counts.sum() == 0:
        raise SwarmkitError(f"dataset {inputs.dataset} has no transitions to build Model 2 from")
    model = TransitionModel(case=case.name).fit(counts)
    table = convergence(counts).to_frame() if outputs.convergence is not None else None
    evidence = None
    if outputs.evidence is not None:
        from swarmkit.optimize.blindspots import action_evidence
        from swarmkit.seeding import step_seed

        evidence = action_evidence(
            counts, seed=step_seed(settings.seed, case.name, "model2/evidence"), case=case.name
        )
    model.save(outputs.model)
    if evidence is not None and outputs.evidence is not None:
        evidence.save(outputs.evidence)
    if table is not None and outputs.convergence is not None:
        with atomic_path(outputs.convergence) as tmp:
            if str(outputs.convergence).endswith(".csv"):
                table.to_csv(tmp, index=False)
            else:
                table.to_parquet(tmp, index=False)
    return model


def _report(model: TransitionModel, c: Call) -> str:
    info = model.unobserved
    return (
        f"model2: case {model.case}, {model.n_runs_} runs, {int(model.counts_actions_.sum())} action and "
        f"{int(model.counts_env_.sum())} environment transitions; "
        + (f"no information on state(s) {', '.join(map(str, info))}" if info else "every state observed")
    )


#: ``swarmkit model2`` (swarmkit.cli_steps).
CLI = StepCommand(run, Settings, Inputs, Outputs, report=_report)
