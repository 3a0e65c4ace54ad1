"""Animations of one simulated run: ``swarmkit animate`` (GIF, MP4 with ffmpeg, or a PNG still).

Why: a policy is only "transparent" if people can watch what it makes the swarm do. One run is simulated
with the batched engine (:class:`swarmkit.sim.engine.Batch`, advanced in chunks of 10 steps = 0.5 s of
simulated time per frame, the log period of the datasets), its scene is read after every chunk with
:meth:`Batch.snapshot`, and the frames are drawn with matplotlib and written by its ``PillowWriter``
(``FFMpegWriter`` for MP4):
walls, robots as discs with a heading tick coloured by their local state (a discrete colour map, with a
legend of the state labels that occur), food and the nest for foraging, and the time and F_g(t) on screen.

Simulation (:func:`simulate_frames`) and drawing (:func:`render`) are separate, so that the drawing can be
tested on synthetic frames and a caller can render frames it simulated itself.
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from swarmkit import seeding
from swarmkit.cases import get_case
from swarmkit.cases.base import CaseStudy
from swarmkit.errors import SwarmkitError
from swarmkit.sim.arenas import Arena, make_arena

#: Engine steps per animation frame: 10 steps of 0.05 s = 0.5 s, the datasets' log period.
STEPS_PER_FRAME = 10
#: Output formats by file suffix.
FORMATS = {".gif": "GIF (Pillow)", ".mp4": "MP4 (needs ffmpeg)", ".png": "PNG still of one frame"}

#: Robots without a local state yet are black: no colour of the state maps (tab10, tab20, coolwarm) is
#: near black, whereas their greys and coolwarm's light centre would be confused with a neutral grey.
_NO_STATE_COLOUR = (0.0, 0.0, 0.0, 1.0)
_FOOD_COLOUR = "#2e8b57"
_NEST_COLOUR = "#f4c542"


@dataclass(frozen=True)
class Frame:
    """The scene of one run at one moment (what :meth:`Batch.snapshot` reports, plus F_g).

    ``state`` is -1 for a robot without a local state yet (before its first decision; for foraging, before
    its first visit to the nest). ``food`` (``(n_food, 2)``) and ``holds_food`` are only set for foraging.
    """

    time: float
    x: np.ndarray
    y: np.ndarray
    heading: np.ndarray
    state: np.ndarray
    fitness: float
    food: np.ndarray | None = None
    holds_food: np.ndarray | None = None

    @classmethod
    def from_snapshot(cls, snap: Mapping[str, Any], fitness: float) -> Frame:
        """A frame from a :meth:`Batch.snapshot` dictionary and the run's F_g at that moment."""
        food = snap.get("food")
        holds = snap.get("holds_food")
        return cls(
            time=float(snap["time"]),
            x=np.asarray(snap["x"], dtype=np.float64).copy(),
            y=np.asarray(snap["y"], dtype=np.float64).copy(),
            heading=np.asarray(snap["heading"], dtype=np.float64).copy(),
            state=np.asarray(snap["state"], dtype=np.int64).copy(),
            fitness=float(fitness),
            food=None if food is None else np.asarray(food, dtype=np.float64).reshape(-1, 2).copy(),
            holds_food=None if holds is None else np.asarray(holds, dtype=bool).copy(),
        )


@dataclass(frozen=True)
class Scene:
    """Everything :func:`render` draws: the case (labels, fitness kind), the arena, the frames, a title."""

    case: CaseStudy
    arena: Arena
    frames: Sequence[Frame]
    title: str = ""


# --------------------------------------------------------------------------------------------- simulation


def simulate_frames(
    case: CaseStudy,
    policy: np.ndarray,
    arena: Arena,
    n_robots: int,
    duration: float,
    seed: np.random.SeedSequence,
    *,
    steps_per_frame: int = STEPS_PER_FRAME,
) -> list[Frame]:
    """Simulate one run and return its frames: t = 0, then one every ``steps_per_frame`` steps to the end.

    The run is exactly the engine's run for this (case, policy, arena, swarm size, seed): chunked
    advancing does not change a run's result (engine contract), so the last frame's F_g is the F_g(T)
    a dataset run with the same inputs records.
    """
    from swarmkit.sim.engine import Batch, RunSpec

    if isinstance(steps_per_frame, bool) or not isinstance(steps_per_frame, int) or steps_per_frame < 1:
        raise SwarmkitError(f"steps_per_frame={steps_per_frame!r}: expected a whole number >= 1")
    batch = Batch(case, [RunSpec(int(n_robots), policy, arena, seed)], duration, log=False)
    frames = [Frame.from_snapshot(batch.snapshot(0), batch.fitness()[0])]
    while not batch.done:
        batch.advance(steps_per_frame)
        frames.append(Frame.from_snapshot(batch.snapshot(0), batch.fitness()[0]))
    return frames


# ------------------------------------------------------------------------------------------------ drawing


def state_colours(case: CaseStudy) -> np.ndarray:
    """RGBA colour per local state, ``(n_states, 4)``: a discrete map that depends only on the case.

    Up to 10 states: ``tab10``; up to 20: ``tab20`` (distinct hues for unordered states such as the B
    cases' sector masks); more (case C's 30 ordered food-change bins): evenly spaced on the diverging
    ``coolwarm`` map, so that losses are blue, gains red, and neighbouring bins look alike.
    """
    from matplotlib import colormaps

    n = case.n_states
    if n <= 10:
        return np.asarray([colormaps["tab10"](s) for s in range(n)])
    if n <= 20:
        return np.asarray([colormaps["tab20"](s) for s in range(n)])
    return np.asarray(colormaps["coolwarm"](np.linspace(0.0, 1.0, n)))


def _fitness_text(case: CaseStudy, value: float) -> str:
    name = case.fitness.name if case.fitness is not None else ""
    if name == "food":
        return f"$F_g$ = {value:+.2f} (food at nest − f(0))"
    if name == "clusters":
        return f"$F_g$ = {value:.2f} (robots / clusters)"
    return f"$F_g$ = {value:.3g} ({case.fitness.label if case.fitness is not None else 'F_g'})"


class _Painter:
    """The artists of one animation, created once and updated per frame (fast, and nothing flickers)."""

    def __init__(self, fig: Any, scene: Scene) -> None:
        from matplotlib.collections import EllipseCollection, LineCollection
        from matplotlib.lines import Line2D
        from matplotlib.patches import Circle

        self.scene = scene
        case, arena, frames = scene.case, scene.arena, scene.frames
        self.colours = state_colours(case)
        self.oriented = case.agent == "oriented"
        xmin, xmax, ymin, ymax = arena.bounds
        extent = max(xmax - xmin, ymax - ymin)
        self.radius = min(0.4, extent / 60.0)  # robots are points in the model; discs make them visible
        self.tick = 2.4 * self.radius

        ax = fig.add_axes((0.08, 0.08, 0.62, 0.80))
        self.ax = ax
        margin = 0.03 * extent
        ax.set_xlim(xmin - margin, xmax + margin)
        ax.set_ylim(ymin - margin, ymax + margin)
        ax.set_aspect("equal", adjustable="box")
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        ax.tick_params(labelsize=8)
        walls = LineCollection(arena.walls.reshape(-1, 2, 2), colors="#222222", linewidths=2.0, zorder=1)
        ax.add_collection(walls)
        self._static: list[Any] = [walls]

        extra_handles: list[Any] = []
        self.food = None
        self.carried = None
        if "nest_radius" in case.params:  # the forage controller's nest (its food comes with the snapshot)
            radius = float(case.params.get("nest_radius", 3.6))
            nest = Circle((0.0, 0.0), radius, fc=_NEST_COLOUR, ec="#b8860b", alpha=0.45, lw=1.2, zorder=2)
            ax.add_patch(nest)
            self._static.append(nest)
            self.food = ax.scatter([], [], s=14, marker="s", c=_FOOD_COLOUR, lw=0, zorder=3)
            # A carried item is drawn on its robot: a food square with a white rim, above the disc.
            self.carried = ax.scatter(
                [], [], s=16, marker="s", c=_FOOD_COLOUR, edgecolors="white", lw=0.6, zorder=6
            )
            extra_handles += [
                Line2D(
                    [], [], ls="", marker="o", ms=11, mfc=_NEST_COLOUR, mec="#b8860b", alpha=0.6, label="nest"
                ),
                Line2D([], [], ls="", marker="s", ms=5, mfc=_FOOD_COLOUR, mec="none", label="food item"),
                Line2D(
                    [],
                    [],
                    ls="",
                    marker="s",
                    ms=5,
                    mfc=_FOOD_COLOUR,
                    mec="white",
                    label="food carried by a robot",
                ),
            ]

        n0 = len(frames[0].x) if frames else 0
        self.robots = EllipseCollection(
            np.full(n0, 2 * self.radius),
            np.full(n0, 2 * self.radius),
            np.zeros(n0),
            units="xy",
            offsets=np.zeros((n0, 2)),
            offset_transform=ax.transData,
            edgecolors="black",
            linewidths=0.5,
            zorder=4,
        )
        ax.add_collection(self.robots)
        self.ticks = LineCollection([], colors="black", linewidths=1.1, zorder=5)
        ax.add_collection(self.ticks)

        handles: list[Any] = []
        present = sorted({int(s) for f in frames for s in np.unique(f.state)})
        for s in present:
            if s < 0:
                continue
            handles.append(
                Line2D([], [], ls="", marker="o", ms=7, mfc=self.colours[s], mec="black", mew=0.5,
                       label=f"{s}: {case.state_labels[s]}")
            )  # fmt: skip
        if -1 in present:
            handles.append(
                Line2D([], [], ls="", marker="o", ms=7, mfc=_NO_STATE_COLOUR, mec="black", mew=0.5,
                       label="no state yet")
            )  # fmt: skip
        handles += extra_handles
        n_rows = max(1, len(handles))
        legend = fig.legend(
            handles=handles,
            loc="upper left",
            bbox_to_anchor=(0.72, 0.88),
            title="robot colour = local state",
            fontsize=7 if n_rows > 18 else 8,
            title_fontsize=8,
            ncols=2 if n_rows > 24 else 1,
            frameon=False,
            alignment="left",
        )
        self._static.append(legend)
        if scene.title:
            self._static.append(fig.suptitle(scene.title, fontsize=10, x=0.02, y=0.975, ha="left"))
        self.clock = ax.text(0.0, 1.015, "", transform=ax.transAxes, fontsize=10, family="monospace")
        self._dynamic = [self.robots, self.ticks, self.clock] + [
            a for a in (self.food, self.carried) if a is not None
        ]
        self.fig = fig

    def freeze_background(self, dpi: float) -> None:
        """Draw everything that never changes once, at ``dpi``, and show it as a fixed image from then on.

        Text layout (tick labels, legend, title) dominates the cost of a frame and never changes; after
        this, a frame draws only the robots, ticks, food and clock over the image. The result is the same
        picture at this dpi (checked by the tests), so only call it for output at this dpi.
        """
        for a in self._dynamic:
            a.set_visible(False)
        self.fig.set_dpi(dpi)
        self.fig.canvas.draw()
        background = np.array(self.fig.canvas.buffer_rgba())
        for a in self._static:
            a.set_visible(False)
        self.ax.set_axis_off()  # spines, ticks, labels and the axes' white patch are in the image
        self.fig.figimage(background, xo=0, yo=0, origin="upper", zorder=-1)
        for a in self._dynamic:
            a.set_visible(True)

    def draw(self, i: int) -> list[Any]:
        f = self.scene.frames[i]
        n = len(f.x)
        xy = np.column_stack([f.x, f.y])
        colours = np.where(
            (f.state >= 0)[:, None], self.colours[np.clip(f.state, 0, None)], np.asarray(_NO_STATE_COLOUR)
        )
        self.robots.set_offsets(xy)
        self.robots.set_facecolor(colours)
        direction = self._direction(i)
        if direction is None:
            self.ticks.set_segments([])
        else:
            ends = xy + self.tick * np.column_stack([np.cos(direction), np.sin(direction)])
            self.ticks.set_segments(np.stack([xy, ends], axis=1) if n else [])
        extra: list[Any] = []
        if self.food is not None and self.carried is not None:
            self.food.set_offsets(f.food if f.food is not None and len(f.food) else np.zeros((0, 2)))
            held = f.holds_food if f.holds_food is not None else np.zeros(n, dtype=bool)
            self.carried.set_offsets(xy[held] if held.any() else np.zeros((0, 2)))
            extra = [self.food, self.carried]
        self.clock.set_text(f"t = {f.time:6.1f} s    {_fitness_text(self.scene.case, f.fitness)}")
        return [self.robots, self.ticks, self.clock, *extra]

    def _direction(self, i: int) -> np.ndarray | None:
        """Heading of oriented robots; for particles (whose heading plays no role) the direction of their
        motion since the previous frame, or nothing at the first frame."""
        f = self.scene.frames[i]
        if self.oriented:
            return f.heading
        if i == 0:
            return None
        prev = self.scene.frames[i - 1]
        dx, dy = f.x - prev.x, f.y - prev.y
        angle = np.arctan2(dy, dx)
        still = np.hypot(dx, dy) < 1e-3
        return np.where(still, np.nan, angle)  # NaN ends draw no tick


def _gif_writer_class() -> type:
    from matplotlib.animation import PillowWriter
    from PIL import Image

    class GifWriter(PillowWriter):
        """Matplotlib's PillowWriter, with each frame reduced to a palette as it is grabbed (fast octree,
        no dithering): frames have few flat colours, and Pillow's default median-cut quantiser at save time
        cost more than drawing them."""

        def grab_frame(self, **savefig_kwargs: Any) -> None:
            super().grab_frame(**savefig_kwargs)
            frames = getattr(self, "_frames", None)
            if frames and frames[-1].mode == "RGB":
                frames[-1] = frames[-1].quantize(
                    colors=256, method=Image.Quantize.FASTOCTREE, dither=Image.Dither.NONE
                )

    return GifWriter


def _GifWriter(fps: float) -> Any:  # noqa: N802 - reads like the writer class it makes
    return _gif_writer_class()(fps=fps)


def _figure(scene: Scene) -> tuple[Any, _Painter]:
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(9.6, 6.8))
    FigureCanvasAgg(fig)
    return fig, _Painter(fig, scene)


def _check_output(out: Path) -> str:
    suffix = out.suffix.lower()
    if suffix not in FORMATS:
        raise SwarmkitError(
            f"output {str(out)!r}: unknown format {out.suffix or '(no suffix)'!r}; expected "
            + ", ".join(f"{k} ({v})" for k, v in FORMATS.items())
        )
    if suffix == ".mp4":
        from matplotlib import animation

        if not animation.writers.is_available("ffmpeg"):
            raise SwarmkitError(
                f"output {str(out)!r}: writing .mp4 needs ffmpeg, which is not installed (matplotlib found "
                "no ffmpeg executable); install ffmpeg or use a .gif output"
            )
    return suffix


def render(
    scene: Scene, out: str | os.PathLike[str], *, fps: float = 10.0, dpi: int = 90, still_index: int = -1
) -> Path:
    """Draw ``scene`` into ``out`` (.gif, .mp4 or .png), atomically; returns the path written.

    GIF and MP4 hold every frame at ``fps`` frames per second (10 fps = 5 × real time, since a frame is
    0.5 s); a PNG is the single frame ``still_index`` (default: the last).
    """
    from matplotlib import animation

    from swarmkit.atomic import atomic_path

    target = Path(out)
    suffix = _check_output(target)
    if not scene.frames:
        raise SwarmkitError("nothing to animate: the scene has no frames")
    if not (math.isfinite(fps) and fps > 0):
        raise SwarmkitError(f"fps={fps!r}: expected a positive number of frames per second")
    if isinstance(dpi, bool) or not isinstance(dpi, int | np.integer) or not 10 <= dpi <= 1000:
        raise SwarmkitError(f"dpi={dpi!r}: expected a whole number of dots per inch in 10..1000")
    fig, painter = _figure(scene)
    with atomic_path(target) as tmp:
        # The writers pick the file format from the suffix, which atomic_path's temporary name lacks: write
        # beside it with the right suffix, then move onto it (both moves stay in one folder: atomic).
        work = tmp.with_name(tmp.name + suffix)
        try:
            if suffix == ".png":
                try:
                    index = range(len(scene.frames))[still_index]
                except IndexError:
                    raise SwarmkitError(
                        f"frame {still_index} does not exist; the run has {len(scene.frames)} frames"
                    ) from None
                painter.draw(index)
                fig.savefig(work, dpi=dpi)
            else:
                painter.freeze_background(dpi)
                writer = (
                    _GifWriter(fps=fps)
                    if suffix == ".gif"
                    else animation.FFMpegWriter(fps=fps, codec="libx264", extra_args=["-pix_fmt", "yuv420p"])
                )
                # The writer's own frame loop, as FuncAnimation.save runs it, minus its extra redraw per
                # frame (save() redraws the canvas after each update and then again to grab it): half the
                # time, the same frames.
                with writer.saving(fig, str(work), dpi):
                    for i in range(len(scene.frames)):
                        painter.draw(i)
                        writer.grab_frame()
            os.replace(work, tmp)
        finally:
            work.unlink(missing_ok=True)
    return target


# -------------------------------------------------------------------------------------------- entry point


@dataclass(frozen=True)
class AnimationInfo:
    """What :func:`animate_run` wrote: the file, the frames drawn, the final F_g and the run's inputs."""

    path: Path
    n_frames: int
    final_fitness: float
    policy: np.ndarray
    arena: Arena


def _resolve_policy(
    case: CaseStudy, policy: Any, streams: Mapping[str, np.random.SeedSequence]
) -> tuple[np.ndarray, str]:
    from swarmkit.policy import Policy, read_policy, validate_policy

    if isinstance(policy, str) and policy == "random":
        return case.random_policy(seeding.rng(streams["policy"])), "random policy"
    if isinstance(policy, Policy):
        return validate_policy(policy.matrix, case), "given policy"
    if isinstance(policy, np.ndarray):
        return validate_policy(policy, case), "given policy"
    path = Path(policy)
    return read_policy(path, case).matrix, f"policy {path.name}"


def animate_run(
    case: CaseStudy | str,
    *,
    out: str | os.PathLike[str],
    policy: Any = "random",
    seed: int = 0,
    arena: str = "square20",
    robots: int = 20,
    duration: float = 60.0,
    dataset: str = "animate",
    run: int = 0,
    fps: float = 10.0,
    dpi: int = 90,
    still_time: float | None = None,
) -> AnimationInfo:
    """Simulate one run and write its animation (``.gif``, ``.mp4``) or a still (``.png``) to ``out``.

    The run's randomness is ``run_seed(seed, case, dataset, run)`` (:mod:`swarmkit.seeding`): its
    ``policy`` stream draws the policy when ``policy="random"`` (:meth:`CaseStudy.random_policy`), its
    ``arena`` stream a random arena, and the engine uses ``spawn`` and ``engine``; so the same arguments give
    the same animation. ``policy`` is ``"random"``, a policy file (:func:`swarmkit.policy.read_policy`), a
    :class:`~swarmkit.policy.Policy` or a matrix. For a ``.png``, ``still_time`` picks the moment drawn
    (the frame nearest to it; default: the end).
    """
    study = get_case(case) if isinstance(case, str) else case
    target = Path(out)
    _check_output(target)  # before a possibly long simulation
    if isinstance(robots, bool) or not isinstance(robots, int | np.integer) or robots < 1:
        raise SwarmkitError(f"robots={robots!r}: expected a whole number of robots >= 1")
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or seed < 0:
        raise SwarmkitError(f"seed={seed!r}: expected a whole number >= 0")
    if isinstance(run, bool) or not isinstance(run, int | np.integer) or run < 0:
        raise SwarmkitError(f"run={run!r}: expected a run index >= 0")
    seq = seeding.run_seed(int(seed), study.name, dataset, int(run))
    streams = seeding.run_streams(seq)
    matrix, policy_text = _resolve_policy(study, policy, streams)
    world = make_arena(arena, seeding.rng(streams["arena"]))
    frames = simulate_frames(study, matrix, world, int(robots), duration, seq)
    arena_text = world.name if world.name in ("square20", "square10", "random") else Path(world.name).name
    title = (
        f"Case {study.name}: {study.title}  ·  {robots} robots  ·  arena {arena_text}  ·  {policy_text}"
        f"  ·  seed {seed}"
    )
    still = -1
    if still_time is not None:
        times = np.array([f.time for f in frames])
        still = int(np.argmin(np.abs(times - float(still_time))))
    path = render(Scene(study, world, frames, title), target, fps=fps, dpi=dpi, still_index=still)
    return AnimationInfo(path, len(frames), frames[-1].fitness, matrix, world)


__all__ = ["FORMATS", "STEPS_PER_FRAME", "AnimationInfo", "Frame", "Scene", "animate_run", "render",
           "simulate_frames", "state_colours"]  # fmt: skip
