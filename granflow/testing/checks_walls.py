"""Wall-driver checks: finite velocity, continuity where claimed, agreement with the declared
displacement formula (numerically and in a run)."""
from __future__ import annotations

import math

import numpy as np

from granflow.testing.core import LawBroken, Skipped, check

K = "wall_driver"


def base_scenario(steps: int = 3000) -> dict:
    """Two balls colliding, a ball falling on a floor, and a wall 'moving' far from them
    (Hooke contacts, viscous dashpots). Used by the wall-driver and diagnostic checks."""
    mat = {"density": 2500.0, "friction": 0.4, "kn": 1e6, "ks": 1e6}
    return {
        "title": "conformance base scenario",
        "gravity": [0.0, -9.81],
        "materials": {"ball": mat, "steel": {**mat, "density": None}},
        "particles": [
            {"x": -0.0102, "y": 0.003, "radius": 0.01, "material": "ball", "vx": 0.5,
             "spin": 5.0},
            {"x": 0.0102, "y": -0.003, "radius": 0.01, "material": "ball", "vx": -0.4},
            {"x": 0.1, "y": -0.0885, "radius": 0.01, "material": "ball", "vx": 0.2},
        ],
        "walls": [{"id": "floor", "points": [[0.0, -0.1], [0.2, -0.1]], "material": "steel"},
                  {"id": "moving", "points": [[5.0, 5.0], [5.1, 5.05], [5.2, 5.0]],
                   "material": "steel"}],
        "contact_model": {"kind": "hooke"},
        "damping": [{"kind": "viscous", "beta_n": 0.2, "beta_s": 0.1}],
        "integration": {"dt": "auto", "safety": 0.1, "steps": steps},
    }


def _velocity(target, p):
    c = np.ascontiguousarray(np.asarray(target.cls.pack(p), dtype=np.float64))
    f = target.cls.velocity
    if getattr(target.cls, "feedback", False):  # no particles touch the walls: zero feedback
        from granflow.engine.layout import N_FB

        fb = np.zeros(N_FB)
        return lambda t: np.array(f(float(t), c, fb))
    return lambda t: np.array(f(float(t), c))


def _horizon(jumps) -> float:
    finite = [t for t in (jumps or ()) if math.isfinite(t)]
    return max([0.1, *(2.0 * t for t in finite)])


@check(K, "W1_finite_velocity", "the prescribed velocity is finite at all times")
def w1_finite(target):
    for p in target.param_examples():
        v = _velocity(target, p)
        T = _horizon(target.cls.velocity_jumps(p))
        for t in np.concatenate([np.linspace(0.0, T, 2001), [10 * T, 1e4]]):
            out = v(t)
            if out.shape not in ((2,), (3,)) or not np.all(np.isfinite(out)):
                raise LawBroken("the prescribed velocity is finite", f"velocity({t:.6g}) = {out}",
                                {"t": float(t), "params": p.model_dump(mode="json")})


def find_jumps(v, T, n=4000, vscale=None):
    """Times in [0, T] where v jumps (bisection on intervals that do not shrink)."""
    t = np.linspace(0.0, T, n + 1)
    vals = np.array([v(x) for x in t])
    vscale = vscale or max(float(np.abs(vals).max()), 1e-300)
    jumps = []
    for k in range(n):
        a, b = t[k], t[k + 1]
        va, vb = vals[k], vals[k + 1]
        if np.abs(vb - va).max() < 1e-6 * vscale:
            continue
        for _ in range(60):
            m = 0.5 * (a + b)
            vm = v(m)
            if np.abs(vm - va).max() >= np.abs(vb - vm).max():
                b, vb = m, vm
            else:
                a, va = m, vm
            if b - a < 1e-14 * max(T, 1.0):
                break
        if np.abs(vb - va).max() > 1e-6 * vscale:
            jumps.append((0.5 * (a + b), float(np.abs(vb - va).max())))
    return jumps


@check(K, "W2_continuous_where_claimed", "the velocity is continuous except at the declared "
       "jump times (velocity_jumps)")
def w2_continuity(target):
    notes = []
    for p in target.param_examples():
        declared = target.cls.velocity_jumps(p)
        if declared is None:
            raise Skipped("the driver declares no continuity (WallDriver.velocity_jumps)")
        T = _horizon(declared)
        for t, size in find_jumps(_velocity(target, p), T):
            if not any(abs(t - d) <= 1e-9 * max(T, 1.0) for d in declared):
                raise LawBroken("prescribed motion is continuous where it claims to be",
                                f"the velocity jumps by {size:.6g} m/s at t = {t:.12g} s, which is "
                                f"not among the declared jump times {list(declared)}",
                                {"params": p.model_dump(mode="json")})
        notes.append(f"declared jumps {list(declared)} (scanned 0..{T:.3g} s)")
    return notes


@check(K, "W3_matches_declared_formula", "the velocity integrates to the declared "
       "displacement formula")
def w3_formula(target):
    cls = target.cls
    for p in target.param_examples():
        if cls.displacement(p, 0.0) is None:
            raise Skipped("no displacement formula declared (WallDriver.displacement)")
        v = _velocity(target, p)
        jumps = sorted(t for t in (cls.velocity_jumps(p) or ()) if math.isfinite(t))
        T = _horizon(jumps)
        edges = sorted({0.0, T, *[t for t in jumps if 0 < t < T]})
        x0 = np.array(cls.displacement(p, 0.0))
        x = np.zeros(len(v(0.0)))
        vmax = 1e-300
        for a, b in zip(edges[:-1], edges[1:], strict=True):
            ts = np.linspace(a, b, 2001)
            # Simpson on each piece; evaluate just inside the ends so jumps do not leak
            eps = 1e-12 * (b - a)
            ts[0] += eps
            ts[-1] -= eps
            vs = np.array([v(t) for t in ts])
            vmax = max(vmax, float(np.abs(vs).max()))
            h = (b - a) / 2000
            w = np.ones(2001)
            w[1:-1:2], w[2:-1:2] = 4, 2
            x = x + h / 3 * (w[:, None] * vs).sum(axis=0)
            want = np.array(cls.displacement(p, b)) - x0
            if np.abs(x - want).max() > 1e-6 * vmax * T + 1e-12:
                raise LawBroken("the velocity matches the declared displacement formula",
                                f"integrating velocity() from 0 to {b:.6g} s gives {x.tolist()} m "
                                f"but displacement() says {want.tolist()} m",
                                {"params": p.model_dump(mode="json")})


@check(K, "W4_formula_in_a_run", "a wall driven in a run follows the declared displacement",
       engine=True)
def w4_run(target):
    from granflow.testing.scenarios import build_sim

    cls = target.cls
    for p in target.param_examples():
        if cls.displacement(p, 0.0) is None:
            raise Skipped("no displacement formula declared (WallDriver.displacement)")
        raw = base_scenario()
        raw["wall_drivers"] = [{**p.model_dump(mode="json"), "walls": ["moving"]}]
        sim = build_sim(target, raw)
        seg = int(sim.segments_of("moving")[0])
        a0 = sim.state.wa[seg].copy()
        x0 = np.array(cls.displacement(p, 0.0))
        jumps = [t for t in (cls.velocity_jumps(p) or ()) if math.isfinite(t)]
        T = _horizon(jumps)
        n_total = min(int(T / sim.dt) + 1, 200000)
        v = _velocity(target, p)
        vmax = max(float(np.abs(v(t)).max()) for t in np.linspace(0, T, 501)) or 1e-300
        jump_sizes = sum(float(np.abs(v(t + 1e-9) - v(t - 1e-9)).max()) for t in jumps)
        chunk = max(1, n_total // 50)
        while sim.step < n_total:
            sim.advance(chunk)
            got = sim.state.wa[seg] - a0
            want = (np.array(cls.displacement(p, sim.time)) - x0)[:2]  # a 2D run
            tol = 1e-6 * vmax * T + 2 * jump_sizes * sim.dt + 1e-12
            if np.abs(got - want).max() > tol:
                raise LawBroken("a driven wall follows the declared displacement",
                                f"at t = {sim.time:.6g} s the wall moved by {got.tolist()} m, "
                                f"the formula says {want.tolist()} m (allowed {tol:.3g} m)",
                                {"params": p.model_dump(mode="json"), "dt": sim.dt})
