"""wall_forces: disks settled on floors push them down with their weight (the force BY the
particles ON a wall: fy = -m g), summed per wall and per wall group."""
from __future__ import annotations

import h5py
import numpy as np
import pytest

from granflow.experiment import build_simulation, run_experiment
from tests.conftest import build
from tests.diagnostics import G, R, ball, base, wall

R2 = 0.008


def resting(diagnostics):
    return base([ball(0.0, R - 1e-6), ball(0.2, R2 - 1e-6, r=R2)],
                walls=[wall("floor_a", [(-0.1, 0.0), (0.05, 0.0)], groups=["floors"]),
                       wall("floor_b", [(0.1, 0.0), (0.2, 0.0), (0.3, 0.0)], groups=["floors"]),
                       wall("side", [(-0.1, 0.0), (-0.1, 0.1)])],
                diagnostics=diagnostics, duration=0.05, beta_n=0.5)


def test_settled_disks_load_the_floors_with_their_weight(tmp_h5):
    raw = resting([{"kind": "wall_forces", "walls": ["floor_a", "floor_b", "floors", "side"],
                    "every_steps": 100}])
    result = run_experiment(build(raw), tmp_h5, echo=lambda *a: None, progress=False)
    sim = result.sim
    m1, m2 = sim.in_config_order(sim.state.mass)
    got = result.measured
    # after 0.05 s the dashpot (beta_n = 0.5, omega ~ 3.6e3 rad/s) has removed every bounce:
    # the contact force equals the weight to round-off; allowed 1e-6 relative
    assert got["wall_forces.floor_a.fy"] == pytest.approx(-m1 * G, rel=1e-6)
    assert got["wall_forces.floor_b.fy"] == pytest.approx(-m2 * G, rel=1e-6)
    assert got["wall_forces.floors.fy"] == pytest.approx(-(m1 + m2) * G, rel=1e-6)
    assert got["wall_forces.floors.f"] == pytest.approx((m1 + m2) * G, rel=1e-6)
    assert abs(got["wall_forces.floors.fx"]) <= 1e-9 * m1 * G
    assert got["wall_forces.side.f"] == 0.0
    with h5py.File(tmp_h5) as f:
        g = f["timeseries/wall_forces"]
        assert len(g["t"]) == sim.n_steps // 100
        assert g["t"][0] == pytest.approx(100 * sim.dt - sim.dt)   # time of the force evaluation
        assert np.allclose(g["floors.fy"][()], g["floor_a.fy"][()] + g["floor_b.fy"][()],
                           rtol=1e-12, atol=0.0)
    assert any("wall forces" in line for line in sim.diagnostics[0].report())


def test_unknown_wall_is_an_error_listing_the_names():
    raw = resting([{"kind": "wall_forces", "walls": ["floor"]}])
    with pytest.raises(ValueError, match=r"wall_forces.*'floor'.*known: floor_a, floor_b, side, "
                       r"floors"):
        build_simulation(build(raw))
