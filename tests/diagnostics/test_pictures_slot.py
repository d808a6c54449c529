"""pictures on the slot engine (2D): frames drawn in a worker process are the frames drawn in
the run's process, and the run's results do not change; a renderer that dies loses neither
the run nor a frame; palette PNGs; one speed scale for every frame; the run report splits the
wall time (cycle, pictures, output)."""
from __future__ import annotations

import os

import numpy as np
import pytest
from PIL import Image

from granflow.engine.slot_simulation import SlotSimulation
from granflow.experiment import run_experiment
from granflow.viz import background
from granflow.viz.frames import free_fall_speed
from tests.conftest import build

R = 0.005


def falling_box(pictures: dict, duration: float = 0.02) -> dict:
    """24 disks falling into a box (2D, slot engine: Hooke, viscous, linear history)."""
    parts = [{"x": 0.01 + 0.011 * i, "y": 0.006 + 0.011 * j, "radius": R, "material": "m"}
             for i in range(6) for j in range(4)]
    return {"dimension": 2, "gravity": [0.0, -9.81], "title": "falling disks",
            "materials": {"m": {"density": 2500, "friction": 0.3, "kn": 1e4, "kt": 1e4}},
            "contact": {"normal": {"kind": "hooke"},
                        "damping": {"kind": "viscous", "beta_n": 0.5},
                        "tangential": {"kind": "linear_history"}},
            "particles": parts,
            "walls": [{"id": "box", "points": [[0, 0.08], [0, 0], [0.075, 0], [0.075, 0.08]],
                       "material": "m"}],
            "integration": {"dt": 1e-5, "duration": duration},
            "diagnostics": [{"kind": "pictures", "every_steps": 500, "size_px": 240,
                             **pictures}]}


def run(raw) -> SlotSimulation:
    sim = SlotSimulation(build(raw))
    sim.run()
    for d in sim.diagnostics:
        d.finish(sim, None)
    return sim


def pixels(path) -> np.ndarray:
    with Image.open(path) as im:
        return np.asarray(im.convert("RGB"))


def crash(path, job):
    """A renderer whose worker process dies at once (as if killed)."""
    os._exit(3)


def test_background_frames_equal_inline_frames_and_results(tmp_path):
    bg = run(falling_box({"directory": str(tmp_path / "bg"), "colour_by": "speed"}))
    fg = run(falling_box({"directory": str(tmp_path / "fg"), "colour_by": "speed",
                          "background": False}))
    assert np.array_equal(bg.state.pos, fg.state.pos) and np.array_equal(bg.state.vel,
                                                                          fg.state.vel)
    a, b = bg.diagnostics[0].frames, fg.diagnostics[0].frames
    assert len(a) == len(b) == 1 + 2000 // 500
    for pa, pb in zip(a, b, strict=True):
        with Image.open(pa) as im:
            assert im.mode == "P"  # 8-bit palette
        assert np.array_equal(pixels(pa), pixels(pb))
    # one speed scale in every frame: the free-fall speed over the frame's height
    d = bg.diagnostics[0]
    assert d.speed_top == pytest.approx(free_fall_speed(d.limits, (0.0, -9.81)), rel=1e-12)
    first, last = pixels(a[0]), pixels(a[-1])
    # the colour bar band: the same scale, ticks and label, the same colours (fixed palette)
    assert np.array_equal(first[-56:], last[-56:])
    assert not np.array_equal(first, last)


def test_a_renderer_that_dies_loses_no_frame(tmp_path, monkeypatch):
    original = background.FrameQueue.__init__

    def crashing(self, background=True, max_pending=8, render=None):
        original(self, background, max_pending, render=crash)

    monkeypatch.setattr(background.FrameQueue, "__init__", crashing)
    sim = run(falling_box({"directory": str(tmp_path / "f"), "layers": 10}))
    d = sim.diagnostics[0]
    assert len(d.frames) == 5 and all(os.path.exists(f) for f in d.frames)
    assert any("background renderer stopped" in line for line in d.report())


def test_report_splits_the_wall_time(tmp_path):
    lines: list[str] = []
    raw = falling_box({"colour_by": "layer", "layers": 10, "animation": "gif"}, duration=0.01)
    result = run_experiment(build(raw), tmp_path / "r.h5", echo=lines.append, progress=False)
    split = [line for line in lines if line.strip().startswith("wall time")]
    assert len(split) == 1 and "cycle" in split[0] and "pictures" in split[0], lines
    import h5py

    with h5py.File(tmp_path / "r.h5") as f:
        s = dict(f["summary"].attrs)
    parts = [v for k, v in s.items() if k.startswith("time_") and k != "time_total"]
    assert s["time_diagnostic.pictures"] > 0 and s["time_cycle"] > 0
    assert sum(parts) == pytest.approx(s["time_total"], rel=1e-9)
    assert "threads: 1" in s["threads_report"]
    gif = tmp_path / "r_frames" / "animation.gif"
    frames = result.sim.diagnostics[0].frames
    with Image.open(gif) as im:
        assert im.n_frames == len(frames)
        im.seek(len(frames) - 1)  # palette frames go into the GIF as they are
        assert np.array_equal(np.asarray(im.convert("RGB")), pixels(frames[-1]))
    assert any(line.startswith("pictures: frames drawn in a worker process")
               for line in result.sim.diagnostics[0].report())
