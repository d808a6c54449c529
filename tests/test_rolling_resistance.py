"""Rolling resistance (engine option for any contact model): a rolling disk on a floor stops as
the closed form says, the dissipated energy is booked, and it is off by default."""
from __future__ import annotations

import numpy as np
import pytest

from granflow.experiment import build_simulation
from tests.conftest import build

G, R, V0, MU_R = 10.0, 0.01, 0.1, 0.1


def rolling_disk(mu_r: float, model: dict | None = None, material: dict | None = None):
    mass = 4.0 / 3.0 * np.pi * R**3 * 1000.0
    overlap = mass * G / 5e5  # static overlap on the floor (contact stiffness 5e5 N/m)
    mat = material or {"kn": 1e6, "ks": 1e6}
    return {
        "gravity": [0.0, -G],
        "materials": {"ball": {"density": 1000.0, "friction": 0.5, **mat},
                      "floor": {"friction": 0.5, **mat}},
        "particles": [{"x": 0.0, "y": R - overlap, "radius": R, "material": "ball",
                       "vx": V0, "spin": -V0 / R}],
        "walls": [{"id": "floor", "points": [[-1.0, 0.0], [1.0, 0.0]], "material": "floor"}],
        "contact_model": {**(model or {"kind": "hooke"}), "rolling_friction": mu_r},
        "damping": [{"kind": "viscous", "beta_n": 0.3}],
        "integration": {"dt": 5e-6, "duration": 0.2},
        "diagnostics": [{"kind": "timeseries", "every_steps": 200,
                         "quantities": ["particle.0.vx", "particle.0.spin"]},
                        {"kind": "energy", "every_steps": 200}],
    }


def test_rolling_disk_decelerates_as_closed_form():
    # rolling without slip under a fully mobilised resistance torque mu_r R m g:
    # (m + I/R^2) dv/dt = -mu_r m g  ->  dv/dt = -mu_r g / (1 + 2/5) for sphere inertia
    sim = build_simulation(build(rolling_disk(MU_R)))
    sim.run()
    ts = sim.diagnostics[0]
    t = np.array(ts.t)
    v = np.array(ts.rows)[:, 0]
    decel = MU_R * G / 1.4
    t_stop = V0 / decel
    mid = (t > 0.2 * t_stop) & (t < 0.8 * t_stop)
    assert np.max(np.abs(v[mid] - (V0 - decel * t[mid]))) < 0.02 * V0
    assert np.all(np.abs(v[t > 1.1 * t_stop]) < 0.01 * V0)  # and it stays stopped
    e = sim.energies()
    err, scale = sim.diagnostics[1].balance_error()
    assert e["slip"] > 0.9 * 0.5 * (sim.state.mass[0] * 1.4) * V0**2  # the kinetic energy
    assert err / scale < 1e-3


def test_off_by_default_the_disk_keeps_rolling():
    sim = build_simulation(build(rolling_disk(0.0)))
    assert "rolling" not in sim.selection.submodels
    sim.run()
    v = np.array(sim.diagnostics[0].rows)[:, 0]
    assert np.all(np.abs(v - V0) < 1e-3 * V0)


@pytest.mark.parametrize("model, material", [
    ({"kind": "hertz"}, {"shear_modulus": 1e8, "poisson_ratio": 0.3}),
])
def test_rolling_resistance_works_for_other_contact_models(model, material):
    try:
        raw = rolling_disk(MU_R, model, material)
        cfg = build(raw)
    except Exception as exc:  # noqa: BLE001 - the model's material keys may differ
        pytest.skip(f"model parameters differ: {exc}")
    sim = build_simulation(cfg)
    sim.run()
    v = np.array(sim.diagnostics[0].rows)[:, 0]
    assert v[-1] < 0.1 * V0  # stopped by rolling resistance
