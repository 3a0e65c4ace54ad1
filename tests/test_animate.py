"""Tests of swarmkit.evaluate.animate and the ``swarmkit animate`` command (short runs, low resolution)."""

from __future__ import annotations

import io
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from swarmkit import seeding
from swarmkit.cases import get_case
from swarmkit.cli import main
from swarmkit.errors import SwarmkitError
from swarmkit.evaluate.animate import (
    Frame,
    Scene,
    _figure,
    animate_run,
    render,
    simulate_frames,
    state_colours,
)
from swarmkit.policy import Policy, write_policy
from swarmkit.sim.arenas import SQUARE10, SQUARE20

DPI = 40  # 384 x 272 pixels: enough to read colours, fast to draw


def _frames(case_name: str, n_frames: int = 3, n_robots: int = 6) -> list[Frame]:
    """Synthetic frames: robots on a line, state k for robot k (and -1 for the last), moving right."""
    case = get_case(case_name)
    frames = []
    for i in range(n_frames):
        x = np.linspace(-8.0, 8.0, n_robots) + 0.5 * i
        y = np.full(n_robots, 2.0)
        state = np.arange(n_robots) % case.n_states
        state[-1] = -1
        food = np.array([[5.0, -5.0], [-5.0, -5.0]]) if case.fitness.name == "food" else None
        holds = (np.arange(n_robots) == 0) if case.fitness.name == "food" else None
        frames.append(Frame(0.5 * i, x, y, np.zeros(n_robots), state, 1.0 + i, food, holds))
    return frames


def _grab(fig: object, dpi: int) -> np.ndarray:
    buf = io.BytesIO()
    fig.savefig(buf, format="rgba", dpi=dpi)  # type: ignore[attr-defined]
    w, h = (round(v * dpi) for v in fig.get_size_inches())  # type: ignore[attr-defined]
    return np.frombuffer(buf.getvalue(), np.uint8).reshape(h, w, 4)


# --- drawing on synthetic frames ---------------------------------------------------------------------


@pytest.mark.parametrize("case_name", ["A", "B1", "C"])
def test_render_gif_has_one_image_per_frame(tmp_path: Path, case_name: str) -> None:
    scene = Scene(get_case(case_name), SQUARE10, _frames(case_name), "synthetic")
    out = render(scene, tmp_path / "run.gif", fps=4, dpi=DPI)
    with Image.open(out) as im:
        assert im.format == "GIF"
        assert im.n_frames == 3
        assert im.size == (round(9.6 * DPI), round(6.8 * DPI))
        assert im.info["duration"] == 250
    assert [p.name for p in tmp_path.iterdir()] == ["run.gif"]  # no temporary file left behind


def test_robot_discs_carry_their_state_colour(tmp_path: Path) -> None:
    case = get_case("B1")
    frames = _frames("B1", n_frames=1)
    fig, painter = _figure(Scene(case, SQUARE10, frames))
    painter.draw(0)
    img = _grab(fig, 100)
    h = img.shape[0]
    colours = state_colours(case)
    f = frames[0]
    for x, y, s in zip(f.x, f.y, f.state, strict=True):
        px, py = painter.ax.transData.transform((x, y))
        # A pixel inside the disc, below its centre (the heading tick points along +x).
        rgb = img[int(round(h - py)) + 2, int(round(px)), :3] / 255.0
        want = np.array([0.0, 0.0, 0.0]) if s < 0 else colours[s, :3]
        assert np.allclose(rgb, want, atol=0.05), (s, rgb, want)


def test_legend_lists_exactly_the_states_that_occur() -> None:
    case = get_case("A")
    frames = _frames("A", n_frames=2, n_robots=4)  # states 0, 1, 2 and "no state"
    fig, _ = _figure(Scene(case, SQUARE10, frames))
    labels = [t.get_text() for t in fig.legends[0].get_texts()]
    assert labels == [f"{s}: {case.state_labels[s]}" for s in range(3)] + ["no state yet"]
    c_labels = [
        t.get_text() for t in _figure(Scene(get_case("C"), SQUARE10, _frames("C")))[0].legends[0].texts
    ]
    assert {"nest", "food item", "food carried by a robot"} <= set(c_labels)


def test_clock_shows_time_and_fitness() -> None:
    fig, painter = _figure(Scene(get_case("C"), SQUARE10, _frames("C")))
    painter.draw(2)
    assert painter.clock.get_text().startswith("t =    1.0 s")
    assert "+3.00" in painter.clock.get_text()
    _, painter_a = _figure(Scene(get_case("A"), SQUARE10, _frames("A")))
    painter_a.draw(1)
    assert "2.00 (robots / clusters)" in painter_a.clock.get_text()


def test_frozen_background_draws_the_same_picture() -> None:
    scene = Scene(get_case("C"), SQUARE20, _frames("C"), "a title")
    full_fig, full = _figure(scene)
    full.draw(2)
    fast_fig, fast = _figure(scene)
    fast.freeze_background(DPI)
    fast.draw(2)
    assert np.array_equal(_grab(full_fig, DPI), _grab(fast_fig, DPI))


def test_png_still_of_a_chosen_frame(tmp_path: Path) -> None:
    scene = Scene(get_case("A"), SQUARE10, _frames("A"))
    first = render(scene, tmp_path / "first.png", dpi=DPI, still_index=0)
    last = render(scene, tmp_path / "last.png", dpi=DPI)
    with Image.open(first) as a, Image.open(last) as b:
        assert a.format == "PNG" and a.size == (round(9.6 * DPI), round(6.8 * DPI))
        assert not np.array_equal(np.asarray(a), np.asarray(b))  # robots moved, clock changed
    with pytest.raises(SwarmkitError, match="frame 7 does not exist"):
        render(scene, tmp_path / "x.png", dpi=DPI, still_index=7)
    assert not (tmp_path / "x.png").exists()


def test_failed_render_leaves_no_file(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    from swarmkit.evaluate import animate

    calls = {"n": 0}
    real = animate._Painter.draw

    def flaky(self: animate._Painter, i: int) -> list[object]:
        calls["n"] += 1
        if calls["n"] == 2:
            raise RuntimeError("boom")
        return real(self, i)

    monkeypatch.setattr(animate._Painter, "draw", flaky)
    target = tmp_path / "run.gif"
    target.write_bytes(b"old")
    with pytest.raises(RuntimeError, match="boom"):
        render(Scene(get_case("A"), SQUARE10, _frames("A")), target, dpi=DPI)
    assert target.read_bytes() == b"old"  # the old file is untouched
    assert [p.name for p in tmp_path.iterdir()] == ["run.gif"]


@pytest.mark.parametrize(
    ("name", "match"),
    [("run.avi", "unknown format '.avi'"), ("run", r"unknown format '\(no suffix\)'")],
)
def test_unknown_output_format(tmp_path: Path, name: str, match: str) -> None:
    with pytest.raises(SwarmkitError, match=match):
        render(Scene(get_case("A"), SQUARE10, _frames("A")), tmp_path / name)


def test_mp4_needs_ffmpeg(tmp_path: Path) -> None:
    from matplotlib import animation

    scene = Scene(get_case("A"), SQUARE10, _frames("A"))
    if animation.writers.is_available("ffmpeg"):
        out = render(scene, tmp_path / "run.mp4", dpi=DPI)
        assert out.stat().st_size > 0
    else:
        with pytest.raises(SwarmkitError, match=r"needs ffmpeg.*use a \.gif output"):
            render(scene, tmp_path / "run.mp4", dpi=DPI)


# --- simulating ----------------------------------------------------------------------------------------


def test_frames_follow_the_engine_run_in_half_second_steps() -> None:
    from swarmkit.sim.engine import RunSpec, simulate

    case = get_case("B1")
    policy = case.random_policy(np.random.default_rng(1))
    seq = seeding.run_seed(5, "B1", "animate", 0)
    frames = simulate_frames(case, policy, SQUARE20, 8, 3.0, seq)
    assert [f.time for f in frames] == [0.5 * k for k in range(7)]
    assert all(f.x.shape == (8,) for f in frames)
    # Chunked advancing gives the same run as one call to the end.
    ref = simulate(case, [RunSpec(8, policy, SQUARE20, seeding.run_seed(5, "B1", "animate", 0))], 3.0)
    assert frames[-1].fitness == ref.fitness[0]
    np.testing.assert_allclose(frames[-1].x, ref.log_x[0, -1], rtol=0, atol=1e-5)  # log is float32
    np.testing.assert_array_equal(frames[-1].state, ref.log_state[0, -1])


def test_animate_run_is_deterministic_and_draws_random_policy_from_its_stream(tmp_path: Path) -> None:
    a = animate_run("C", out=tmp_path / "a.gif", seed=3, robots=5, duration=1.5, dpi=DPI)
    b = animate_run("C", out=tmp_path / "b.gif", seed=3, robots=5, duration=1.5, dpi=DPI)
    assert a.n_frames == 4
    assert a.final_fitness == b.final_fitness
    assert (tmp_path / "a.gif").read_bytes() == (tmp_path / "b.gif").read_bytes()
    streams = seeding.run_streams(seeding.run_seed(3, "C", "animate", 0))
    np.testing.assert_array_equal(a.policy, get_case("C").random_policy(seeding.rng(streams["policy"])))
    c = animate_run("C", out=tmp_path / "c.gif", seed=4, robots=5, duration=1.5, dpi=DPI)
    assert not np.array_equal(c.policy, a.policy)


def test_animate_run_reads_a_policy_file_and_a_random_arena(tmp_path: Path) -> None:
    case = get_case("A")
    matrix = np.linspace(0.1, 0.9, 8).reshape(8, 1)
    write_policy(tmp_path / "p.yaml", Policy("A", matrix))
    info = animate_run(
        "A", out=tmp_path / "r.png", policy=str(tmp_path / "p.yaml"), arena="random", robots=6, duration=1.0,
        dpi=DPI, still_time=0.4,
    )  # fmt: skip
    np.testing.assert_array_equal(info.policy, matrix)
    assert info.arena.name == "random" and info.n_frames == 3
    with pytest.raises(SwarmkitError, match="expected a policy for case B1"):
        animate_run("B1", out=tmp_path / "x.gif", policy=str(tmp_path / "p.yaml"), duration=1.0)
    assert case.n_states == 8


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"robots": 0}, "robots=0"),
        ({"seed": -1}, "seed=-1"),
        ({"arena": "squre20"}, "unknown arena 'squre20'"),
        ({"duration": -1.0}, "duration"),
        ({"dpi": 0}, "dpi=0"),
    ],
)
def test_animate_run_rejects_bad_arguments(tmp_path: Path, kwargs: dict[str, object], match: str) -> None:
    with pytest.raises(SwarmkitError, match=match):
        animate_run("A", out=tmp_path / "x.gif", **{"duration": 1.0, **kwargs})  # type: ignore[arg-type]
    assert not (tmp_path / "x.gif").exists()


# --- the command --------------------------------------------------------------------------------------


def test_cli_animate(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "run.gif"
    argv = ["animate", "--case", "B2", "--seed", "3", "--robots", "4", "--duration", "1", "--out", str(out),
            "--dpi", str(DPI), "--param", "decision_period=41"]  # fmt: skip
    assert main(argv) == 0
    assert "wrote" in capsys.readouterr().out and out.exists()
    with Image.open(out) as im:
        assert im.n_frames == 3
    assert main(["animate", "--case", "A", "--arena", "nowhere", "--out", str(tmp_path / "y.gif")]) == 2
    err = capsys.readouterr().err
    assert err.startswith("swarmkit animate: error: unknown arena 'nowhere'") and err.count("\n") == 1
