"""Wall drivers on the slot engine: a driven 3D wall follows the driver's declared
displacement, a driver given in 2D stays in the plane, and what the slot engine cannot drive
is refused before any work."""
from __future__ import annotations

import math

import numpy as np
import pytest
from granflow_plugins.walls.sinusoidal import Sinusoidal, SinusoidalParams

from granflow.config import ConfigError, validate
from granflow.engine.slot_simulation import SlotSimulation

R = 0.005


def _floor_and_sphere(drivers, dim=3):
    wall = ({"id": "floor", "plane": {"point": [0, 0, 0], "normal": [0, 0, 1]},
             "material": "m"} if dim == 3 else
            {"id": "floor", "points": [[-0.1, 0.0], [0.1, 0.0]], "material": "m"})
    particle = {"x": 0.0, "y": R if dim == 2 else 0.0, "radius": R, "material": "m"}
    if dim == 3:
        particle["z"] = R
    return validate({
        "dimension": dim, "gravity": [0, 0, -9.81][-dim:] if dim == 3 else [0, -9.81],
        "materials": {"m": {"density": 2500, "friction": 0.3, "kn": 1e4, "kt": 1e4}},
        "contact": {"normal": {"kind": "hooke"}, "damping": {"kind": "viscous", "beta_n": 0.5},
                    "tangential": {"kind": "linear_history"}},
        "particles": [particle], "walls": [wall], "wall_drivers": drivers,
        "integration": {"dt": 1e-5, "duration": 0.05},
    })


def test_vibrated_3d_floor_follows_the_declared_displacement_and_lifts_a_sphere():
    """50 Hz, 1 mm amplitude along z (peak acceleration 10 g): the plane's point moves as
    Sinusoidal.displacement to round-off of the leapfrog sum (1e-9 m), and the sphere resting
    on it is thrown off it (it rises above its rest height)."""
    drv = {"kind": "sinusoidal", "walls": ["floor"], "frequency": 50.0, "x_peak": 1e-3,
           "direction": [0.0, 0.0, 1.0]}
    sim = SlotSimulation(_floor_and_sphere([drv]))
    params = SinusoidalParams(**drv)
    z_top = []
    for _ in range(25):
        sim.advance(200)
        want = Sinusoidal.displacement(params, sim.time)
        got = sim.state.W.geo[0, :3]
        assert got == pytest.approx(np.array(want), abs=1e-9)
        z_top.append(sim.state.P.pos[0, 2])
    assert max(z_top) > R + 0.5e-3


def test_two_component_direction_moves_a_3d_wall_in_the_x_y_plane():
    drv = {"kind": "constant", "walls": ["floor"], "velocity": [0.1, 0.0]}
    sim = SlotSimulation(_floor_and_sphere([drv]))
    sim.advance(1000)
    assert sim.state.W.geo[0, :3] == pytest.approx([0.1 * sim.time, 0.0, 0.0], rel=1e-9)


def test_driver_in_the_2d_slot_engine_matches_the_formula():
    drv = {"kind": "sinusoidal", "walls": ["floor"], "frequency": 20.0, "v_peak": 0.05,
           "direction": [1.0, 0.0]}
    sim = SlotSimulation(_floor_and_sphere([drv], dim=2))
    sim.advance(2000)
    want = Sinusoidal.displacement(SinusoidalParams(**drv), sim.time)
    assert sim.state.W.geo[0, 0] - (-0.1) == pytest.approx(want[0], abs=1e-9)
    assert math.isclose(sim.state.W.geo[0, 1], 0.0, abs_tol=1e-15)


def test_servo_lid_in_3d_holds_its_target_stress_on_a_sphere():
    """A disk lid (annulus, radius 20 mm) under a servo of 100 Pa presses a sphere on a
    floor: at rest the sphere's force on the lid is stress x the disk's area (0.1 %). The
    gain keeps both stability limits (servo.py): gain k_n dt / A = 0.004 and, through the
    contact dashpot c_n = 2.6 N s/m, gain c_n / A = 0.2."""
    cfg = _floor_and_sphere([])  # the lid and its servo are added below
    raw = cfg.model_dump(mode="json", exclude_none=True)
    raw["wall_drivers"] = [{"kind": "servo", "walls": ["lid"], "stress": 100.0,
                            "direction": [0.0, 0.0, -1.0], "gain": 1e-4, "max_speed": 0.05}]
    raw["gravity"] = [0.0, 0.0, 0.0]
    raw["walls"].append({"id": "lid", "annulus": {"centre": [0, 0, 2 * R + 2e-4],
                                                  "normal": [0, 0, -1], "outer_radius": 0.02},
                         "material": "m"})
    raw["integration"] = {"dt": 1e-5, "duration": 0.15}
    sim = SlotSimulation(validate(raw))
    sim.run()
    area = math.pi * 0.02**2
    assert sim.state.W.frc[1, 2] == pytest.approx(100.0 * area, rel=1e-3)
    assert sim.state.W.frc[0, 2] == pytest.approx(-100.0 * area, rel=1e-3)


@pytest.mark.parametrize("driver, dim, message", [
    ({"kind": "servo", "walls": ["floor"], "stress": 100.0, "direction": [0.0, 0.0, -1.0],
      "gain": 1e-4, "max_speed": 0.01}, 3, r"wall_drivers\.0\.area: required"),
    ({"kind": "sinusoidal", "walls": ["floor"], "frequency": 5.0, "v_peak": 0.1,
      "direction": [0.0, 1.0, 1.0]}, 2, "z component in a 2D run"),
])
def test_what_the_slot_engine_cannot_drive_is_refused_by_name(driver, dim, message):
    with pytest.raises(ConfigError, match=message):
        _floor_and_sphere([driver], dim=dim)
