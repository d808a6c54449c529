# ruff: noqa: B023 -- the sampled closures run inside the loop iteration that defines them
"""Contact-model checks: the law's njit functions called directly (fast, randomized with
hypothesis) and two-body collisions run through the engine's fused kernel."""
from __future__ import annotations

import math

import numpy as np

from granflow.testing import sampling
from granflow.testing.core import LawBroken, Skipped, check
from granflow.testing.scenarios import (
    Collision,
    build_sim,
    contact_scenario,
    masses,
    overlap_scale,
    require_finite,
    run_collisions,
    transform,
    untransform_state,
)

K = "contact_model"


# -- calling the law directly -----------------------------------------------------------------
def coeff(target, ex, i=0, j=1, wall=False) -> np.ndarray:
    return np.ascontiguousarray(np.asarray(
        target.cls.pack(ex.params, ex.materials[i], ex.materials[j], wall), dtype=np.float64))


def fresh_history(cls, guard: int = 0) -> np.ndarray:
    init = [h.initial for h in cls.history]
    return np.array(init + [7.25e9] * guard, dtype=np.float64)


def call_path(cls, c, path, dt, mu, r_eff, m_eff, h=None):
    """Evaluate the law along a path of (delta, ddelta, vt); rows of
    (fn, kn, ks, fn_friction, u_n, ft, ft_damp, u_t, slip)."""
    h = fresh_history(cls) if h is None else h
    out = np.empty((len(path), 9))
    nf, tf = cls.normal_force, cls.tangential_force
    for k, (d, dd, vt) in enumerate(path):
        fn, kn, ks, fnf, un = nf(d, dd, r_eff, m_eff, c, h)
        ft, ftd, ut, slip = tf(vt, dt, ks, mu, fnf, 0.0, 0.0, c, h)
        out[k] = fn, kn, ks, fnf, un, ft, ftd, ut, slip
    return out


def contact_path(d0, dmax, vt_amp, T, n=400, cycles=1.5, phase=0.0):
    """delta from d0 up to dmax and back (half sine) over a time T, with an oscillating
    tangential velocity; returns (path rows, dt)."""
    dt = T / n
    t = (np.arange(n) + 0.5) * dt
    d = d0 + (dmax - d0) * np.sin(np.pi * t / T)
    dd = (dmax - d0) * np.pi / T * np.cos(np.pi * t / T)
    vt = vt_amp * np.sin(2 * np.pi * cycles * t / T + phase)
    return np.stack([d, dd, vt], axis=1), dt


def setting(target, ex):
    R = ex.radius
    m = masses(ex, R)
    m_eff, r_eff = 0.5 * m, 0.5 * R
    ds = overlap_scale(target, ex)
    rng = target.cls.interaction_range(coeff(target, ex))
    k = float(target.cls.particle_stiffness(ex.materials[0]))
    tc = math.pi * math.sqrt(m_eff / (0.5 * k))  # contact-time scale (s); paths last ~2 tc
    return m_eff, r_eff, ds, float(rng), 2.0 * tc


def _fmt_row(row):
    names = ("fn", "kn", "ks", "fn_friction", "u_n", "ft", "ft_damp", "u_t", "slip")
    return ", ".join(f"{n}={v:.6g}" for n, v in zip(names, row, strict=True))


@check(K, "C3_pack", "pack() gives finite, symmetric-width coefficients; declared ranges and "
       "stiffnesses are consistent")
def c3_pack(target):
    cls = target.cls
    for ex in target.contact_examples():
        rows = {}
        for i, j, wall in ((0, 0, False), (0, 1, False), (1, 0, False), (1, 1, False),
                           (0, 2, True), (1, 2, True)):
            c = np.asarray(cls.pack(ex.params, ex.materials[i], ex.materials[j], wall))
            if c.ndim != 1 or c.dtype.kind != "f" or not np.all(np.isfinite(c)):
                raise LawBroken("pack() gives finite coefficients",
                                f"pack returned {c!r} (need a finite float64 1-D array)",
                                {"materials": (i, j), "wall": wall})
            rows[(i, j, wall)] = c
            rng = cls.interaction_range(c)
            if not (np.isfinite(rng) and rng >= 0):
                raise LawBroken("declared interaction range is finite and >= 0",
                                f"interaction_range = {rng!r}", {"coeff": c.tolist()})
        widths = {len(c) for c in rows.values()}
        if len(widths) != 1:
            raise LawBroken("pack() gives one coefficient width for every pair",
                            f"widths differ between material pairs and walls: {sorted(widths)}")
        for m in ex.materials:
            k = cls.particle_stiffness(m)
            if not (np.isfinite(k) and k > 0):
                raise LawBroken("particle_stiffness is finite and > 0 (it sets dt)",
                                f"particle_stiffness = {k!r}", {"material": m.model_dump()})
        lin = cls.linear_stiffness(rows[(0, 1, False)])
        if lin is not None:
            m_eff, r_eff, ds, _, tc = setting(target, ex)
            c = rows[(0, 1, False)]
            _, kn, ks, _, _ = cls.normal_force(0.5 * ds, 0.0, r_eff, m_eff, c, fresh_history(cls))
            if not (math.isclose(kn, lin[0], rel_tol=1e-9) and math.isclose(ks, lin[1],
                                                                          rel_tol=1e-9)):
                raise LawBroken("declared linear stiffness matches the law",
                                f"linear_stiffness says (kn, ks) = {lin}, normal_force returns "
                                f"({kn:.6g}, {ks:.6g})", {"delta": 0.5 * ds})


@check(K, "C5_zero_force_beyond_range", "zero force beyond the declared interaction range")
def c5_range(target):
    cls = target.cls
    for ex in target.contact_examples():
        m_eff, r_eff, ds, _, tc = setting(target, ex)
        pairs = [(0, 1, False), (1, 0, False), (0, 2, True)]

        def one(pair, frac, dd, vt):
            c = coeff(target, ex, *pair)
            rng = float(cls.interaction_range(c))
            delta = -rng - frac * max(ds, rng)
            h = fresh_history(cls)
            fn, kn, ks, fnf, un = cls.normal_force(delta, dd * ex.speed, r_eff, m_eff, c, h)
            ft, ftd, ut, slip = cls.tangential_force(vt * ex.speed, 1e-6, ks, 0.5, fnf, 0.0, 0.0,
                                                     c, h)
            inputs = {"delta": delta, "ddelta": dd * ex.speed, "vt": vt * ex.speed,
                      "interaction_range": rng, "materials": pair[:2], "wall": pair[2]}
            if fn != 0.0 or ft != 0.0:
                raise LawBroken("zero force beyond the declared interaction range",
                                f"the law returns fn={fn:.6g} N, ft={ft:.6g} N where the engine "
                                "has already dropped the contact (declare a larger "
                                "interaction_range or return 0 there)", inputs)

        sampling.run(one, pair=sampling.choice(pairs), frac=sampling.floats(1e-9, 10.0),
                     dd=sampling.floats(-2.0, 2.0), vt=sampling.floats(-2.0, 2.0), n=60,
                     key=f"{target.label}-C5")
        if not cls.cohesive:
            def sign(d, dd):
                c = coeff(target, ex)
                fn = cls.normal_force(d * ds, dd * ex.speed, r_eff, m_eff, c,
                                      fresh_history(cls))[0]
                if fn < 0.0:
                    raise LawBroken("non-cohesive laws only push (fn >= 0)",
                                    f"fn = {fn:.6g} N < 0 but the model does not declare "
                                    "cohesive = True", {"delta": d * ds, "ddelta": dd * ex.speed})

            sampling.run(sign, d=sampling.floats(-1.0, 3.0), dd=sampling.floats(-2.0, 2.0), n=60,
                         key=f"{target.label}-C5b")


@check(K, "C6_equal_and_opposite", "equal and opposite forces (the law is symmetric in i, j)")
def c6_swap(target):
    cls = target.cls
    for ex in target.contact_examples():
        m_eff, r_eff, ds, rng, tc = setting(target, ex)
        cab, cba = coeff(target, ex, 0, 1), coeff(target, ex, 1, 0)

        def one(amp, vt_amp, phase, mu):
            path, dt = contact_path(-0.5 * rng, amp * ds, vt_amp * ex.speed, tc, phase=phase)
            a = call_path(cls, cab.copy(), path, dt, mu, r_eff, m_eff)
            b = call_path(cls, cba.copy(), path, dt, mu, r_eff, m_eff)
            bad = ~np.isclose(a, b, rtol=1e-10, atol=1e-300)
            if bad.any():
                k = int(np.argwhere(bad.any(axis=1))[0, 0])
                d, dd, vt = path[k]
                raise LawBroken(
                    "equal and opposite forces (action = reaction)",
                    "the force particle i (material a) feels from j (material b) differs from "
                    f"the one j feels from i at step {k} of a contact:\n      i on j: "
                    f"{_fmt_row(a[k])}\n      j on i: {_fmt_row(b[k])}\n    (pack(a, b) and "
                    "pack(b, a) must describe the same contact)",
                    {"delta": d, "ddelta": dd, "vt": vt, "mu": mu,
                     "pack(a,b)": cab.tolist(), "pack(b,a)": cba.tolist()})

        sampling.run(one, amp=sampling.floats(0.2, 2.0), vt_amp=sampling.floats(0.0, 1.0),
                     phase=sampling.floats(0.0, 6.28), mu=sampling.floats(0.0, 1.0), n=15,
                     key=f"{target.label}-C6")


@check(K, "C7_frame_invariance", "invariance under reflection of the contact frame "
       "(vt -> -vt mirrors the tangential force)")
def c7_mirror(target):
    cls = target.cls
    tang = np.array([h.kind == "tangential" for h in cls.history], bool)
    for ex in target.contact_examples():
        m_eff, r_eff, ds, rng, tc = setting(target, ex)
        c = coeff(target, ex)

        def one(amp, vt_amp, phase, mu):
            path, dt = contact_path(-0.5 * rng, amp * ds, vt_amp * ex.speed, tc, phase=phase)
            mirror = path.copy()
            mirror[:, 2] *= -1
            h = fresh_history(cls)
            hm = fresh_history(cls)
            hm[tang] *= -1
            a = call_path(cls, c.copy(), path, dt, mu, r_eff, m_eff, h)
            b = call_path(cls, c.copy(), mirror, dt, mu, r_eff, m_eff, hm)
            b[:, 5:7] *= -1  # ft and ft_damp flip with the tangent
            bad = ~np.isclose(a, b, rtol=1e-10, atol=1e-300)
            if bad.any():
                k = int(np.argwhere(bad.any(axis=1))[0, 0])
                d, dd, vt = path[k]
                raise LawBroken(
                    "invariance under rotation/reflection (frame indifference)",
                    "mirroring the contact (vt -> -vt, tangential history negated) must mirror "
                    f"the tangential force and leave the rest unchanged; at step {k}:\n"
                    f"      original: {_fmt_row(a[k])}\n      mirrored (ft, ft_damp flipped "
                    f"back): {_fmt_row(b[k])}", {"delta": d, "ddelta": dd, "vt": vt, "mu": mu})

        sampling.run(one, amp=sampling.floats(0.2, 2.0), vt_amp=sampling.floats(0.05, 1.0),
                     phase=sampling.floats(0.0, 6.28), mu=sampling.floats(0.0, 1.0), n=15,
                     key=f"{target.label}-C7")


@check(K, "C8_history_and_state", "history stays in its declared columns and returns to its "
       "initial state: no hidden state between contacts")
def c8_history(target):
    cls = target.cls
    nh = len(cls.history)
    for ex in target.contact_examples():
        m_eff, r_eff, ds, rng, tc = setting(target, ex)
        c = coeff(target, ex)
        c0 = c.copy()
        path, dt = contact_path(-0.5 * rng, 1.5 * ds, 0.5 * ex.speed, tc)
        guard = fresh_history(cls, guard=4)
        row = guard[:nh]
        first = call_path(cls, c, path, dt, 0.5, r_eff, m_eff, row)
        if not np.array_equal(guard[nh:], np.full(4, 7.25e9)):
            raise LawBroken("history stays in its declared columns",
                            f"the law wrote beyond its {nh} declared history column(s) "
                            f"(declare every column in `history`)",
                            {"after": guard.tolist()})
        if not np.array_equal(c, c0):
            k = int(np.argwhere(c != c0)[0, 0])
            raise LawBroken("history returns to its initial state after separation",
                            "the law modified its coefficient vector c, which all contacts of "
                            f"this material pair share: c[{k}] changed from {float(c0[k])!r} "
                            f"to {float(c[k])!r} "
                            "during one contact, so the next contact starts from a different "
                            "state (keep per-contact state in declared `history` columns)",
                            {"path": "delta 0 -> %.3g m -> 0 with sliding" % (1.5 * ds)})
        again = call_path(cls, c0.copy(), path, dt, 0.5, r_eff, m_eff)
        if not np.array_equal(first, again):
            k = int(np.argwhere((first != again).any(axis=1))[0, 0])
            raise LawBroken("history returns to its initial state after separation",
                            "a second, identical contact starting from fresh history gave "
                            f"different forces at step {k}:\n      first: {_fmt_row(first[k])}"
                            f"\n      second: {_fmt_row(again[k])}\n    (state kept outside "
                            "the declared history?)")


@check(K, "C9_no_work_created", "no energy created: over a complete contact the law absorbs "
       "net work >= 0, and slip dissipation is >= 0")
def c9_work(target):
    cls = target.cls
    notes: list[str] = []
    for ex in target.contact_examples():
        m_eff, r_eff, ds, rng, tc = setting(target, ex)
        c = coeff(target, ex)

        def one(amp, vt_amp, cycles, phase, mu):
            # from the edge of the range (range 0: just touching; the engine never calls the
            # law of a range-0 model at delta <= 0, C5 checks that region)
            path, dt = contact_path(-rng * 0.999 if rng else 1e-3 * ds, amp * ds,
                                    vt_amp * ex.speed, tc, n=600, cycles=cycles, phase=phase)
            a = call_path(cls, c.copy(), path, dt, mu, r_eff, m_eff)
            if not np.all(np.isfinite(a)):
                k = int(np.argwhere(~np.isfinite(a).all(axis=1))[0, 0])
                raise LawBroken("finite forces", f"non-finite output at step {k}: "
                                f"{_fmt_row(a[k])}", {"delta": path[k, 0], "vt": path[k, 2]})
            e_scale = float(np.abs(0.5 * (a[1:, 0] + a[:-1, 0]) * np.diff(path[:, 0])).sum())
            k = int(np.argmin(a[:, 8]))
            if a[k, 8] < -1e-4 * e_scale:
                raise LawBroken("slip dissipation is >= 0", f"slip = {a[k, 8]:.6g} J < 0 at "
                                f"step {k} (the contact moved {e_scale:.3g} J)",
                                {"delta": path[k, 0], "vt": path[k, 2], "mu": mu})
            if a[k, 8] < -1e-9 * e_scale and not notes:
                notes.append(f"a step reported slip {a[k, 8]:.3g} J < 0 (of {e_scale:.3g} J "
                             f"moved; delta {path[k, 0]:.3g} m, vt {path[k, 2]:.3g} m/s): "
                             "second-order slip accounting when the force reverses in a step")
            # work done on the contact by the particles: fn d(delta) - ft vt dt (trapezoid)
            d = path[:, 0]
            fn, ft = a[:, 0], a[:, 5]
            w_n = 0.5 * (fn[1:] + fn[:-1]) * np.diff(d)
            ft_prev = np.concatenate([[0.0], ft[:-1]])
            w_t = -0.5 * (ft + ft_prev) * path[:, 2] * dt
            w = w_n.sum() + w_t.sum()
            scale = np.abs(w_n).sum() + np.abs(w_t).sum()
            if w < -1e-6 * scale:
                raise LawBroken("no energy created over a contact (work absorbed >= 0)",
                                f"over one loading-unloading cycle the contact gave back "
                                f"{-w:.6g} J more than it received (normal part {w_n.sum():.6g} "
                                f"J, tangential part {w_t.sum():.6g} J, of {scale:.6g} J moved)",
                                {"delta_max": amp * ds, "vt_amplitude": vt_amp * ex.speed,
                                 "mu": mu, "cycles": cycles, "phase": phase})

        sampling.run(one, amp=sampling.floats(0.1, 2.0), vt_amp=sampling.floats(0.0, 1.0),
                     cycles=sampling.floats(0.5, 3.0), phase=sampling.floats(0.0, 6.28),
                     mu=sampling.floats(0.0, 1.0), n=25, key=f"{target.label}-C9")
    return notes


@check(K, "C10_energy_consistency", "an elastic law's energy is the integral of its force "
       "(F = dU/d(delta), F_t = -dU/ds)")
def c10_consistency(target):
    cls = target.cls
    if not cls.elastic:
        raise Skipped("the model does not declare elastic = True")
    for ex in target.contact_examples():
        m_eff, r_eff, ds, rng, tc = setting(target, ex)
        c = coeff(target, ex)
        n = 2000
        d0 = -rng if rng else 0.0
        d = np.linspace(d0, 2.0 * ds, n)
        path = np.stack([d, np.full(n, 0.0), np.full(n, 0.0)], axis=1)
        a = call_path(cls, c, path, 1e-6, 0.0, r_eff, m_eff)
        u_int = np.concatenate([[0.0], np.cumsum(0.5 * (a[1:, 0] + a[:-1, 0]) * np.diff(d))])
        u = a[:, 4] - a[0, 4]
        err = np.abs(u - u_int)
        scale = np.abs(u_int).max() or 1.0
        if err.max() > 1e-3 * scale:
            k = int(np.argmax(err))
            raise LawBroken("energy consistent with the force (elastic law)",
                            f"the reported normal energy differs from the work of fn: "
                            f"U({d[k]:.6g}) - U({d0:.6g}) = {u[k]:.6g} J but the integral of fn "
                            f"is {u_int[k]:.6g} J", {"delta": d[k]})
        # shear spring, sticking: U_t changes by -ft ds
        path, dt = contact_path(ds, ds, 0.2 * ex.speed, tc, n=400, cycles=1.0)
        path[:, 1] = 0.0
        a = call_path(cls, c, path, dt, 1e6, r_eff, m_eff)
        ft = a[:, 5]
        ft_prev = np.concatenate([[0.0], ft[:-1]])
        w = np.cumsum(-0.5 * (ft + ft_prev) * path[:, 2] * dt)
        err = np.abs(a[:, 7] - w)
        scale = np.abs(w).max()
        if scale > 0 and err.max() > 1e-3 * scale:
            k = int(np.argmax(err))
            raise LawBroken("energy consistent with the force (elastic law)",
                            f"the shear energy {a[k, 7]:.6g} J differs from the work of ft "
                            f"{w[k]:.6g} J after {k} steps of sticking", {"delta": ds})


# -- through the engine --------------------------------------------------------------------
def _run(target, ex, geo, safety=0.02, **kw):
    from granflow.testing.scenarios import _range

    raw = contact_scenario(target, ex, geo, safety=safety, **kw)
    sim = build_sim(target, raw)
    return run_collisions(sim, range_=_range(target, ex)), raw


@check(K, "C11_no_energy_created_in_collisions", "no energy created in randomized collisions "
       "(angles, speeds, radii, mass ratios, friction, spin, walls)", engine=True)
def c11_energy(target):
    cls = target.cls
    ex = target.contact_examples()[0]
    tol = 5e-3

    def one(speed, impact, rr, dr, mu, spin, angle):
        geo = Collision(speed, impact, rr, dr, mu, spin, angle)
        tr, _ = _run(target, ex, geo)
        inputs = {"speed": speed * ex.speed, "impact_parameter": impact, "radius_ratio": rr,
                  "density_ratio": dr, "friction": mu, "spin": spin, "wall_angle": angle}
        require_finite(tr.sim, "no energy created in collisions", inputs)
        if len(tr.balance) and tr.balance.max() > tr.e0 * (1 + tol):
            k = int(np.argmax(tr.balance))
            raise LawBroken("no energy created in collisions",
                            f"kinetic + elastic energy (+ dissipated) rose to "
                            f"{tr.balance[k]:.6g} J from {tr.e0:.6g} J (x{tr.balance[k] / tr.e0:.5f},"
                            f" allowed x{1 + tol}) after {(k + 1) * 20} steps", inputs)
        ke = tr.sim.kinetic_energy()
        if tr.separated and ke > tr.e0 * (1 + tol):
            raise LawBroken("no energy created in collisions",
                            f"after the collisions the kinetic energy is {ke:.6g} J, more than the "
                            f"{tr.e0:.6g} J before (x{ke / tr.e0:.5f})", inputs)

    sampling.run(one, speed=sampling.floats(0.2, 3.0), impact=sampling.floats(0.0, 0.95),
                 rr=sampling.floats(0.3, 1.0), dr=sampling.floats(0.25, 4.0),
                 mu=sampling.floats(0.0, 1.0), spin=sampling.floats(-1.0, 1.0),
                 angle=sampling.floats(0.0, 1.4), n=12, key=f"{target.label}-C11",
                 shrink=False)
    if cls.elastic:
        geo = Collision(1.0, 0.4, 0.7, 2.0, 0.0, 0.3, 0.6)
        tr, _ = _run(target, ex, geo)
        ke = tr.sim.kinetic_energy()
        if not tr.separated:
            raise Skipped("elastic check: the bodies did not separate")
        if abs(ke / tr.e0 - 1) > 2e-3:
            raise LawBroken("energy conserved by an elastic law",
                            f"the model declares elastic = True but a frictionless collision "
                            f"changed the kinetic energy from {tr.e0:.6g} J to {ke:.6g} J "
                            f"(x{ke / tr.e0:.5f})", {"speed": ex.speed, "impact_parameter": 0.4})


def analytic(target, ex, m_eff, r_eff, speed):
    cls = target.cls
    c = coeff(target, ex, 0, 1)
    decl = cls.analytic_collision(c, m_eff, r_eff, speed)
    if decl is not None:
        return dict(decl), "declared by analytic_collision()"
    lin = cls.linear_stiffness(c)
    if lin is not None and cls.elastic and not cls.cohesive and cls.interaction_range(c) == 0:
        kn = lin[0]
        w = math.sqrt(kn / m_eff)
        return {"e_n": 1.0, "t_c": math.pi / w, "delta_max": speed / w}, \
            "derived from linear_stiffness() for an elastic linear law"
    return None, ""


@check(K, "C12_analytic_properties", "declared analytic properties (restitution, contact "
       "time, maximum overlap) hold in a head-on collision", engine=True)
def c12_analytic(target):
    ex = target.contact_examples()[0]
    geo = Collision(1.0, 0.0, 1.0, 1.0, 0.0, 0.0, wall=False)
    raw = contact_scenario(target, ex, geo, safety=0.01)
    sim = build_sim(target, raw)
    st = sim.state
    m_eff = st.mass[0] * st.mass[1] / (st.mass[0] + st.mass[1])
    r_eff = st.rad[0] * st.rad[1] / (st.rad[0] + st.rad[1])
    expect, how = analytic(target, ex, m_eff, r_eff, ex.speed)
    if expect is None:
        raise Skipped("no analytic properties declared (ContactModel.analytic_collision)")
    rtol = float(expect.pop("rtol", 0.01))
    rsum = st.rad[0] + st.rad[1]
    deltas, times = [], []
    for _ in range(200000):
        sim.advance(1)
        d = rsum - math.hypot(*(st.pos[0] - st.pos[1]))
        deltas.append(d)
        times.append(sim.time)
        if len(deltas) > 3 and d < -1e-3 * st.rad[0] and max(deltas) > 0 and st.vel[0, 0] < 0:
            break
    deltas, times = np.array(deltas), np.array(times)
    from granflow.testing.scenarios import _range

    rng = _range(target, ex)
    # run on until the pair is beyond the interaction range, then compare velocities
    while rsum - math.hypot(*(st.pos[0] - st.pos[1])) > -rng - 1e-6 * st.rad[0]:
        sim.advance(10)
        if sim.step > 10**6:
            raise Skipped("the pair did not leave the interaction range")
    vn_after = st.vel[1, 0] - st.vel[0, 0]
    got = {"e_n": vn_after / ex.speed, "delta_max": float(deltas.max())}
    pos = deltas > 0
    if pos.any():
        k0 = int(np.argmax(pos))
        k1 = len(pos) - int(np.argmax(pos[::-1])) - 1
        t0 = np.interp(0.0, [deltas[k0 - 1], deltas[k0]], [times[k0 - 1], times[k0]])
        t1 = np.interp(0.0, [deltas[k1 + 1], deltas[k1]], [times[k1 + 1], times[k1]])
        got["t_c"] = float(t1 - t0)
    for key, want in expect.items():
        if key not in got:
            continue
        if not math.isclose(got[key], want, rel_tol=rtol):
            raise LawBroken("declared analytic properties hold",
                            f"{key} measured {got[key]:.6g}, expected {want:.6g} ({how}), "
                            f"relative difference {abs(got[key] / want - 1):.3g} > {rtol}",
                            {"speed": ex.speed, "m_eff": m_eff, "r_eff": r_eff,
                             "dt": sim.dt})
    return [f"{k}: measured {got[k]:.6g}, expected {v:.6g} ({how})" for k, v in expect.items()
            if k in got]


def _final(tr):
    st = tr.sim.state
    return st.pos.copy(), st.vel.copy(), st.omg.copy()


def _compare(law, ref, got, ex, what, inputs):
    names = ("position", "velocity", "spin")
    scales = (ex.radius, ex.speed, ex.speed / ex.radius)
    for name, a, b, s in zip(names, ref, got, scales, strict=True):
        err = np.abs(a - b)
        if err.max() > 1e-7 * s:
            k = np.unravel_index(np.argmax(err), err.shape)
            raise LawBroken(law, f"{what}: final {name} of particle {k[0]} differs by "
                            f"{err.max():.3g} (allowed {1e-7 * s:.3g}): {a[k]:.10g} vs "
                            f"{b[k]:.10g}", inputs)


@check(K, "C13_invariance_in_the_engine", "invariance of whole collisions under rotation, "
       "translation, reflection and particle-label swap", engine=True)
def c13_invariance(target):
    ex = target.contact_examples()[0]
    geo = Collision(1.0, 0.35, 0.7, 2.0, None, 0.4, 0.6)
    raw = contact_scenario(target, ex, geo)
    from granflow.testing.scenarios import _range

    rng = _range(target, ex)
    ref = run_collisions(build_sim(target, raw), energy=False, range_=rng)
    n = ref.steps
    ref_state = _final(ref)
    cases = [("rotation by 0.7 rad", dict(rot=0.7), "invariance under rotation"),
             ("rotation by 2.9 rad", dict(rot=2.9), "invariance under rotation"),
             ("translation by (0.37, -0.21) m", dict(shift=(0.37, -0.21)),
              "invariance under translation"),
             ("reflection x -> -x", dict(mirror=True), "invariance under reflection"),
             ("label swap 0 <-> 1", dict(order=[1, 0, 2]),
              "invariance under particle-label swap (equal and opposite forces)")]
    for what, kw, law in cases:
        sim = build_sim(target, transform(raw, **kw))
        sim.advance(n)
        st = sim.state
        got = untransform_state(st.pos, st.vel, st.omg, **kw)
        _compare(law, ref_state, got, ex, what,
                 {"scenario": "oblique collision with friction and spin, plus a ball on a wall",
                  "steps": n, "dt": sim.dt})


@check(K, "C14_history_reset_in_the_engine", "a second identical collision of the same "
       "materials gives the same result (history returns to its initial state)", engine=True)
def c14_repeat(target):
    ex = target.contact_examples()[0]
    geo = Collision(1.0, 0.3, 0.8, 1.0, None, 0.3, wall=False)
    dt = build_sim(target, contact_scenario(target, ex, geo)).dt
    # the second pair starts a whole number of steps further apart, so that both collisions
    # see the same positions relative to the time grid
    v = ex.speed
    n_later = math.ceil((0.1 * ex.radius + 20 * overlap_scale(target, ex)) / (v * dt))
    geo.repeat = n_later * v * dt
    raw = contact_scenario(target, ex, geo)
    from granflow.testing.scenarios import _range

    tr = run_collisions(build_sim(target, raw), energy=False, range_=_range(target, ex))
    st = tr.sim.state
    if not tr.separated:
        raise Skipped("the pairs did not separate within the step limit")
    a = np.concatenate([st.vel[0:2].ravel(), st.omg[0:2].ravel()])
    b = np.concatenate([st.vel[2:4].ravel(), st.omg[2:4].ravel()])
    if not np.allclose(a, b, rtol=1e-8, atol=1e-10 * ex.speed / ex.radius):
        raise LawBroken("history returns to its initial state after separation",
                        "two identical collisions of the same materials, one after the other, "
                        f"ended differently: velocities/spins {a.round(10).tolist()} vs "
                        f"{b.round(10).tolist()} (state survived the first contact)",
                        {"impact_parameter": 0.3, "speed": ex.speed})


@check(K, "C15_stable_at_recommended_dt", "stable and bounded at the time step the model "
       "recommends (integration.dt: auto)", engine=True)
def c15_stable(target):
    ex = target.contact_examples()[0]
    geo = Collision(1.0, 0.3, 0.8, 1.0, None, 0.3, 0.5)
    from granflow.config.schema import Integration

    safety = Integration.model_fields["safety"].default
    tr, _ = _run(target, ex, geo, safety=safety)
    inputs = {"dt": tr.sim.dt, "safety": safety, "t_crit": tr.sim.critical_timestep()}
    require_finite(tr.sim, "stable at the recommended time step", inputs)
    if len(tr.balance) and tr.balance.max() > 1.1 * tr.e0:
        raise LawBroken("stable at the recommended time step",
                        f"energy grew to {tr.balance.max():.6g} J from {tr.e0:.6g} J at the "
                        "recommended dt (particle_stiffness too small for the law?)", inputs)
    # a ball resting on a wall under gravity for many steps stays bounded
    raw = contact_scenario(target, ex, Collision(speed_factor=1e-9, wall=True), safety=safety,
                           gravity=(0.0, -9.81))
    raw["particles"] = raw["particles"][2:3]
    raw["particles"][0].update(y=raw["walls"][0]["points"][0][1] + ex.radius, vx=0.0, vy=0.0,
                               spin=0.0)
    sim = build_sim(target, raw)
    y0 = sim.state.pos[0, 1]
    sim.advance(3000)
    require_finite(sim, "stable at the recommended time step", inputs)
    dy = abs(sim.state.pos[0, 1] - y0)
    if dy > 0.5 * ex.radius:
        raise LawBroken("stable at the recommended time step",
                        f"a ball resting on a wall under gravity moved by {dy:.3g} m "
                        f"(> R/2) in 3000 steps", inputs)


@check(K, "C16_deterministic", "deterministic: the same run twice is bit-identical",
       engine=True)
def c16_deterministic(target):
    ex = target.contact_examples()[0]
    raw = contact_scenario(target, ex, Collision())
    runs = []
    for _ in range(2):
        sim = build_sim(target, raw)
        sim.advance(400)
        st = sim.state
        runs.append((st.pos.copy(), st.vel.copy(), st.omg.copy(),
                     np.array(st.pairs.hist, copy=True)))
    for name, a, b in zip(("positions", "velocities", "spins", "history"), *runs, strict=True):
        if not np.array_equal(a, b):
            raise LawBroken("deterministic", f"two identical runs of 400 steps gave different "
                            f"{name}", {"scenario": "oblique collision + ball on wall"})
