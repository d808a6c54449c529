"""Luding's cohesive elasto-plastic model: every branch and transition, pull-off, sticking."""
from __future__ import annotations

import math

import numpy as np
import pytest
from granflow_plugins.contact import luding as lu

from granflow.analysis.analytic import luding_collision, luding_k2, luding_points, reduced_mass
from granflow.engine.layout import F_GY
from granflow.engine.simulation import Simulation
from tests.models.builders import build, pair, record

K1, K2, KC = 1e6, 5e6, 1e6  # contact values


def _c(k1=K1, k2=K2, kc=KC, f0=0.0, kp=None, phi_f=0.0):
    return np.array([k1, k2, kc, 1e6, kp if kp is not None else k2, phi_f, f0, 0.0, 0.0])


def _f(d, c, h, r_eff=0.005):
    return lu.normal_force(d, 0.0, r_eff, 1.0, c, h)


def test_branches_and_transition_points():
    c, h = _c(), np.zeros(6)
    dmax = 1e-4
    p = luding_points(K1, K2, KC, dmax)
    assert _f(0.5 * dmax, c, h)[0] == pytest.approx(K1 * 0.5 * dmax)  # loading line
    assert _f(dmax, c, h)[0] == pytest.approx(K1 * dmax)
    assert h[lu.H_DMAX] == dmax
    assert p["delta_0"] == pytest.approx(0.8 * dmax) and p["delta_min"] == pytest.approx(dmax * 4 / 6)
    assert _f(0.9 * dmax, c, h)[0] == pytest.approx(K2 * (0.9 * dmax - p["delta_0"]))  # unloading
    assert _f(p["delta_0"], c, h)[0] == pytest.approx(0.0, abs=1e-9)  # zero-force point
    f_min = _f(p["delta_min"], c, h)[0]
    assert f_min == pytest.approx(-p["f_pull"])  # the adhesive limit is reached at delta_min
    assert _f(0.9 * dmax, c, h)[0] == pytest.approx(K2 * (0.9 * dmax - p["delta_0"]))  # reload
    # past delta_min: the adhesive branch -kc delta, and delta_max follows it down
    d = 0.4 * dmax
    assert _f(d, c, h)[0] == pytest.approx(-KC * d)
    assert h[lu.H_DMAX] == pytest.approx((K2 + KC) / (K2 - K1) * d)
    # reloading from there runs up a k2 line through the point left
    d2 = 0.5 * dmax
    assert _f(d2, c, h)[0] == pytest.approx(-KC * d + K2 * (d2 - d))
    # ... until it meets the loading line again, which it then follows
    assert _f(1.5 * dmax, c, h)[0] == pytest.approx(K1 * 1.5 * dmax)
    assert h[lu.H_DMAX] == 1.5 * dmax


def test_constant_attraction_and_adhesion_aware_coulomb_limit():
    c, h = _c(f0=3.0), np.zeros(6)
    f, kn, ks, ff, u = _f(1e-4, c, h)
    assert f == pytest.approx(K1 * 1e-4 - 3.0)
    assert ff == pytest.approx(f + KC * 1e-4 + 3.0)  # force above the adhesive limit
    p = luding_points(K1, K2, KC, 1e-4, f0=3.0)
    f, kn, ks, ff, u = _f(p["delta_min"], c, h)
    assert f == pytest.approx(-p["f_pull"])
    assert ff == pytest.approx(0.0, abs=1e-9)  # on the adhesive limit: no friction left
    # tangential: the Coulomb limit is mu (f_n + kc delta + f0)
    h = np.zeros(6)
    f, kn, ks, ff, u = _f(1e-4, c, h)
    ft = lu.tangential_force(1.0, 1.0, ks, 0.5, ff, 0.0, 0.0, c, h)[0]
    assert abs(ft) == pytest.approx(0.5 * (K1 * 1e-4 + KC * 1e-4))


def test_overlap_dependent_k2():
    r_eff, phi_f, kp = 0.005, 0.01, 1e7
    dp = kp / (kp - K1) * phi_f * 2 * r_eff
    c = _c(kp=kp, phi_f=phi_f)
    for dmax in (0.1 * dp, 0.5 * dp, 2 * dp):
        h = np.zeros(6)
        _f(dmax, c, h, r_eff)
        k2 = luding_k2(K1, K2, dmax, kp, phi_f, r_eff)
        assert k2 == pytest.approx(kp if dmax >= dp else K1 + (kp - K1) * dmax / dp)
        d0 = (1 - K1 / k2) * dmax
        assert _f(0.99 * dmax, c, h, r_eff)[0] == pytest.approx(k2 * (0.99 * dmax - d0))
        assert lu.unloading_stiffness(dmax, r_eff, c) == pytest.approx(k2)
    # the adhesive-branch update is consistent with the growing k2
    h = np.zeros(6)
    _f(0.5 * dp, c, h, r_eff)
    d = 0.05 * dp
    assert _f(d, c, h, r_eff)[0] == pytest.approx(-KC * d)
    x = h[lu.H_DMAX]
    k2 = luding_k2(K1, K2, x, kp, phi_f, r_eff)
    assert k2 * (d - (1 - K1 / k2) * x) == pytest.approx(-KC * d)


def _wall_rig(mat, f0=0.0, amp=1e-4, freq=5.0, dt=1e-5):
    """A fixed ball above a floor that rises into it and retreats sinusoidally (the overlap
    follows amp sin(omega t) while in contact)."""
    return {
        "materials": {"ball": {"density": 2500.0, **mat}, "floor": dict(mat)},
        "particles": [{"x": 0.0, "y": 0.01, "radius": 0.01, "material": "ball",
                       "fix": ["vx", "vy", "spin"]}],
        "walls": [{"id": "floor", "points": [[-1.0, 0.0], [1.0, 0.0]], "material": "floor"}],
        "contact_model": {"kind": "luding", "f0": f0},
        "wall_drivers": [{"kind": "sinusoidal", "walls": ["floor"], "frequency": freq,
                          "x_peak": amp, "direction": [0.0, 1.0]}],
        "integration": {"dt": dt, "steps": int(0.75 / freq / dt)},
        "diagnostics": [{"kind": "collisions"}, {"kind": "energy", "every_steps": 1}],
    }


@pytest.mark.parametrize("f0", [0.0, 20.0])
def test_pressed_then_pulled_apart_needs_the_predicted_pull_off_force(f0):
    mat = {"friction": 0.0, "k1": 2e6, "k2": 1e7, "kc": 2e6, "ks": 0.0}  # contact: half
    sim = Simulation(build(_wall_rig(mat, f0)))
    forces, active = [], []
    for _ in range(sim.n_steps):
        sim.advance(1)
        forces.append(sim.state.frc[0, 1])  # the contact force on the fixed ball
        active.append(bool(sim.state.wpairs["act"][:1].any()))
    forces = np.array(forces)
    p = luding_points(1e6, 5e6, 1e6, 1e-4, f0)
    assert forces.max() == pytest.approx(p["f_max"], rel=0.01)
    assert -forces.min() == pytest.approx(p["f_pull"], rel=0.01)
    assert active[len(active) // 3] and not active[-1]  # in contact, then torn off


def _hanging(g_pull_fraction, f0=0.0):
    """A ball pressed onto a floor by strong gravity, settled, then pulled off by reversing
    gravity slowly: returns (pull force at the end / predicted pull-off, still in contact)."""
    mat = {"friction": 0.0, "k1": 2e5, "k2": 1e6, "kc": 2e5, "ks": 0.0}
    raw = {
        "gravity": [0.0, -1000.0],
        "materials": {"ball": {"density": 2500.0, **mat}, "floor": dict(mat)},
        "particles": [{"x": 0.0, "y": 0.01, "radius": 0.01, "material": "ball", "fix": ["spin"]}],
        "walls": [{"id": "floor", "points": [[-1.0, 0.0], [1.0, 0.0]], "material": "floor"}],
        "contact_model": {"kind": "luding", "f0": f0},
        "damping": [{"kind": "local", "alpha": 0.7}],
        "integration": {"dt": 1e-5, "steps": 10**6},
    }
    sim = Simulation(build(raw))
    st = sim.state
    sim.advance(5000)  # settle under the preload
    assert abs(st.vel[0, 1]) < 1e-4
    dmax = float(st.wpairs["hist"][0, lu.H_DMAX])
    m = float(st.mass[0])
    f_pull = luding_points(1e5, 5e5, 1e5, dmax, f0)["f_pull"]
    target = g_pull_fraction * f_pull / m
    for g in np.linspace(-1000.0, target, 200)[1:]:
        st.sim_f[F_GY] = g
        sim.advance(100)
    sim.advance(3000)
    return bool(st.wpairs["act"][0]), float(st.vel[0, 1]), float(st.wpairs["hist"][0, lu.H_DMAX])


@pytest.mark.parametrize("f0", [0.0, 0.5])
def test_cohesive_pair_at_rest_under_gravity_and_a_pull_below_the_limit_stays_together(f0):
    stays, v, _ = _hanging(0.9, f0)
    assert stays and abs(v) < 1e-3
    stays, v, _ = _hanging(1.1, f0)
    assert not stays and v > 0


V_STICK_MAT = {"k1": 1e8, "k2": 2e8, "kc": 2e7, "ks": 1e8}  # contact 5e7, 1e8, 1e7


@pytest.mark.parametrize("factor", [0.7, 1.3])
def test_slow_collisions_stick_fast_ones_rebound(factor):
    f0 = 1e4
    m = reduced_mass(*(2 * [4 / 3 * math.pi * 0.125]))
    v_stick = luding_collision(5e7, 1e8, 1e7, m, 10.0, f0)["v_stick"]
    v = factor * v_stick
    sim = Simulation(build(pair("luding", material=V_STICK_MAT, options={"f0": f0},
                                speed=0.5 * v, duration=3e-3)))
    sim.run()
    n = len(sim.diagnostics[0].records)
    if factor < 1:
        assert n == 0 and sim.state.pairs["act"].any()  # stuck: still in contact at the end
    else:
        ana = luding_collision(5e7, 1e8, 1e7, m, v, f0)
        assert n == 1
        assert record(sim)["e_n"] == pytest.approx(ana["e_n"], abs=0.01)


def test_no_restitution_when_adhesion_eats_the_elastic_energy():
    # contact k1 5e7, k2 2.5e8, kc 5e7: the unloading returns less than the adhesion takes
    mat = {"k1": 1e8, "k2": 5e8, "kc": 1e8, "ks": 1e8}
    assert luding_collision(5e7, 2.5e8, 5e7, 1.0, 1.0)["stuck"] == 1.0
    sim = Simulation(build(pair("luding", material=mat, speed=50.0, duration=3e-3)))
    sim.run()
    assert len(sim.diagnostics[0].records) == 0


@pytest.mark.parametrize("options, mat", [
    ({}, {"k1": 1e8, "k2": 2e8, "kc": 2e7, "ks": 1e8}),
    ({"phi_f": 0.005}, {"k1": 1e8, "k2": 2e8, "kc": 2e7, "ks": 1e8, "kp": 4e8}),
])
def test_rebound_matches_closed_form(options, mat):
    sim = Simulation(build(pair("luding", material=mat, options=options, dt=5e-7)))
    sim.run()
    rec = record(sim)
    m = reduced_mass(*sim.state.mass)
    ana = luding_collision(5e7, 1e8, 1e7, m, 100.0, kp=2e8 if options else None,
                           phi_f=options.get("phi_f"), r_eff=0.25)
    assert rec["e_n"] == pytest.approx(ana["e_n"], rel=0.01)
    assert rec["t_c"] == pytest.approx(ana["t_c"], rel=0.01)
    err, scale = sim.diagnostics[1].balance_error()
    assert err / scale < 2e-4
