"""Hertz (PFC simplified Hertz-Mindlin): undamped e_n = 1 and the classical contact time."""
from __future__ import annotations

import math

import numpy as np
import pytest
from granflow_plugins.contact import hertz

from granflow.analysis.analytic import hertz_contact_time, pfc_hertz_constants, reduced_mass
from granflow.experiment import build_simulation
from tests.models.builders import build, pair, record

G, NU = 1e9, 0.3


@pytest.mark.parametrize("r2", [0.5, 0.3])
def test_undamped_restitution_and_contact_time(r2):
    sim = build_simulation(build(pair("hertz", r2=r2, dt=5e-7)))
    sim.run()
    rec = record(sim)
    m = reduced_mass(*sim.state.mass)
    r_tilde = 2 * 0.5 * r2 / (0.5 + r2)
    c = pfc_hertz_constants(G, NU, r_tilde)  # E* = G/(1 - nu), R* = R~/2
    t_c = hertz_contact_time(c["E_star"], c["R_star"], m, 100.0)
    assert abs(rec["e_n"] - 1.0) <= 1e-3
    assert rec["t_c"] == pytest.approx(t_c, rel=0.02)


def test_ball_wall_uses_ball_radius():
    raw = pair("hertz", dt=5e-7)
    raw["particles"] = [dict(raw["particles"][0], x=-0.5005, y=0.0)]
    raw["materials"]["wall"] = {"shear_modulus": 1.0, "poisson_ratio": 0.0}  # ignored: rigid wall
    raw["walls"] = [{"id": "w", "points": [[0.0, -2.0], [0.0, 2.0]], "material": "wall"}]
    sim = build_simulation(build(raw))
    sim.run()
    rec = record(sim)
    c = pfc_hertz_constants(G, NU, 0.5)  # R~ = R_ball for ball-wall
    t_c = hertz_contact_time(c["E_star"], c["R_star"], sim.state.mass[0], 50.0)
    assert abs(rec["e_n"] - 1.0) <= 1e-3
    assert rec["t_c"] == pytest.approx(t_c, rel=0.02)


def test_force_law_and_stiffnesses_match_thesis_equations():
    c = hertz.Hertz.pack(hertz.HertzParams(), hertz.HertzMaterial(shear_modulus=G, poisson_ratio=NU),
                         hertz.HertzMaterial(shear_modulus=3 * G, poisson_ratio=0.1), False)
    r1, r2 = 0.4, 0.6
    r_eff = r1 * r2 / (r1 + r2)
    delta = 1e-4
    fn, kn, ks, ff, u = hertz.normal_force(delta, 0.0, r_eff, 1.0, c, np.zeros(1))
    g, nu, rt = 2 * G, 0.2, 2 * r1 * r2 / (r1 + r2)  # <G>, <nu>, R~ (thesis Eqs. 4.14-4.16)
    k_secant = 2 * g * math.sqrt(2 * rt) / (3 * (1 - nu)) * math.sqrt(delta)  # Eq. 4.13
    assert fn == pytest.approx(k_secant * delta, rel=1e-12)
    assert kn == pytest.approx(1.5 * k_secant, rel=1e-12)  # tangent stiffness for dashpots
    assert ks == pytest.approx(2 * (g * g * 3 * (1 - nu) * rt) ** (1 / 3) / (2 - nu) * fn ** (1 / 3),
                               rel=1e-12)  # Eq. 4.63
    assert u == pytest.approx(0.4 * k_secant * delta**2, rel=1e-12)
    assert hertz.normal_force(-1e-6, 0.0, r_eff, 1.0, c, np.zeros(1))[0] == 0.0
