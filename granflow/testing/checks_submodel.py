"""Sub-model (slot) checks: the kernel called directly through the ABI, and collisions run
through the slot engine in **both** 2D and 3D with the sub-model in a minimal combination.

A sub-model may declare ``examples``: ``{"params": {...}, "materials": [{...}, {...}]}`` with
the per-material keys of its own ``MaterialParams``; the keys the partner sub-models need are
derived from their schemas.
"""
from __future__ import annotations

import copy
import math

import numpy as np

from granflow import abi
from granflow.testing.core import LawBroken, Skipped, check

K = "submodel"
RADIUS, DENSITY, SPEED, FRICTION = 0.01, 2500.0, 0.5, 0.4


def _partners(cls) -> dict[str, str]:
    """A minimal combination around the sub-model: slot -> kind of the partner sub-models."""
    needs_a = "contact_radius" in cls.requires
    combo = {"normal": "hertz" if needs_a else "hooke", "tangential": "linear_history"}
    if needs_a and "tangential" not in cls.slots():
        combo["tangential"] = "mindlin"
    for s in cls.slots():
        combo.pop(s, None)
    return combo


def _materials(target, reg) -> list[dict]:
    """Two materials with every key the combination's sub-models read."""
    from granflow.testing.targets import _scaled, derive

    cls = target.cls
    ex = target.raw_examples()[0]
    given = [dict(m) for m in ex.get("materials", [])] or [{}]
    models = [cls.MaterialParams] if cls.MaterialParams is not None else []
    for slot, kind in _partners(cls).items():
        mp = reg.get("submodel", f"{slot}.{kind}").MaterialParams
        if mp is not None:
            models.append(mp)
    mats = []
    for k in range(2):
        m = dict(given[min(k, len(given) - 1)])
        for mp in models:
            m.update({key: v for key, v in derive(mp, m).items() if key in mp.model_fields})
            if k == 1 and len(given) == 1:
                m.update(_scaled({key: m[key] for key in mp.model_fields if key in m}, mp))
        mats.append(m)
    return mats


def _params(target) -> dict:
    from granflow.testing.targets import derive

    ex = target.raw_examples()[0]
    return {**derive(target.cls.Params, ex.get("params")), "kind": target.cls.name}


def _raw(target, dim: int, plane: str = "xy") -> dict:
    reg = target.registry
    cls = target.cls
    contact = {slot: {"kind": kind} for slot, kind in _partners(cls).items()}
    contact[cls.slots()[0]] = _params(target)
    mats = _materials(target, reg)
    off = 0.3 * RADIUS  # an oblique impact: normal, tangential and spin all take part

    def point(a, b):
        if dim == 2:
            return {"x": a, "y": b}
        axes = {"xy": ("x", "y", "z"), "xz": ("x", "z", "y"), "yz": ("y", "z", "x")}[plane]
        return {axes[0]: a, axes[1]: b, axes[2]: 0.0}

    def vel(v):
        p = point(v, 0.0)
        return {f"v{k}": val for k, val in p.items()}

    gap = 1e-4 * RADIUS
    particles = [
        {**point(-RADIUS - gap, off), "radius": RADIUS, "material": "a", **vel(SPEED)},
        {**point(RADIUS + gap, 0.0), "radius": RADIUS, "material": "b", **vel(-SPEED)}]
    for p in particles:
        p.update({k: 0.0 for k in ("x", "y", "z") if k not in p and (dim == 3 or k != "z")})
    return {"dimension": dim, "gravity": [0.0] * dim,
            "materials": {"a": {"density": DENSITY, "friction": FRICTION, **mats[0]},
                          "b": {"density": DENSITY, "friction": FRICTION, **mats[1]}},
            # the contact-point lever: the two contact forces then act at one point, so
            # angular momentum is conserved exactly (with the full radius it is not, by
            # delta x F_t per contact)
            "contact": {**contact, "lever_arm": "contact_point"}, "particles": particles,
            "integration": {"dt": "auto", "safety": 0.5, "duration": 1.0}}


def _sim(target, raw):
    from granflow.config import config_model
    from granflow.engine.slot_simulation import SlotSimulation

    cfg = config_model(target.registry).model_validate(copy.deepcopy(raw))
    return SlotSimulation(cfg, registry=target.registry)


def _collide(target, raw, max_steps=200_000):
    """Run the collision until the pair has separated; returns the simulation."""
    from granflow.engine import constants as C

    sim = _sim(target, raw)
    sim.compile()
    touched = False
    while sim.step < max_steps:
        sim.advance(1)
        P = sim.state.P
        if not np.all(np.isfinite(P.vel)) or not np.all(np.isfinite(P.omg)):
            raise LawBroken("finite results", "a velocity or spin became non-finite",
                            {"step": sim.step, "dimension": raw["dimension"]})
        contact = sim.state.S.i[C.I_NCONTACTS] > 0
        touched |= contact
        if touched and not contact:
            return sim
    if not touched:
        raise Skipped("the test collision never touched")
    return sim


def _momenta(sim):
    P = sim.state.P
    lin = (P.mass[:, None] * P.vel).sum(axis=0)
    pos = np.zeros((len(P.rad), 3))
    vel = np.zeros((len(P.rad), 3))
    pos[:, :P.pos.shape[1]] = P.pos
    vel[:, :P.vel.shape[1]] = P.vel
    spin = np.zeros((len(P.rad), 3))
    if P.omg.shape[1] == 1:
        spin[:, 2] = P.omg[:, 0]
    else:
        spin[:] = P.omg
    ang = (np.cross(pos, P.mass[:, None] * vel) + P.inertia[:, None] * spin).sum(axis=0)
    kin = 0.5 * float(np.sum(P.mass[:, None] * vel**2) + np.sum(P.inertia[:, None] * spin**2))
    return lin, ang, kin


@check(K, "S5_pack", "pack() gives finite coefficients of one width for every pair and wall, "
       "the same for (a, b) and (b, a)")
def s5_pack(target):
    reg = target.registry
    cls = target.cls
    params = cls.Params.model_validate(_params(target))
    mp = cls.MaterialParams
    mats = [None, None] if mp is None else [
        mp.model_validate({k: v for k, v in m.items() if k in mp.model_fields})
        for m in _materials(target, reg)]
    rows = {(i, j, w): np.asarray(cls.pack(params, mats[i], mats[j], w), float)
            for i in range(2) for j in range(2) for w in (False, True)}
    widths = {len(r) for r in rows.values()}
    if len(widths) != 1:
        raise LawBroken("one coefficient width", f"widths {sorted(widths)} differ between pairs")
    for key, r in rows.items():
        if not np.all(np.isfinite(r)):
            raise LawBroken("finite coefficients", f"pack{key} = {r.tolist()}")
    if not np.array_equal(rows[(0, 1, False)], rows[(1, 0, False)]):
        raise LawBroken("symmetric mixing", "pack(a, b) != pack(b, a)",
                        {"ab": rows[(0, 1, False)].tolist(), "ba": rows[(1, 0, False)].tolist()})


def _kernel_call(cls, c, g, h, out):
    cls.kernel(g, c, h, out)


@check(K, "S6_plane_isotropy", "contact-plane isotropy: turning the tangential inputs and the "
       "history about n turns the outputs the same way (what makes one source valid in 3D)")
def s6_isotropy(target):
    cls = target.cls
    if not set(cls.slots()) & {"tangential", "rolling"}:
        raise Skipped("only tangential and rolling slots act in the contact plane")
    reg = target.registry
    params = cls.Params.model_validate(_params(target))
    mp = cls.MaterialParams
    mats = [None, None] if mp is None else [
        mp.model_validate({k: v for k, v in m.items() if k in mp.model_fields})
        for m in _materials(target, reg)]
    c = np.ascontiguousarray(np.asarray(cls.pack(params, mats[0], mats[1], False), float))
    m_eff = 0.5 * 4.0 / 3.0 * math.pi * RADIUS**3 * DENSITY

    def run(theta):
        cs, sn = math.cos(theta), math.sin(theta)
        h = np.array([col.initial for col in cls.history], float)
        outs = []
        for step in range(60):
            g = np.zeros(abi.N_G)
            out = np.zeros(abi.N_O)
            g[abi.G_DELTA] = 1e-5 * (1 + 0.2 * math.sin(step / 7))
            g[abi.G_R_EFF] = 0.5 * RADIUS
            g[abi.G_M_EFF] = m_eff
            g[abi.G_DT] = 1e-6
            g[abi.G_A] = math.sqrt(g[abi.G_R_EFF] * g[abi.G_DELTA])
            g[abi.G_MU] = FRICTION
            g[abi.G_DIM] = 3.0
            v1, v2 = 0.05 * math.cos(step / 5), 0.03
            g[abi.G_VT1], g[abi.G_VT2] = cs * v1 - sn * v2, sn * v1 + cs * v2
            g[abi.G_WR1], g[abi.G_WR2] = cs * 3 * v1 - sn * 3 * v2, sn * 3 * v1 + cs * 3 * v2
            out[abi.O_FN] = 1e6 * g[abi.G_DELTA]
            out[abi.O_KN] = 1e6
            out[abi.O_FN_CRIT] = out[abi.O_FN]
            _kernel_call(cls, c, g, h, out)
            outs.append(out.copy())
        return np.array(outs)

    ref = run(0.0)
    theta = 0.7
    got = run(theta)
    cs, sn = math.cos(-theta), math.sin(-theta)
    for a, b in ((abi.O_FT1, abi.O_FT2), (abi.O_FT_DAMP1, abi.O_FT_DAMP2), (abi.O_MR1, abi.O_MR2)):
        back1 = cs * got[:, a] - sn * got[:, b]
        back2 = sn * got[:, a] + cs * got[:, b]
        scale = max(np.abs(ref[:, [a, b]]).max(), 1e-300)
        err = max(np.abs(back1 - ref[:, a]).max(), np.abs(back2 - ref[:, b]).max()) / scale
        if err > 1e-9:
            raise LawBroken("contact-plane isotropy", f"outputs {a}, {b} turned by {theta} rad "
                            f"differ from the unturned ones by {err:.3g} (relative)")
    for k in (abi.O_U, abi.O_W_SLIP, abi.O_W_DAMP, abi.O_MN):
        if not np.allclose(got[:, k], ref[:, k], rtol=1e-9, atol=1e-300):
            raise LawBroken("contact-plane isotropy", f"scalar output {k} changes when the "
                            "inputs are turned about n")


def _engine_check(target, dim):
    cls = target.cls
    if dim == 2 and "twisting" in cls.slots():
        raise Skipped("twisting acts about the normal: 3D only")
    raw = _raw(target, dim)
    before = _momenta(_sim(target, raw))
    sim = _collide(target, raw)
    lin, ang, kin = _momenta(sim)
    p_scale = 2 * 4.0 / 3.0 * math.pi * RADIUS**3 * DENSITY * SPEED
    if np.abs(lin - before[0]).max() > 1e-9 * p_scale:
        raise LawBroken("momentum conserved", f"{dim}D: linear momentum {before[0].tolist()} -> "
                        f"{lin.tolist()}")
    if np.abs(ang - before[1]).max() > 1e-7 * p_scale * RADIUS:
        raise LawBroken("angular momentum conserved", f"{dim}D: {before[1].tolist()} -> "
                        f"{ang.tolist()}")
    if kin > before[2] * (1 + 1e-4):
        raise LawBroken("no energy created", f"{dim}D: kinetic energy {before[2]:.6g} J -> "
                        f"{kin:.6g} J after the collision")
    notes = [f"{dim}D: kinetic energy {before[2]:.4g} -> {kin:.4g} J, dt {sim.dt:.3g} s"]
    if dim == 3:  # the same collision in the x-z plane must give the same speeds
        other = _collide(target, _raw(target, 3, "xz"))
        s1 = np.sort(np.linalg.norm(sim.state.P.vel, axis=1))
        s2 = np.sort(np.linalg.norm(other.state.P.vel, axis=1))
        if np.abs(s1 - s2).max() > 1e-9 * SPEED:
            raise LawBroken("rotation invariance", f"speeds after the collision in the x-y plane "
                            f"{s1.tolist()} differ from those in the x-z plane {s2.tolist()}")
    return notes


@check(K, "S8_engine_2d", "in a 2D collision through the slot engine: momentum and angular "
       "momentum conserved, no energy created", engine=True)
def s8_engine_2d(target):
    return _engine_check(target, 2)


@check(K, "S9_engine_3d", "in a 3D collision through the slot engine: momentum and angular "
       "momentum conserved, no energy created, the same in any plane", engine=True)
def s9_engine_3d(target):
    return _engine_check(target, 3)
