"""The ``animate`` step: one simulated run as a GIF (MP4 with ffmpeg) or a PNG still, for people to watch a
controller (not a paper figure). The frames are simulated and drawn by :mod:`swarmkit.evaluate.animate`."""

from __future__ import annotations

import os
from dataclasses import dataclass
from typing import TYPE_CHECKING

from swarmkit.cli_steps import CASE_OPTION, Arg, StepCommand
from swarmkit.settings import setting

if TYPE_CHECKING:
    from swarmkit.cases import CaseStudy
    from swarmkit.evaluate.animate import AnimationInfo

Path_ = str | os.PathLike[str]


@dataclass(frozen=True)
class Settings:
    policy: str = setting("random", "a policy file, or 'random' (drawn from the run's seed)")
    seed: int = setting(0, "root seed of the run")
    arena: str = setting("square20", "square20 | square10 | random | wall file")
    robots: int = setting(20, "swarm size")
    duration: float = setting(60.0, "simulated time T [s]")
    fps: float = setting(10.0, "frames per second; a frame is 0.5 s (10 = 5x real time)")
    dpi: int = setting(90, "resolution (90: 864 x 612 pixels)")
    still_time: float | None = setting(
        None, "for a .png: the moment to draw [s] (None: the end)", flag="--time"
    )
    dataset: str = setting("animate", "dataset name in the run's seed")
    run_index: int = setting(0, "run index in the run's seed", flag="--run")


def run(settings: Settings, case: CaseStudy, out: Path_) -> AnimationInfo:
    """Simulate the run and write ``out`` (.gif, .mp4 or .png)."""
    from swarmkit.evaluate.animate import animate_run
    from swarmkit.sim.case import require_simulable

    require_simulable(case, "animate")
    s = settings
    return animate_run(
        case,
        out=out,
        policy=s.policy,
        seed=s.seed,
        arena=s.arena,
        robots=s.robots,
        duration=s.duration,
        dataset=s.dataset,
        run=s.run_index,
        fps=s.fps,
        dpi=s.dpi,
        still_time=s.still_time,
    )


#: ``swarmkit animate`` (swarmkit.cli_steps).
CLI = StepCommand(
    run,
    Settings,
    extra=(CASE_OPTION, Arg(("--out",), "output file: .gif, .mp4 (needs ffmpeg) or .png", required=True)),
    call=lambda step, c: step(c.settings, c.extra["case"], c.extra["out"]),
    report=lambda info, c: (
        f"wrote {info.path} ({info.n_frames} frames, final F_g = {info.final_fitness:.3f})"
    ),
)
