"""Luding's cohesive elasto-plastic model: every branch and transition, pull-off, sticking."""
from __future__ import annotations

import math

import numpy as np
import pytest
from granflow_plugins.contact import luding as lu

from granflow.analysis.analytic import (
    luding_collision,
    luding_k2,
    luding_loop_area,
    luding_plastic_limit,
    luding_points,
    reduced_mass,
)
from granflow.engine.constants import F_GY
from granflow.experiment import build_simulation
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
    """Below the plastic-flow limit delta* (beyond it: test_loop_beyond_plastic_limit)."""
    r_eff, phi_f, kp = 0.005, 0.01, 1e7
    dp = kp / (kp - K1) * phi_f * 2 * r_eff
    c = _c(kp=kp, phi_f=phi_f)
    for dmax in (0.1 * dp, 0.5 * dp, 0.999 * dp):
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
    sim = build_simulation(build(_wall_rig(mat, f0)))
    forces, active = [], []
    for _ in range(sim.n_steps):
        sim.advance(1)
        forces.append(sim.state.frc[0, 1])  # the contact force on the fixed ball
        active.append(bool(sim.state.wpairs.act[:1].any()))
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
    sim = build_simulation(build(raw))
    st = sim.state
    dmax_col = [h.name for h in sim.history_columns].index("delta_max")  # the normal slot's
    sim.advance(5000)  # settle under the preload
    assert abs(st.vel[0, 1]) < 1e-4
    dmax = float(st.wpairs.hist[0, dmax_col])
    m = float(st.mass[0])
    f_pull = luding_points(1e5, 5e5, 1e5, dmax, f0)["f_pull"]
    target = g_pull_fraction * f_pull / m
    for g in np.linspace(-1000.0, target, 200)[1:]:
        st.sim_f[F_GY] = g
        sim.advance(100)
    sim.advance(3000)
    return bool(st.wpairs.act[0]), float(st.vel[0, 1]), float(st.wpairs.hist[0, dmax_col])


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
    sim = build_simulation(build(pair("luding", material=V_STICK_MAT, options={"f0": f0},
                                speed=0.5 * v, duration=3e-3)))
    sim.run()
    n = len(sim.diagnostics[0].records)
    if factor < 1:
        assert n == 0 and sim.state.pairs.act.any()  # stuck: still in contact at the end
    else:
        ana = luding_collision(5e7, 1e8, 1e7, m, v, f0)
        assert n == 1
        assert record(sim)["e_n"] == pytest.approx(ana["e_n"], abs=0.01)


def test_no_restitution_when_adhesion_eats_the_elastic_energy():
    # contact k1 5e7, k2 2.5e8, kc 5e7: the unloading returns less than the adhesion takes
    mat = {"k1": 1e8, "k2": 5e8, "kc": 1e8, "ks": 1e8}
    assert luding_collision(5e7, 2.5e8, 5e7, 1.0, 1.0)["stuck"] == 1.0
    sim = build_simulation(build(pair("luding", material=mat, speed=50.0, duration=3e-3)))
    sim.run()
    assert len(sim.diagnostics[0].records) == 0


@pytest.mark.parametrize("options, mat", [
    ({}, {"k1": 1e8, "k2": 2e8, "kc": 2e7, "ks": 1e8}),
    ({"phi_f": 0.005}, {"k1": 1e8, "k2": 2e8, "kc": 2e7, "ks": 1e8, "kp": 4e8}),
])
def test_rebound_matches_closed_form(options, mat):
    sim = build_simulation(build(pair("luding", material=mat, options=options, dt=5e-7)))
    sim.run()
    rec = record(sim)
    m = reduced_mass(*sim.state.mass)
    ana = luding_collision(5e7, 1e8, 1e7, m, 100.0, kp=2e8 if options else None,
                           phi_f=options.get("phi_f"), r_eff=0.25)
    if options:  # the impact goes past the plastic-flow limit: the kp regime is exercised
        assert ana["delta_max"] > 1.5 * luding_plastic_limit(5e7, 2e8, options["phi_f"], 0.25)
    assert rec["e_n"] == pytest.approx(ana["e_n"], rel=0.01)
    assert rec["t_c"] == pytest.approx(ana["t_c"], rel=0.01)
    err, scale = sim.diagnostics[1].balance_error()
    assert err / scale < 2e-4


# -- beyond the plastic-flow limit delta* (phi_f set) -------------------------------------------
R_EFF_P, PHI_F, KP = 0.005, 0.01, 1e7  # contact values: delta* = kp/(kp - k1) phi_f 2 R_eff


def _beyond(f0=0.0):
    """Coefficients and the closed-form points of the kp regime: (c, delta*, delta_0*,
    delta_min*)."""
    dstar = KP / (KP - K1) * PHI_F * 2 * R_EFF_P
    d0s = (1 - K1 / KP) * dstar  # = phi_f 2 R_eff
    return _c(kp=KP, phi_f=PHI_F, f0=f0), dstar, d0s, KP * d0s / (KP + KC)


def _path(points, n=4000):
    """Overlaps (m) along straight segments through ``points`` (the points included)."""
    out = [np.array([points[0]])]
    for a, b in zip(points[:-1], points[1:], strict=True):
        out.append(np.linspace(a, b, n + 1)[1:])
    return np.concatenate(out)


def _drive(c, deltas, r_eff=R_EFF_P):
    """The whole-law normal_force along ``deltas`` from a fresh contact: per sample the force,
    the strain energy U and the loss it booked (history column H_DISS), and the history."""
    h = np.zeros(6)
    rows = np.zeros((len(deltas), 3))
    for k, d in enumerate(deltas):
        h[lu.H_DISS] = 0.0
        f, _kn, _ks, _ff, u = _f(d, c, h, r_eff)
        rows[k] = f, u, h[lu.H_DISS]
    return rows, h


@pytest.mark.parametrize("f0", [0.0, 3.0])
def test_loop_beyond_plastic_limit(f0):
    """A load-unload-reload loop with delta_max beyond delta*, against the closed form.

    Derivation. Loading runs on k1 delta while delta < delta*, and k2(delta_max) reaches kp
    at delta_max = delta*. The kp line through the loading point (delta*, k1 delta*) is
    f = kp (delta - delta_0*), delta_0* = delta* - k1 delta*/kp = (1 - k1/kp) delta*
    (= phi_f 2 R_eff). Beyond delta* it lies above the loading line,
    kp (delta - delta_0*) - k1 delta = (kp - k1)(delta - delta*) > 0, so the contact loads
    and unloads elastically on it (Luding 2008; Yade caps delta_0 the same way):

        peak force              f_max  = kp (delta_max - delta_0*) - f0
        zero hysteretic force   at delta_0*           (f_n = -f0 there)
        adhesive turning point  kp (delta - delta_0*) = -kc delta:
                                delta_min* = kp delta_0* / (kp + kc)
        pull-off force          f_pull = kc delta_min* + f0

    none of which depends on delta_max >= delta*. Reloading from delta_min* climbs the same
    line (no loss), also past the old delta_max. The loss of the full loop (separation ->
    delta_max -> separation; the f0 work cancels) is the loading work minus what the
    unloading path gives back,
        W_in  = 1/2 k1 delta*^2 + 1/2 kp ((delta_max - delta_0*)^2 - (delta* - delta_0*)^2)
        W_out = 1/2 kp ((delta_max - delta_0*)^2 - (delta_min* - delta_0*)^2)
                - 1/2 kc delta_min*^2,
    i.e. the loss at delta_max = delta* (luding_loop_area).

    Tolerances: forces to 1e-12 relative (straight-line arithmetic); the kinks delta* and
    delta_min* are samples of the path, so the per-step trapezoid is exact and the booked loss
    matches the area to 1e-9 relative (rounding); on the kp line every step's loss is below
    1e-12 of the loop's."""
    c, dstar, d0s, dmins = _beyond(f0)
    f_pull = KC * dmins + f0
    end = 1e-9 * dstar  # the last overlap before separation (U there is O(kc end^2 + f0 end))
    pts = [0.0, dstar, 2 * dstar, d0s, dmins, 1.5 * dstar, 2.5 * dstar, dmins, 0.5 * dmins, end]
    deltas = _path(pts)
    rows, h = _drive(c, deltas)
    n = 4000
    at = {name: k * n for k, name in enumerate(
        ["start", "dstar", "dmax", "d0", "dmin", "reload", "dmax2", "dmin2", "adh", "end"])}
    f = rows[:, 0]
    scale = KP * 2.5 * dstar
    assert f[at["dstar"]] == pytest.approx(K1 * dstar - f0, rel=1e-12)
    assert f[at["dmax"]] == pytest.approx(KP * (2 * dstar - d0s) - f0, rel=1e-12)
    assert f[at["d0"]] == pytest.approx(-f0, abs=1e-12 * scale)
    assert f[at["dmin"]] == pytest.approx(-f_pull, rel=1e-12)
    assert f[at["reload"]] == pytest.approx(KP * (1.5 * dstar - d0s) - f0, rel=1e-12)
    assert f[at["dmax2"]] == pytest.approx(KP * (2.5 * dstar - d0s) - f0, rel=1e-12)
    assert f[at["dmin2"]] == pytest.approx(-f_pull, rel=1e-12)
    assert f[at["adh"]] == pytest.approx(-KC * 0.5 * dmins - f0, rel=1e-12)
    assert f.min() == pytest.approx(-f_pull, rel=1e-12)  # the pull-off force is the largest pull
    # the closed-form helper says the same
    p = luding_points(K1, K2, KC, 2 * dstar, f0, kp=KP, phi_f=PHI_F, r_eff=R_EFF_P)
    assert (p["f_max"], p["delta_0"], p["delta_min"], p["f_pull"]) == pytest.approx(
        (KP * (2 * dstar - d0s) - f0, d0s, dmins, f_pull), rel=1e-12)
    # strain energy on the kp line: the work given back down the line and the adhesive branch
    d = deltas[at["reload"]]
    u_kp = 0.5 * KP * ((d - d0s) ** 2 - (dmins - d0s) ** 2) - 0.5 * KC * dmins**2 - f0 * d
    assert rows[at["reload"], 1] == pytest.approx(u_kp, rel=1e-12)
    # losses: all on the k1 loading line up to delta* and on the adhesive branch, none on kp
    area = 0.5 * K1 * dstar**2 - 0.5 * KP * (dstar - d0s) ** 2 + 0.5 * KP * (dmins - d0s) ** 2 \
        + 0.5 * KC * dmins**2
    assert area > 0.0
    elastic = slice(at["dstar"] + 1, at["dmin2"] + 1)
    assert np.max(np.abs(rows[elastic, 2])) < 1e-12 * area
    assert float(np.sum(rows[:, 2])) == pytest.approx(area, rel=1e-9)
    assert luding_loop_area(K1, K2, KC, 2.5 * dstar, kp=KP, phi_f=PHI_F, r_eff=R_EFF_P) == \
        pytest.approx(area, rel=1e-12)


def _old_force(delta, h, k1, k2c, kc, kp, phi_f, r_eff, f0):
    """The force law as it was before the plastic-limit correction (loading on k1 whatever
    delta_max, delta_0 = (1 - k1/k2) delta_max uncapped), in plain Python; h = [delta_max]."""
    def k2_of(dmax):
        if phi_f <= 0.0:
            return k2c
        dp = kp / (kp - k1) * phi_f * 2 * r_eff
        return kp if dmax >= dp else k1 + (kp - k1) * dmax / dp

    if delta >= h[0]:
        h[0] = delta
        return k1 * delta - f0
    k2 = k2_of(h[0])
    fh = k2 * (delta - (1 - k1 / k2) * h[0])
    if fh < -kc * delta:
        fh = -kc * delta
        if phi_f <= 0.0:
            h[0] = (k2c + kc) * delta / (k2c - k1)
        else:  # the k2(x) line through (delta, -kc delta), x < delta*: a x^2 - a delta x
            a = (kp - k1) / (kp / (kp - k1) * phi_f * 2 * r_eff)  # - (k1 + kc) delta = 0
            h[0] = 0.5 * (a * delta + math.sqrt((a * delta) ** 2 + 4 * a * (k1 + kc) * delta)) / a
    return fh - f0


@pytest.mark.parametrize("phi_f", [0.0, PHI_F])
def test_below_plastic_limit_as_before(phi_f):
    """Without phi_f at any overlap, and with phi_f while delta_max < delta*, both kernels
    (whole law and normal slot) give the pre-correction forces (to 1e-12 relative)."""
    from granflow_plugins.normal.luding import LudingNormal

    from granflow.abi import G_DELTA, G_R_EFF, N_G, N_O, O_FN

    f0 = 2.0
    dstar = KP / (KP - K1) * PHI_F * 2 * R_EFF_P
    top = 0.95 * dstar if phi_f else 40 * dstar  # no delta* without phi_f: go far
    deltas = _path([0.0, 0.5 * top, 0.2 * top, 0.9 * top, 0.1 * top, 0.3 * top, top,
                    0.05 * top, 1e-3 * top], n=500)
    c = _c(kp=KP, phi_f=phi_f, f0=f0)
    c_slot = c[[0, 1, 2, 4, 5, 6]]  # k1, k2, kc, kp, phi_f, f0
    h_old, h_law, h_slot = [0.0], np.zeros(6), np.zeros(len(LudingNormal.history))
    g = np.zeros(N_G)
    g[G_R_EFF] = R_EFF_P
    old, law, slot = [], [], []
    for d in deltas[1:]:
        old.append(_old_force(d, h_old, K1, K2, KC, KP, phi_f, R_EFF_P, f0))
        law.append(_f(d, c, h_law)[0])
        g[G_DELTA] = d
        out = np.zeros(N_O)
        LudingNormal.kernel(g, c_slot, h_slot, out)
        slot.append(out[O_FN])
    old = np.array(old)
    assert old.min() < -f0 and old.max() > 0.0  # the path pulls and pushes
    scale = np.max(np.abs(old))
    np.testing.assert_allclose(law, old, rtol=1e-12, atol=1e-12 * scale)
    np.testing.assert_allclose(slot, old, rtol=1e-12, atol=1e-12 * scale)


@pytest.mark.parametrize("f0", [0.0, 20.0])
def test_pressed_beyond_plastic_limit_then_pulled_apart(f0):
    """The engine's wall rig pressed to 1e-4 m, beyond delta* = 4.29e-5 m (ball-wall:
    R_eff = R_ball): peak force kp (delta_max - delta_0*) - f0 and pull-off
    kc delta_min* + f0 of the kp line (1 %, the sinusoid's sampling), not the k1 values."""
    mat = {"friction": 0.0, "k1": 2e6, "k2": 1e7, "kc": 2e6, "ks": 0.0, "kp": 3e7}
    raw = _wall_rig(mat, f0)
    raw["contact_model"]["phi_f"] = 0.002
    sim = build_simulation(build(raw))
    forces = []
    for _ in range(sim.n_steps):
        sim.advance(1)
        forces.append(sim.state.frc[0, 1])
    forces = np.array(forces)
    k1, kc, kp, r_eff = 1e6, 1e6, 1.5e7, 0.01
    dstar = kp / (kp - k1) * 0.002 * 2 * r_eff
    d0s = (1 - k1 / kp) * dstar
    dmins = kp * d0s / (kp + kc)
    assert dstar < 0.5e-4
    assert forces.max() == pytest.approx(kp * (1e-4 - d0s) - f0, rel=0.01)
    assert -forces.min() == pytest.approx(kc * dmins + f0, rel=0.01)
