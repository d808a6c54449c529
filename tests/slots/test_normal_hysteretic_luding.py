"""Normal-slot ports of the history-dependent laws (hysteretic, luding) against the legacy
whole-law plugins (still the short form's schemas): same force along a
load-unload-reload-pull-off path, exact energy bookkeeping over a closed loop,
symmetric mixing, and parameter validation.

The kernels are driven directly (no engine): the overlap delta(t) is a piecewise-linear path
through the listed turning points, sampled finely, and each sample is one kernel call."""
from __future__ import annotations

import math

import numpy as np
import pytest
from granflow_plugins.contact.hysteretic import Hysteretic  # the legacy whole-law plugins
from granflow_plugins.contact.luding import Luding
from granflow_plugins.normal.hysteretic import HystereticNormal
from granflow_plugins.normal.luding import LudingNormal
from pydantic import ValidationError

from granflow.abi import (
    ABI_VERSION,
    G_DELTA,
    G_DIM,
    G_DT,
    G_FRESH,
    G_M_EFF,
    G_R_EFF,
    G_VN,
    N_G,
    N_O,
    O_FN,
    O_FN_CRIT,
    O_KN,
    O_U,
    O_W_NORMAL,
)
from granflow.plugin_api.registry import contract_violations

R_EFF = 5e-3   # m
M_EFF = 1e-2   # kg
DT = 1e-6      # s (only used to give G_VN a consistent value)
H_DISS = 5     # legacy history column of the step's normal-law loss (granflow.laws.hysteresis)


def path(points, n=2000):
    """delta samples (m) along straight segments through ``points``, the points included."""
    out = [np.array([points[0]])]
    for a, b in zip(points[:-1], points[1:], strict=True):
        out.append(np.linspace(a, b, n + 1)[1:])
    return np.concatenate(out)


def drive_new(sub, coeff, deltas):
    """Run the slot kernel along ``deltas``; one out vector per sample."""
    h = np.array([col.initial for col in sub.history])
    g = np.zeros(N_G)
    g[G_R_EFF] = R_EFF
    g[G_M_EFF] = M_EFF
    g[G_DT] = DT
    g[G_DIM] = 2.0
    outs = np.zeros((len(deltas), N_O))
    prev = 0.0
    for k, d in enumerate(deltas):
        g[G_DELTA] = d
        g[G_VN] = (d - prev) / DT
        g[G_FRESH] = 1.0 if k == 0 else 0.0
        out = np.zeros(N_O)
        sub.kernel(g, coeff, h, out)
        outs[k] = out
        prev = d
    return outs


def drive_legacy(model, coeff, deltas):
    """Run the legacy normal_force along ``deltas``: rows (fn, kn, fn_friction, u, loss)."""
    h = np.array([f.initial for f in model.history])
    rows = np.zeros((len(deltas), 5))
    prev = 0.0
    for k, d in enumerate(deltas):
        h[H_DISS] = 0.0
        fn, kn, _ks, ffric, u = model.normal_force(d, (d - prev) / DT, R_EFF, M_EFF, coeff, h)
        rows[k] = fn, kn, ffric, u, h[H_DISS]
        prev = d
    return rows


def loop_work(deltas, fn, f_entry):
    """Trapezoidal work done on the contact, sum 1/2 (F_a + F_b)(delta_b - delta_a) (J). The
    path starts at delta = 0, where the law's force is f_entry (its value at 0+)."""
    f = fn.copy()
    assert deltas[0] == 0.0
    f[0] = f_entry
    return float(np.sum(0.5 * (f[1:] + f[:-1]) * np.diff(deltas)))


# -- the two laws, each as (new class, legacy class, new material dicts, params) -------------

HYS_A = {"kn_load": 1.0e6, "kn_unload": 2.0e6}
HYS_B = {"hys_knm": 1.5e6, "hys_dampn": 0.7}
# turning points (m): load, unload on the k_u line, reload past delta_max, unload through
# delta_0 into tension, reload, pull off to separation
HYS_PATH = [0.0, 1.0e-3, 0.7e-3, 1.3e-3, 0.2e-3, 0.5e-3, 0.1e-3, -2.0e-5]

LUD_A = {"k1": 1.0e5, "k2": 5.0e5, "kc": 1.0e5}
LUD_B = {"k1": 2.0e5, "k2": 6.0e5, "kc": 5.0e4, "kp": 9.0e5}
# load, unload on the k2 line, reload past delta_max, unload past delta_min onto the adhesive
# branch (delta_max lowered), reload from it, unload onto it again, pull off to separation
LUD_PATH = [0.0, 1.0e-3, 0.85e-3, 1.3e-3, 0.5e-3, 0.7e-3, 0.3e-3, -2.0e-5]

CASES = {
    "hysteretic-tension": (HystereticNormal, Hysteretic, HYS_A, HYS_B, {}, HYS_PATH),
    "hysteretic-notension": (HystereticNormal, Hysteretic, HYS_A, HYS_B, {"notension": True},
                             HYS_PATH),
    "luding": (LudingNormal, Luding, LUD_A, LUD_B, {}, LUD_PATH),
    "luding-f0": (LudingNormal, Luding, LUD_A, LUD_B, {"f0": 0.02}, LUD_PATH),
    # plastic-flow limit delta* = kp/(kp - k1) phi_f 2 R_eff = 1.009e-3 m: k2 grows along the
    # first loading (to 1e-3 m), the reload to 1.3e-3 m passes delta* onto the elastic kp line
    "luding-phi_f": (LudingNormal, Luding, LUD_A, LUD_B, {"phi_f": 0.08, "f0": 0.01},
                     LUD_PATH),
}


def packed(case, wall=False, cases=CASES):
    sub, legacy, a, b, params, _ = cases[case]
    p_new = sub.Params(**params)
    c_new = sub.pack(p_new, sub.MaterialParams(**a), sub.MaterialParams(**b), wall)
    if legacy is None:
        return c_new, None
    p_old = legacy.Params(**params)
    c_old = legacy.pack(p_old, legacy.MaterialParams(**a, ks=1e6),
                        legacy.MaterialParams(**b, ks=2e6), wall)
    return c_new, c_old


def f_entry(case):
    return -CASES[case][4].get("f0", 0.0)


@pytest.mark.parametrize("case", list(CASES))
def test_matches_legacy_normal_force(case):
    sub, legacy, *_, pts = CASES[case]
    c_new, c_old = packed(case)
    deltas = path(pts)
    new = drive_new(sub, c_new, deltas)
    old = drive_legacy(legacy, c_old, deltas)
    scale = np.max(np.abs(old[:, 0]))
    assert scale > 0.0
    np.testing.assert_allclose(new[:, O_FN], old[:, 0], rtol=1e-12, atol=1e-12 * scale)
    np.testing.assert_allclose(new[:, O_KN], old[:, 1], rtol=1e-12)
    # the ABI wants O_FN_CRIT >= 0: the legacy hysteretic hands a pulling force through, and
    # the Coulomb limit it fed clamps it at 0 (mu * max(fn, 0)); the port clamps it here
    np.testing.assert_allclose(new[:, O_FN_CRIT], np.maximum(old[:, 2], 0.0), rtol=1e-12,
                               atol=1e-12 * scale)
    assert np.all(new[:, O_FN_CRIT] >= 0.0)
    u_scale = np.max(np.abs(old[:, 3]))
    np.testing.assert_allclose(new[:, O_U], old[:, 3], rtol=1e-12, atol=1e-12 * u_scale)
    # per-step loss: as the legacy booked it, wherever the legacy law was evaluated (delta > 0)
    inside = deltas > 0.0
    np.testing.assert_allclose(new[inside, O_W_NORMAL], old[inside, 4], rtol=1e-9,
                               atol=1e-12 * u_scale)
    # the path really visits the branches it is meant to
    fn = new[:, O_FN]
    if case != "hysteretic-notension":
        assert fn.min() < -1e-3 * scale  # pulls
    else:
        assert fn.min() == 0.0


@pytest.mark.parametrize("case", list(CASES))
def test_closed_loop_energy(case):
    sub, *_, pts = CASES[case]
    c_new, _ = packed(case)
    deltas = path(pts)
    new = drive_new(sub, c_new, deltas)
    assert deltas[-1] <= 0.0
    work = loop_work(deltas, new[:, O_FN], f_entry(case))
    assert work > 0.0  # a hysteretic / plastic loop dissipates
    booked = float(np.sum(new[:, O_W_NORMAL]))
    assert booked == pytest.approx(work, rel=1e-9)
    # stored energy: 0 once separated, and going to 0 continuously at separation
    out = deltas <= 0.0
    out[0] = False
    assert np.all(new[out, O_U] == 0.0)
    last = np.nonzero(deltas > 0.0)[0][-1]
    # |U| <= |F| delta + 1/2 k delta^2 near delta = 0 on every branch of both laws
    bound = abs(new[last, O_FN]) * deltas[last] + 0.5 * np.max(c_new[:2]) * deltas[last] ** 2
    assert abs(new[last, O_U]) <= 1.0001 * bound + 1e-15
    # no loss where the law is elastic: the second segment of both paths (from the first
    # delta_max back down, staying above delta_0 / delta_min) is a pure k_u / k2 line
    n = (len(deltas) - 1) // (len(pts) - 1)
    assert np.max(np.abs(new[n + 1:2 * n + 1, O_W_NORMAL])) < 1e-12 * work
    # while loading it is lost step by step (the loading line lies above every return line)
    assert np.all(new[2:n + 1, O_W_NORMAL] > 0.0)


def test_second_contact_starts_fresh():
    """The kernel resets its history on separation, so a second identical contact repeats
    the first exactly (the legacy plugin relied on the engine for that reset)."""
    for case in ("hysteretic-tension", "luding-f0"):
        sub, *_, pts = CASES[case]
        c_new, _ = packed(case)
        deltas = path(pts, n=300)
        once = drive_new(sub, c_new, deltas)
        twice = drive_new(sub, c_new, np.concatenate([deltas, deltas]))
        np.testing.assert_array_equal(twice[len(deltas):], once)


def test_hysteretic_loop_area_closed_form():
    """One load-unload cycle to separation loses the closed-form loop area."""
    from granflow.analysis.analytic import hysteretic_loop_area

    for notension in (True, False):
        c = HystereticNormal.pack(HystereticNormal.Params(notension=notension),
                                  HystereticNormal.MaterialParams(**HYS_A),
                                  HystereticNormal.MaterialParams(**HYS_A), False)
        dmax = 1e-3
        new = drive_new(HystereticNormal, c, path([0.0, dmax, -1e-9], n=20000))
        area = hysteretic_loop_area(c[0], c[1], dmax, not notension)
        # the tension case ends with a force jump at delta = 0: the trapezoid of the last
        # step takes half of it, an error ~ k_u delta_0 * step
        assert float(np.sum(new[:, O_W_NORMAL])) == pytest.approx(area, rel=1e-4)


@pytest.mark.parametrize("case", list(CASES))
@pytest.mark.parametrize("wall", [False, True])
def test_pack_symmetric(case, wall):
    sub, _legacy, a, b, params, _ = CASES[case]
    p = sub.Params(**params)
    ma, mb = sub.MaterialParams(**a), sub.MaterialParams(**b)
    ab = sub.pack(p, ma, mb, wall)
    ba = sub.pack(p, mb, ma, wall)
    np.testing.assert_array_equal(ab, ba)
    assert ab.dtype == np.float64 and ab.ndim == 1
    assert len(sub.pack(p, ma, ma, wall)) == len(ab)


@pytest.mark.parametrize("case", list(CASES))
@pytest.mark.parametrize("wall", [False, True])
def test_pack_as_legacy(case, wall):
    """The same normal coefficients as the legacy pack (which also held ks and tangential
    switches)."""
    sub = CASES[case][0]
    c_new, c_old = packed(case, wall)
    if sub is HystereticNormal:
        np.testing.assert_array_equal(c_new, c_old[[0, 1, 3]])
    else:
        np.testing.assert_array_equal(c_new, c_old[[0, 1, 2, 4, 5, 6]])


def test_itasca_parameterisation_equals_direct():
    m = HystereticNormal.MaterialParams
    kl, ku = m(hys_knm=1.5e6, hys_dampn=0.5).stiffnesses()
    assert (kl, ku) == pytest.approx((1.0e6, 2.0e6), rel=1e-15)
    p = HystereticNormal.Params()
    np.testing.assert_allclose(
        HystereticNormal.pack(p, m(hys_knm=1.5e6, hys_dampn=0.5), m(**HYS_A), False),
        HystereticNormal.pack(p, m(**HYS_A), m(**HYS_A), False), rtol=1e-15)


def _loc_of(exc: ValidationError) -> tuple:
    return tuple(exc.errors()[0]["loc"])


@pytest.mark.parametrize("sub, bad, field", [
    (LudingNormal, {"k1": 2e5, "k2": 1e5, "kc": 0.0}, "k2"),
    (LudingNormal, {"k1": 2e5, "k2": 3e5, "kc": 0.0, "kp": 1e5}, "kp"),
    (LudingNormal, {"k1": 1e5, "k2": 3e5, "kc": -1.0}, "kc"),
    (LudingNormal, {"k1": 0.0, "k2": 3e5, "kc": 0.0}, "k1"),
    (LudingNormal, {"k1": 1e5, "k2": 3e5, "kc": 0.0, "ks": 1e5}, "ks"),  # tangential key
    (HystereticNormal, {"kn_load": 2e6, "kn_unload": 1e6}, "kn_unload"),
    (HystereticNormal, {"hys_knm": 1e6, "hys_dampn": 1.5}, "hys_dampn"),
    (HystereticNormal, {"kn_load": float("nan"), "kn_unload": 1e6}, "kn_load"),
    (HystereticNormal, {"kn_load": 1e6, "kn_unload": 2e6, "ks": 1e6}, "ks"),
])
def test_invalid_material_names_the_field(sub, bad, field):
    with pytest.raises(ValidationError) as exc:
        sub.MaterialParams(**bad)
    assert _loc_of(exc.value) == (field,)
    assert field in str(exc.value)


@pytest.mark.parametrize("bad", [
    {"kn_load": 1e6},
    {"kn_load": 1e6, "kn_unload": 2e6, "hys_dampn": 0.5},
    {},
])
def test_hysteretic_needs_one_complete_parameterisation(bad):
    with pytest.raises(ValidationError, match="give either|must be given together"):
        HystereticNormal.MaterialParams(**bad)


@pytest.mark.parametrize("sub, bad, field", [
    (LudingNormal, {"f0": -1.0}, "f0"),
    (LudingNormal, {"phi_f": 0.0}, "phi_f"),
    (LudingNormal, {"kind": "hooke"}, "kind"),
    (LudingNormal, {"ks": 1.0}, "ks"),
    (HystereticNormal, {"coulomb_with_dashpot": True}, "coulomb_with_dashpot"),
    (HystereticNormal, {"kind": "luding"}, "kind"),
])
def test_invalid_params_name_the_field(sub, bad, field):
    with pytest.raises(ValidationError) as exc:
        sub.Params(**bad)
    assert _loc_of(exc.value) == (field,)


@pytest.mark.parametrize("sub", [HystereticNormal, LudingNormal])
def test_declarations(sub):
    assert contract_violations("submodel", sub) == []
    assert sub.slot == "normal" and sub.abi_version == ABI_VERSION
    assert sub.key() == f"normal.{sub.name}"
    assert "cohesive" in sub.flags
    assert [col.name for col in sub.history][0] == "delta_max"
    assert all(col.on_swap == 1.0 for col in sub.history)
    assert sub.references
    c = sub.pack(sub.Params(), sub.MaterialParams(**(HYS_A if sub is HystereticNormal else LUD_A)),
                 sub.MaterialParams(**(HYS_B if sub is HystereticNormal else LUD_B)), False)
    assert sub.interaction_range(c) == 0.0
    dt = sub.timestep_hint(c, M_EFF, R_EFF)
    k_max = c[1] if sub is HystereticNormal else max(c[0], c[1], c[2])
    assert dt == pytest.approx(2.0 * math.pi * math.sqrt(M_EFF / k_max) / 50.0)


# a weakly adhesive Luding pair that rebounds (the LUD_A/LUD_B pair sticks: e^2 < 0)
CASES_REBOUND = {**CASES, "luding-rebound": (
    LudingNormal, Luding, {**LUD_A, "kc": 1e4}, {**LUD_B, "kc": 1e4}, {"f0": 0.01}, LUD_PATH)}


@pytest.mark.parametrize("case", list(CASES_REBOUND))
def test_analytic_collision_as_legacy(case):
    sub, legacy, *_ = CASES_REBOUND[case]
    c_new, c_old = packed(case, cases=CASES_REBOUND)
    declared = [sub.analytic_collision(c_new, M_EFF, R_EFF, v) for v in (0.05, 0.5)]
    assert declared == [legacy.analytic_collision(c_old, M_EFF, R_EFF, v) for v in (0.05, 0.5)]


@pytest.mark.parametrize("case", [c for c in CASES_REBOUND if c not in ("luding", "luding-f0")])
def test_analytic_collision_of_a_rebounding_pair_loses_energy(case):
    """Declared for every pair that rebounds (the "luding" and "luding-f0" pairs stick:
    nothing declared), with 0 < e_n < 1."""
    sub = CASES_REBOUND[case][0]
    c_new, _ = packed(case, cases=CASES_REBOUND)
    declared = [sub.analytic_collision(c_new, M_EFF, R_EFF, v) for v in (0.05, 0.5)]
    assert all(d is not None and 0.0 < d["e_n"] < 1.0 for d in declared)


@pytest.mark.parametrize("f0", [0.0, 0.02])
def test_luding_loop_beyond_plastic_limit(f0):
    """The slot kernel on a loop with delta_max = 2 delta*, against the closed form (the
    derivation is in tests/models/test_luding.py::test_loop_beyond_plastic_limit): on the kp
    line f_n = kp (delta - delta_0*) - f0 with delta_0* = (1 - k1/kp) delta*, the pull-off
    force kc delta_min* + f0 with delta_min* = kp delta_0*/(kp + kc), O_U the work given back
    down the kp line and the adhesive branch, no O_W_NORMAL on the kp line (unloading and
    reloading past the old delta_max), and the loop's O_W_NORMAL = the closed-form area
    (luding_loop_area) to 1e-9 (the kinks are samples of the path, so each step's trapezoid
    is exact; forces and U to 1e-12). The path stops just short of separation."""
    from granflow.analysis.analytic import luding_loop_area

    a = {"k1": 1.0e5, "k2": 5.0e5, "kc": 1.0e5, "kp": 8.0e5}
    params = LudingNormal.Params(phi_f=0.05, f0=f0)
    c = LudingNormal.pack(params, LudingNormal.MaterialParams(**a),
                          LudingNormal.MaterialParams(**a), False)
    k1, _k2, kc, kp = c[0], c[1], c[2], c[3]
    dstar = kp / (kp - k1) * 0.05 * 2 * R_EFF
    d0s = (1 - k1 / kp) * dstar
    dmins = kp * d0s / (kp + kc)
    f_pull = kc * dmins + f0
    # ends just before separation: the f0 jump at delta = 0 would cost the last trapezoid
    # 1/2 f0 * step; U there is O(f0 end), negligible
    end = 1e-9 * dstar
    pts = [0.0, dstar, 2 * dstar, dmins, 1.4 * dstar, 2.5 * dstar, dmins, 0.3 * dmins, end]
    n = 2000
    deltas = path(pts, n)
    out = drive_new(LudingNormal, c, deltas)
    fn, u, w = out[:, O_FN], out[:, O_U], out[:, O_W_NORMAL]
    i_max, i_min, i_re, i_max2, i_min2 = 2 * n, 3 * n, 4 * n, 5 * n, 6 * n
    assert fn[i_max] == pytest.approx(kp * (2 * dstar - d0s) - f0, rel=1e-12)
    assert fn[i_min] == pytest.approx(-f_pull, rel=1e-12)
    assert fn[i_re] == pytest.approx(kp * (1.4 * dstar - d0s) - f0, rel=1e-12)
    assert fn[i_max2] == pytest.approx(kp * (2.5 * dstar - d0s) - f0, rel=1e-12)
    assert fn[i_min2] == pytest.approx(-f_pull, rel=1e-12)
    assert out[i_max2, O_KN] == kp  # the kp line also while loading beyond delta*
    d = deltas[i_re]
    assert u[i_re] == pytest.approx(0.5 * kp * ((d - d0s) ** 2 - (dmins - d0s) ** 2)
                                    - 0.5 * kc * dmins**2 - f0 * d, rel=1e-12)
    area = luding_loop_area(k1, c[1], kc, 2.5 * dstar, kp=kp, phi_f=0.05, r_eff=R_EFF)
    assert area == pytest.approx(0.5 * k1 * dstar**2 - 0.5 * kp * (dstar - d0s) ** 2
                                 + 0.5 * kp * (dmins - d0s) ** 2 + 0.5 * kc * dmins**2,
                                 rel=1e-12)
    assert np.max(np.abs(w[n + 1:i_min2 + 1])) < 1e-12 * area
    assert float(np.sum(w)) == pytest.approx(area, rel=1e-9)
    assert loop_work(deltas, fn, -f0) == pytest.approx(area, rel=1e-9)
