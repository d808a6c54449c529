"""Walls move exactly as their drivers' formulas say, a servo lid holds its target stress on a
settled bed, and a wall removed by an event at time t lets the particles go at t."""
from __future__ import annotations

import math

import numpy as np
import pytest

from granflow.experiment import build_simulation
from granflow.plugin_api.registry import get_registry
from tests.conftest import build
from tests.test_neighbours_bed import bed_config

G = 9.81


def _far_plate(driver: dict, duration: float, dt: float = 2.5e-7) -> dict:
    """One disk resting far away and a plate that only the driver moves."""
    mat = {"density": 723.25, "friction": 0.3, "kn": 1e8, "ks": 1e8}
    return {
        "materials": {"powder": mat, "wall": {**mat, "density": None}},
        "particles": [{"x": 5.0, "y": 5.0, "radius": 0.005, "material": "powder"}],
        "walls": [{"id": "plate", "points": [[-0.17, 0.47], [0.0, 0.6], [0.17, 0.47]],
                   "material": "wall", "groups": ["insert"]}],
        "contact_model": {"kind": "hooke"},
        "wall_drivers": [{**driver, "walls": ["insert"]}],
        "integration": {"dt": dt, "duration": duration},
    }


DRIVERS = [
    # the thesis' discharge script: v = v_peak cos(omega t), 50 Hz, 0.01 m/s
    {"kind": "sinusoidal", "frequency": 50.0, "v_peak": 0.01},
    # the thesis' text: 200 Hz, 5 mm/s, vertical, started late with a phase
    {"kind": "sinusoidal", "frequency": 200.0, "v_peak": 0.005, "direction": [0.0, 1.0],
     "start": 0.0013, "phase": 0.7},
    {"kind": "pulsed", "frequency": 50.0, "x_peak": 3e-5, "t_on": 0.013, "t_off": 0.007},
    {"kind": "pulsed", "frequency": 120.0, "a_peak": 40.0, "t_on": 0.006, "t_off": 0.0045,
     "phase_rule": "continuous", "phase": 0.3, "start": 0.002, "stop": 0.03},
]


@pytest.mark.parametrize("driver", DRIVERS, ids=lambda d: f"{d['kind']}-{d['frequency']:g}Hz")
def test_driven_wall_follows_its_formula(driver):
    cfg = build(_far_plate(driver, duration=0.04))
    sim = build_simulation(cfg)
    cls = get_registry().get("wall_driver", driver["kind"])
    p = cfg.wall_drivers[0]
    c = cls.pack(p)
    a0 = sim.state.wa.copy()
    vmax = max(abs(np.array(cls.velocity(t, c))).max() for t in np.linspace(0, 0.04, 4001))
    checked_on = checked_off = 0
    while sim.step < sim.n_steps:
        sim.advance(97)
        t = sim.time
        # position: the formula's displacement (midpoint-rule error ~ (omega dt)^2 / 24 x_peak
        # plus one step at each velocity jump)
        want = np.array(cls.displacement(p, t))[:2]  # (x, y, z): a 2D run moves in x-y
        n_jumps = sum(1 for j in cls.velocity_jumps(p) if j <= t)
        tol = 1e-9 * vmax + (n_jumps + 1) * vmax * sim.dt
        for seg in range(2):
            assert np.abs(sim.state.wa[seg] - a0[seg] - want).max() <= tol, (t, want)
        # velocity: the formula at the half step the last step used (to the rounding of the
        # accumulated time, t = sum of dt)
        v = np.array(cls.velocity(t - 0.5 * sim.dt, c))[:2]
        for seg in range(2):
            assert sim.state.W.vel[seg, :2] == pytest.approx(v, rel=1e-9, abs=1e-12 * vmax)
        if np.abs(v).max() > 0:
            checked_on += 1
        else:
            checked_off += 1
    assert checked_on > 50
    if driver["kind"] == "pulsed":
        assert checked_off > 20  # idle periods were seen


def test_pulsed_velocity_formula():
    """The pulsed law itself: bursts of t_on, idle t_off, phase restarting per burst."""
    cls = get_registry().get("wall_driver", "pulsed")
    p = cls.Params(walls=["w"], frequency=50.0, v_peak=0.01, t_on=0.013, t_off=0.007,
                   start=0.001)
    c = cls.pack(p)
    w = 2 * math.pi * 50.0
    for t in np.linspace(0.0, 0.1, 1001):
        s = t - 0.001
        u = s % 0.02
        want = 0.0 if s < 0 or u >= 0.013 else 0.01 * math.cos(w * u)
        assert cls.velocity(t, c) == pytest.approx((want, 0.0, 0.0), abs=1e-15)
    q = cls.Params(walls=["w"], frequency=50.0, v_peak=0.01, t_on=0.013, t_off=0.007,
                   phase_rule="continuous")
    cq = cls.pack(q)
    for t in np.linspace(0.0, 0.1, 1001):
        u = t % 0.02
        want = 0.0 if u >= 0.013 else 0.01 * math.cos(w * t)
        assert cls.velocity(t, cq) == pytest.approx((want, 0.0, 0.0), abs=1e-15)


def _settled_bed(lid_driver=None, duration=0.6):
    raw = bed_config(n=150, width=0.2, duration=duration)
    raw["damping"] = [{"kind": "viscous", "beta_n": 0.3}, {"kind": "local", "alpha": 0.3}]
    raw["walls"].append({"id": "lid", "points": [[0.25, 0.14], [-0.05, 0.14]],
                         "material": "steel"})
    raw["diagnostics"] = []
    if lid_driver:
        raw["wall_drivers"] = [lid_driver]
    return build(raw)


def test_servo_lid_holds_target_stress():
    # 150 disks of 4-6 mm in a 0.2 m wide box weigh about 0.05 N; push with 20 N/m (stress x
    # depth) from a lid starting at 0.14 m, above the bed (the lid first closes the gap)
    target = 20.0
    kn, n_c, dt_guess = 1e5, 15, 1.3e-5
    gain = 0.3 * 0.3 * 1.0 / (kn * n_c * dt_guess)  # the stability rule in servo.py
    cfg = _settled_bed({"kind": "servo", "walls": ["lid"], "stress": target, "depth": 1.0,
                        "direction": [0.0, -1.0], "gain": gain, "max_speed": 0.5},
                       duration=1.0)
    sim = build_simulation(cfg)
    lid = sim.segments_of("lid")
    length = 0.3
    sigma = []
    while sim.step < sim.n_steps:
        sim.advance(200)
        fy = sim.wall_forces()[lid, 1].sum()  # particles push the lid up: fy > 0
        sigma.append(fy / length)
    late = np.array(sigma[-20:])
    assert np.all(np.abs(late - target) <= 0.02 * target), late
    assert sim.state.wa[lid[0], 1] < 0.13  # the lid moved down onto the bed


def test_wall_forces_balance_the_weight_of_a_settled_bed():
    cfg = _settled_bed(duration=0.6)
    sim = build_simulation(cfg)
    sim.advance(sim.n_steps)
    weight = sim.state.mass.sum() * G
    f = sim.wall_forces()
    floor = sim.segments_of("floor")
    # the bed is at rest: the walls carry its weight (floor and side-wall friction)
    assert f[:, 1].sum() == pytest.approx(-weight, rel=2e-3)
    assert f[floor, 1].sum() < -0.5 * weight
    assert abs(f[:, 0].sum()) < 2e-3 * weight


def test_removing_the_floor_at_t_lets_a_resting_disk_fall_from_t():
    mat = {"density": 723.25, "friction": 0.3, "kn": 1e8, "ks": 1e8}
    t_remove = 0.01
    raw = {
        "gravity": [0.0, -G],
        "materials": {"powder": mat, "wall": {**mat, "density": None}},
        "particles": [{"x": 0.0, "y": 0.005, "radius": 0.005, "material": "powder"}],
        "walls": [{"id": "bottom", "points": [[-0.1, 0.0], [0.1, 0.0]], "material": "wall",
                   "groups": ["outlet"]}],
        "events": [{"at": t_remove, "remove": ["outlet"]}],
        "contact_model": {"kind": "hooke"},
        "damping": [{"kind": "viscous", "beta_n": 0.5}, {"kind": "local", "alpha": 0.5}],
        "integration": {"dt": 2.5e-7, "duration": 0.02},
    }
    sim = build_simulation(build(raw))
    sim.advance(round(t_remove / sim.dt))
    st = sim.state
    assert abs(st.vel[0, 1]) < 1e-3 and st.wact[0] == 1  # resting on the floor until t
    y_r = st.pos[0, 1]
    sim.advance(sim.n_steps - sim.step)
    assert st.wact[0] == 0
    s = sim.time - t_remove
    # free fall from t_remove (local damping scales gravity by 1 - alpha while falling)
    g_eff = G * (1 - 0.5)
    assert st.vel[0, 1] == pytest.approx(-g_eff * s, rel=2e-3)
    assert st.pos[0, 1] == pytest.approx(y_r - 0.5 * g_eff * s * s, rel=2e-3, abs=1e-6)
