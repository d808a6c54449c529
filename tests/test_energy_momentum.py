"""Energy bookkeeping closes to the integrator's second-order error; momentum is conserved."""
from __future__ import annotations

import numpy as np
import pytest

from granflow.experiment import build_simulation
from tests.conftest import build, two_balls

CASES = {
    "undamped head-on": {},
    "dashpot + friction + local damping, oblique, free spin": dict(
        beta_n=0.3, friction=0.5, y1=0.4, spin_fixed=False,
        extra_damping=[{"kind": "local", "alpha": 0.1}]),
    "friction only, grazing": dict(friction=0.3, y1=0.5, spin_fixed=False),
}


def _drift(dt, **kw):
    raw = two_balls(dt=dt, duration=6e-4, diagnostics=[{"kind": "energy", "every_steps": 1}], **kw)
    if kw.get("friction"):
        raw["damping"][0]["beta_s"] = 0.2 if kw.get("beta_n") else 0.0
    sim = build_simulation(build(raw))
    sim.run()
    err, scale = sim.diagnostics[0].balance_error()
    return err / scale, sim


@pytest.mark.parametrize("case", list(CASES))
def test_energy_balance_second_order(case):
    # dt = 1e-6 s resolves the contact (t_c = 2.3e-4 s) by ~230 steps
    e1, sim = _drift(1e-6, **CASES[case])
    e2, _ = _drift(0.5e-6, **CASES[case])
    assert e1 < 1e-4
    assert 3.0 < e1 / e2 < 5.0  # halving dt divides the error by ~4
    e = sim.energies()
    if CASES[case]:  # every dissipated joule is accounted for, in the right place
        assert e["slip"] > 0
        assert e["kinetic"] < 0.99 * 1309.0


def test_undamped_collision_conserves_kinetic_energy_after_contact():
    _, sim = _drift(1e-6)
    assert sim.kinetic_energy() == pytest.approx(2 * 0.5 * sim.state.mass[0] * 50.0**2, rel=1e-4)


@pytest.mark.parametrize("y1", [0.0, 0.3, 0.7])
def test_momentum_conserved_to_round_off(y1):
    raw = two_balls(dt=1e-6, duration=6e-4, friction=0.5, y1=y1, spin_fixed=False, beta_n=0.2)
    raw["particles"][1]["radius"] = 0.3  # unequal masses
    raw["particles"][1]["x"] = raw["particles"][0]["x"] + (0.801**2 - y1**2) ** 0.5
    sim = build_simulation(build(raw))
    st = sim.state
    p0 = (st.mass[:, None] * st.vel).sum(axis=0)
    sim.run()
    p1 = (st.mass[:, None] * st.vel).sum(axis=0)
    assert sim.diagnostics[0].records, "the balls must have collided"
    scale = np.abs(st.mass[:, None] * st.vel).sum()
    assert np.all(np.abs(p1 - p0) <= 1e-13 * scale)


def test_energy_closes_with_walls_and_gravity():
    """A ball dropped onto a vibrating wall: gravity work and wall work enter the balance."""
    raw = {
        "gravity": [0.0, -9.81],
        "materials": {"ball": {"density": 1000.0, "friction": 0.4, "kn": 1e6, "ks": 1e6},
                      "steel": {"friction": 0.4, "kn": 1e6, "ks": 1e6}},
        "particles": [{"x": 0.0, "y": 0.02, "radius": 0.01, "material": "ball", "vx": 0.3}],
        "walls": [{"id": "floor", "points": [[-1.0, 0.0], [1.0, 0.0]], "material": "steel"}],
        "contact_model": {"kind": "hooke"},
        "damping": [{"kind": "viscous", "beta_n": 0.1}],
        "wall_drivers": [{"kind": "sinusoidal", "walls": ["floor"], "frequency": 50.0,
                          "v_peak": 0.2, "direction": [0.3, 1.0]}],
        "integration": {"dt": 2e-6, "duration": 0.1},
        "diagnostics": [{"kind": "energy", "every_steps": 10}],
    }
    sim = build_simulation(build(raw))
    sim.run()
    e = sim.energies()
    err, scale = sim.diagnostics[0].balance_error()
    assert abs(e["gravity_work"]) > 0 and abs(e["wall_work"]) > 0
    assert err / scale < 1e-3
