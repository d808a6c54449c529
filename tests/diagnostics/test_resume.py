"""Every diagnostic here keeps its whole state in ``state_attrs``, per particle in config order:
with 1,024 particles listed in shuffled order (so the engine's re-sorting puts them in other
slots), flow still times each particle's own crossing, and a run stopped half way,
checkpointed and resumed records exactly what the uninterrupted run records."""
from __future__ import annotations

import math

import numpy as np
import pytest

from granflow.experiment import build_simulation
from granflow.io import checkpoint
from tests.conftest import build
from tests.diagnostics import DT, G, ball, base, wall

R = 0.002
V0 = -1.0  # m/s, initial downward velocity of every particle


def cloud():
    """32 x 32 particles 4.5 mm apart (never touching: they all move alike), the lowest row 1 mm
    above the line y = 0, listed in a shuffled order; a floor far below (not reached)."""
    i, j = np.meshgrid(np.arange(32), np.arange(32))
    xy = np.column_stack([i.ravel() * 4.5e-3, 1e-3 + j.ravel() * 4.5e-3])
    xy = xy[np.random.default_rng(7).permutation(len(xy))]
    return [ball(float(x), float(y), r=R, vy=V0) for x, y in xy]


def config(frames_dir):
    return build(base(cloud(), walls=[wall("floor", [(-0.1, -0.3), (0.3, -0.3)])], diagnostics=[
        {"kind": "flow", "line_y": 0.0, "every_steps": 10},
        {"kind": "wall_forces", "walls": ["floor"], "every_steps": 300},
        {"kind": "porosity", "region": [[-0.01, 0.0], [0.15, 0.0], [0.15, 0.15], [-0.01, 0.15]],
         "every_steps": 500},
        {"kind": "unbalanced", "every_steps": 200},
        {"kind": "pictures", "every_steps": 1500, "directory": str(frames_dir), "size_px": 120,
         "colour_by": "layer"},
    ], duration=0.03, threads=1))


@pytest.fixture(scope="module")
def whole(tmp_path_factory):
    sim = build_simulation(config(tmp_path_factory.mktemp("whole")))
    sim.run()
    return sim


def state(sim):
    return [{n: getattr(d, n) for n in d.state_attrs} for d in sim.diagnostics]


def same(a, b) -> bool:
    if isinstance(a, dict):
        return a.keys() == b.keys() and all(same(a[k], b[k]) for k in a)
    if isinstance(a, list | tuple) and not (a and isinstance(a[0], str)):
        return len(a) == len(b) and all(same(x, y) for x, y in zip(a, b, strict=True))
    if isinstance(a, np.ndarray | float):
        return np.array_equal(np.asarray(a), np.asarray(b), equal_nan=True)
    return a == b


def test_flow_follows_each_particle_through_re_sorting(whole):
    assert whole.resorts > 0 and not np.array_equal(whole.ids, np.arange(len(whole.ids)))
    flow = whole.diagnostics[0]
    y0 = np.array([p.y for p in whole.cfg.particles])
    # y0 + V0 t - g t^2 / 2 = 0; sampled every 10 steps (tolerance: 10 steps + 2 for the
    # leapfrog's discrete trajectory)
    t_fall = (V0 + np.sqrt(V0 * V0 + 2 * G * y0)) / G
    crossed = flow.counted
    end = flow.rows[-1][0]
    assert crossed.sum() > 100
    assert np.all(crossed[t_fall < end - 12 * DT])
    assert not np.any(crossed[t_fall > end + 2 * DT])
    lag = flow.t_cross[crossed] - t_fall[crossed]
    assert np.all((lag > -2 * DT) & (lag < 12 * DT))
    assert flow.measured()["flow.mass_total"] == pytest.approx(
        float(np.sum(whole.in_config_order(whole.state.mass)[crossed])), rel=1e-12)
    assert math.isnan(flow.measured()["flow.t_all"])


def test_checkpoint_resume_records_the_same(whole, tmp_path):
    first = build_simulation(config(tmp_path / "frames"))
    first.n_steps //= 2
    first.run()
    saved = checkpoint.save(first, tmp_path / "half.checkpoint.h5")
    resumed = build_simulation(config(tmp_path / "frames"), restore=checkpoint.load(saved))
    resumed.run()
    assert resumed.step == whole.step
    for a, b in zip(state(whole), state(resumed), strict=True):
        assert same({k: v for k, v in a.items() if k not in ("directory", "frames")},
                    {k: v for k, v in b.items() if k not in ("directory", "frames")})
    frames = resumed.diagnostics[4].frames
    assert len(frames) == len(whole.diagnostics[4].frames) == 1 + whole.n_steps // 1500
    assert len(set(frames)) == len(frames)


def test_state_attrs_exist(tmp_path):
    sim = build_simulation(config(tmp_path / "frames"))
    for d in sim.diagnostics:
        assert d.state_attrs
        for n in d.state_attrs:
            assert hasattr(d, n), f"{d.name}: state_attrs names '{n}', which it does not have"
