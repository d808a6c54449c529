"""Walls: prescribed motion follows the drivers' formulas; removal at a given time works."""
from __future__ import annotations

import math

import numpy as np
import pytest

from granflow.experiment import build_simulation
from tests.conftest import build


def resting_ball(**extra):
    raw = {
        "gravity": [0.0, -10.0],
        "materials": {"ball": {"density": 1000.0, "friction": 0.3, "kn": 1e6, "ks": 1e6},
                      "steel": {"friction": 0.3, "kn": 1e6, "ks": 1e6}},
        "particles": [{"x": 0.0, "y": 0.01 - 8.4e-8, "radius": 0.01, "material": "ball"}],
        "walls": [{"id": "floor", "points": [[-0.5, 0.0], [0.5, 0.0]], "material": "steel"},
                  {"id": "insert", "points": [[0.2, 0.3], [0.3, 0.4], [0.4, 0.3]],
                   "material": "steel"}],
        "contact_model": {"kind": "hooke"},
        "damping": [{"kind": "viscous", "beta_n": 0.5}],
        "integration": {"dt": 1e-5, "duration": 0.1},
        "diagnostics": [{"kind": "timeseries", "every_steps": 10,
                         "quantities": ["wall.insert.x", "wall.insert.vx", "particle.0.y"]}],
    }
    raw.update(extra)
    return raw


@pytest.mark.parametrize("amp", [{"v_peak": 0.01}, {"x_peak": 1e-4}, {"a_peak": 5.0}])
def test_sinusoidal_wall_moves_as_formula(amp):
    f = 50.0
    raw = resting_ball(wall_drivers=[{"kind": "sinusoidal", "walls": ["insert"], "frequency": f,
                                      "start": 0.01, **amp}])
    sim = build_simulation(build(raw))
    sim.run()
    ts = sim.diagnostics[0]
    t = np.array(ts.t)
    x = np.array(ts.rows)[:, 0]
    w = 2 * math.pi * f
    v_peak = amp.get("v_peak") or (amp.get("x_peak", 0) * w) or amp["a_peak"] / w
    expected = 0.2 + np.where(t > 0.01, v_peak / w * np.sin(w * (t - 0.01)), 0.0)
    assert np.max(np.abs(x - expected)) < 1e-3 * v_peak / w + 1e-12
    vx = np.array(ts.rows)[:, 1]  # velocity at the half step t - dt/2
    tv = t - sim.dt / 2
    expected_v = np.where(tv >= 0.01, v_peak * np.cos(w * (tv - 0.01)), 0.0)
    assert np.max(np.abs(vx - expected_v)) < 1e-9 + 1e-6 * v_peak
    # the floor never moved
    assert np.all(sim.state.wa[0] == [-0.5, 0.0])


def test_constant_driver_window():
    raw = resting_ball(wall_drivers=[{"kind": "constant", "walls": ["insert"],
                                      "velocity": [0.1, 0.0], "start": 0.02, "stop": 0.05}])
    sim = build_simulation(build(raw))
    sim.run()
    assert sim.state.wa[1, 0] == pytest.approx(0.2 + 0.1 * 0.03, rel=1e-9)


def test_wall_removal_at_time_releases_the_ball():
    raw = resting_ball()
    raw["walls"][0]["remove_at"] = 0.05
    sim = build_simulation(build(raw))
    sim.run()
    ts = np.array(sim.diagnostics[0].rows)
    t = np.array(sim.diagnostics[0].t)
    y = ts[:, 2]
    before = y[t <= 0.05]
    assert np.ptp(before[len(before) // 2:]) < 1e-5  # resting on the floor
    fall = 0.01 - y[-1]
    assert fall == pytest.approx(0.5 * 10.0 * (0.1 - 0.05) ** 2, rel=0.05)


def test_two_drivers_on_one_wall_rejected():
    from granflow.config import ConfigError

    raw = resting_ball(wall_drivers=[
        {"kind": "constant", "walls": ["insert"], "velocity": [0.1, 0.0]},
        {"kind": "sinusoidal", "walls": ["insert"], "frequency": 5.0, "v_peak": 0.1}])
    with pytest.raises(ConfigError, match="already driven by wall_drivers.0"):
        build(raw)
