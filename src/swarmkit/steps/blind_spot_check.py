"""The ``check-blind-spots`` step: keep the blind-spot pins only where fresh runs say they pay
(docs/optimisation.md § 2, "What compounds").

Why simulation. A blind spot (:mod:`swarmkit.optimize.blindspots`) is a state where Model 2 sees almost no
one-step effect of the action. The one-step model cannot tell *why* the effect is small, and the answer
decides the policy: in B1's and B2's state 0 (no neighbour) letting the optimiser choose makes lone robots
circle on the spot and the PR-based policy loses a quarter to a half of its score (B2: 1.93 pinned, 1.46
not), while in the dispersion task's desired state and the phototaxis task's "dim, lamp ahead" pinning
costs the task its score (Disp 0.85 against 0.99, Photo 0.67 against 1.00). No statistic of the model
separated them (measured in docs/optimisation.md § 2: the share of the optimised F_pr that the choice is
worth is 36 % for B2's state 0 and 34 % for Disp's, 4 % for B1's and 10 % for Photo's). What compounds over
many steps is what a run shows, so the step asks the runs: the policy with the one-step blind spots pinned
and the same optimisation with nothing pinned are simulated on the same ``runs`` fresh starts (paired:
run ``j`` of both has the seed ``run_seed(root, case, "benchmark/blind-spot check", j)``, a stream no
benchmark uses), and the pins are dropped only when the unpinned policy's final F_g is higher by a paired
t of at least ``t_min``. The pin is the default because it is the safe choice: the training policy is the
one the data were collected with.

The policy is still optimised on the model alone; the runs only choose between two optima. Where the one-
step test finds no blind spot (every one-action case: A, C) nothing is simulated.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from swarmkit.cli_steps import Call, CostCall, StepCommand, Work, arg, case_arg, steps_of
from swarmkit.settings import same_as, setting
from swarmkit.steps.benchmark import Settings as BenchmarkSettings

if TYPE_CHECKING:
    from swarmkit.cases import CaseStudy
    from swarmkit.policy import Policy

Path_ = str | os.PathLike[str]

#: The benchmark series whose run seeds the check uses (both policies: the same starts).
CHECK_SERIES = "blind-spot check"


@dataclass(frozen=True)
class Settings:
    runs: int = setting(
        30,
        "fresh runs of each policy, the same starts for both (0: keep the one-step blind spots unchecked)",
        config="optimize.blind_spots.check_runs",
        minimum=0,
    )
    t_min: float = setting(
        2.0,
        "drop the pins when the policy with nothing pinned scores higher by at least this paired t",
        config="optimize.blind_spots.check_t",
        minimum=0,
    )
    robots: int | None = same_as(BenchmarkSettings, "robots")
    duration: float | None = same_as(BenchmarkSettings, "duration")
    arena: str | None = same_as(BenchmarkSettings, "arena")
    seed: int = setting(0, "root seed (of the check runs' seeds)", config="root_seed", minimum=0)
    progress: bool = setting(True, "a progress bar on stderr")


@dataclass(frozen=True)
class Inputs:
    #: The case study, with its controller-parameter overrides applied (the runs simulate it).
    case: CaseStudy = case_arg()
    pinned: Path_ = arg(
        "the optimised policy with the one-step blind spots pinned ('swarmkit optimize')", flag="--pinned"
    )
    unpinned: Path_ = arg("the same optimisation with nothing pinned", flag="--unpinned")


@dataclass(frozen=True)
class Outputs:
    policy: Path_ = arg(
        "output policy file (YAML): the chosen one, with the check in its metadata", flag="--out"
    )


def _final(case: CaseStudy, policy: Policy, s: Settings, robots: int, duration: float, arena: str) -> Any:
    from swarmkit.evaluate.benchmark import benchmark_policies, final_fitness

    table = benchmark_policies(
        case,
        [policy.matrix],
        runs_per_policy=s.runs,
        n_robots=robots,
        duration=duration,
        root_seed=s.seed,
        series=CHECK_SERIES,
        arena=arena,
        progress=s.progress,
    )
    return final_fitness(table)["fitness"].to_numpy()


def choose(pinned: Any, unpinned: Any, t_min: float) -> tuple[str, float]:
    """``("unpinned" | "pinned", paired t)``: the pins go only when the runs with nothing pinned score higher
    by a paired t of at least ``t_min`` (``pinned[j]`` and ``unpinned[j]``: run ``j``'s final F_g, the same
    start)."""
    from swarmkit.evaluate.stats import paired_t

    t = paired_t(pinned, unpinned).statistic
    return ("unpinned" if t >= t_min else "pinned"), t


def describe(check: dict[str, Any]) -> str:
    """A ``blind_spot_check`` record's outcome in words, for the step's report and the suite's table."""
    if "paired_t" not in check:
        return str(check.get("reason", "not simulated"))
    kept = "kept" if check["chosen"] == "pinned" else "dropped"
    return (
        f"pinned {check['pinned']['mean']:.3f} ± {check['pinned']['std']:.3f}, nothing pinned"
        f" {check['unpinned']['mean']:.3f} ± {check['unpinned']['std']:.3f} (n {check['runs']} each, the same"
        f" starts), paired t {check['paired_t']:.1f}: pins {kept}"
    )


def run(settings: Settings, inputs: Inputs, outputs: Outputs) -> Policy:
    """Read both policies, simulate them if the pins need checking, write the chosen one atomically."""
    import numpy as np

    from swarmkit.errors import SwarmkitError
    from swarmkit.policy import Policy, read_policy, write_policy

    s, case = settings, inputs.case
    if s.runs == 1:
        raise SwarmkitError("check-blind-spots: --runs 1 gives no paired t; use 0 (no check) or at least 2")
    pinned = read_policy(inputs.pinned, case=case.name)
    unpinned = read_policy(inputs.unpinned, case=case.name)
    if unpinned.metadata.get("blind_spots"):
        raise SwarmkitError(
            f"policy file {inputs.unpinned} pins states {unpinned.metadata['blind_spots']}: --unpinned must "
            "be optimised with nothing pinned"
        )
    spots = [int(x) for x in pinned.metadata.get("blind_spots") or []]
    check: dict[str, Any] = {"one_step_blind_spots": spots, "runs": s.runs, "t_min": s.t_min}
    chosen = "pinned"
    if not spots:
        check["reason"] = "no one-step blind spot: nothing to check"
    elif s.runs == 0:
        check["reason"] = "check_runs 0: the one-step blind spots are kept unchecked"
    elif np.array_equal(pinned.matrix, unpinned.matrix):
        check["reason"] = "the optimum with nothing pinned is the same policy"
    else:
        from swarmkit.sim.case import require_simulable

        require_simulable(case, "check-blind-spots")
        robots = s.robots if s.robots is not None else case.benchmark_robots
        duration = s.duration if s.duration is not None else case.duration
        arena = s.arena if s.arena is not None else case.benchmark_arena
        got = {
            name: _final(case, pol, s, robots, duration, arena)
            for name, pol in (("pinned", pinned), ("unpinned", unpinned))
        }
        chosen, t = choose(got["pinned"], got["unpinned"], s.t_min)
        check.update(
            {
                name: {
                    "mean": round(float(v.mean()), 6),
                    "std": round(float(v.std(ddof=1)), 6),
                    "n": int(v.size),
                }
                for name, v in got.items()
            }
        )
        check.update(
            {
                "paired_t": round(t, 4) if math.isfinite(t) else t,
                "robots": robots,
                "duration": duration,
                "arena": arena,
            }
        )
        check["seed"] = s.seed
        check["series"] = CHECK_SERIES
    check["chosen"] = chosen
    if chosen == "pinned":
        policy = Policy(case.name, pinned.matrix, dict(pinned.metadata) | {"blind_spot_check": check})
    else:
        # The one-step test did look (its threshold is the pinned file's); the runs overruled its pins.
        meta = dict(unpinned.metadata) | {
            "blind_spots": [],
            "blind_spot_delta": pinned.metadata.get("blind_spot_delta"),
            "blind_spot_check": check,
        }
        policy = Policy(case.name, unpinned.matrix, meta)
    write_policy(outputs.policy, policy)
    return policy


def _report(policy: Policy, c: Call) -> str:
    check = policy.metadata["blind_spot_check"]
    spots = f", blind spots {check['one_step_blind_spots']}" if "paired_t" in check else ""
    return f"check-blind-spots: case {policy.case}{spots}: {describe(check)}"


def _cost(c: CostCall) -> Work:
    """Robot-steps: at most both policies' runs (none where there is no blind spot: only the files say)."""
    s = c.settings
    robots = s.robots if s.robots is not None else c.case().benchmark_robots
    duration = s.duration if s.duration is not None else c.case().duration
    return Work({"benchmark robot-step": 2 * s.runs * robots * steps_of(duration)}, start="numba")


#: ``swarmkit check-blind-spots`` (swarmkit.cli_steps).
CLI = StepCommand(run, Settings, Inputs, Outputs, report=_report, cost=_cost)
