"""pictures: the right number of non-blank PNG frames, a GIF with as many frames, the default
directory beside the output, the mp4 fallback; the renderer on 10,000 disks."""
from __future__ import annotations

import numpy as np
import pytest
from PIL import Image

from granflow.experiment import run_experiment
from granflow.viz import animate
from granflow.viz.frames import colours_by_layer, layer_index, render_frame
from tests.conftest import build
from tests.diagnostics import R, ball, base, simulate, wall


def falling(diagnostics):
    parts = [ball(0.01 + 0.011 * i, 0.006 + 0.011 * j) for i in range(6) for j in range(4)]
    return base(parts, [wall("box", [(0, 0.08), (0, 0), (0.075, 0), (0.075, 0.08)])],
                diagnostics, duration=0.01, beta_n=0.3, kn=1e5)


def distinct_colours(path) -> int:
    with Image.open(path) as im:
        return len(np.unique(np.asarray(im.convert("RGB")).reshape(-1, 3), axis=0))


def test_frames_and_gif(tmp_path):
    frames = tmp_path / "frames"
    sim = simulate(falling([{"kind": "pictures", "every_steps": 250, "directory": str(frames),
                             "contact_forces": True, "layers": 4, "size_px": 300,
                             "animation": "gif", "fps": 5}]))
    d = sim.diagnostics[0]
    pngs = sorted(frames.glob("frame_*.png"))
    assert sim.n_steps == 1000 and len(pngs) == 1 + 1000 // 250
    assert [str(p) for p in pngs] == d.frames
    for p in pngs:
        # white background, black walls, 4 layer colours (and outlines, antialiasing)
        assert distinct_colours(p) > 6
        with Image.open(p) as im:
            assert im.size[0] == 300
    with Image.open(frames / "animation.gif") as gif:
        assert gif.n_frames == len(pngs)
    assert d.measured()["pictures.frames"] == len(pngs)
    assert any("animation" in line for line in d.report())


def test_default_directory_beside_the_output_and_mp4_fallback(tmp_h5, monkeypatch):
    monkeypatch.setattr(animate, "ffmpeg_available", lambda: False)
    raw = falling([{"kind": "pictures", "every_steps": 500, "colour_by": "speed",
                    "animation": "mp4", "size_px": 200}])
    result = run_experiment(build(raw), tmp_h5, echo=lambda *a: None, progress=False)
    d = result.sim.diagnostics[0]
    frames = tmp_h5.parent / f"{tmp_h5.stem}_frames"
    assert len(list(frames.glob("frame_*.png"))) == 3
    assert (frames / "animation.gif").exists() and not (frames / "animation.mp4").exists()
    assert any("no ffmpeg" in line for line in d.report())


def test_directory_required_without_output():
    from granflow.experiment import build_simulation

    sim = build_simulation(build(falling([{"kind": "pictures"}])))
    with pytest.raises(ValueError, match="directory"):
        sim.diagnostics[0].start(sim)


def test_render_ten_thousand_disks(tmp_path):
    x, y = np.meshgrid(np.arange(100), np.arange(100))
    pos = np.column_stack([x.ravel(), y.ravel()]) * 2.1 * R + R
    rad = np.full(len(pos), R)
    colours = colours_by_layer(layer_index(pos[:, 1], 8))
    walls = np.array([[[0, 0], [0.21, 0]], [[0, 0], [0, 0.25]], [[0.21, 0], [0.21, 0.25]]])
    n = len(pos)
    forces = (np.stack([pos[:-1], pos[1:]], axis=1), np.linspace(0, 1, n - 1))
    out = render_frame(tmp_path / "big.png", pos, rad, colours, walls, forces=forces,
                       title="10,000 disks", size_px=600, limits=(-0.01, 0.22, -0.01, 0.26))
    with Image.open(out) as im:
        w, h = im.size
    assert w == 600 and h == round(600 * 0.27 / 0.23) + 26   # plot aspect + the title band
    assert distinct_colours(out) > 8
