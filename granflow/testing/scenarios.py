"""Small 2D configs run through the slot engine (``SlotSimulation``) for the conformance
checks of contact models, dampings, wall drivers and diagnostics.

Every scenario is a plain config dict in the short form (``contact_model:`` + ``damping:``),
translated into sub-model slots by the config preset (``granflow.config.presets``) exactly as
``granflow.config.validate`` translates a user's config, and validated against the target's
registry, so the plugin under test runs as in a user's experiment, fused into the engine's
cycle. A whole law that is not built in cannot run (no engine runs a whole law): the checks
that need a run are refused with how to port it (``LawBroken``).
"""
from __future__ import annotations

import copy
import math
from dataclasses import dataclass

import numpy as np

from granflow.testing.core import LawBroken

BIG = 10**9  # "never" for sampling intervals: the capability is compiled in, nothing sampled


def material(mat, density: float, friction: float) -> dict:
    return {**mat.model_dump(mode="json"), "density": density, "friction": friction}


def masses(ex, r: float, density: float | None = None) -> float:
    return 4.0 / 3.0 * math.pi * r**3 * (density or ex.density)


def overlap_scale(target, ex, speed: float | None = None) -> float:
    """Typical overlap (m) of a collision at the example's speed, from the particle stiffness."""
    k = float(target.cls.particle_stiffness(ex.materials[0]))
    m = masses(ex, ex.radius)
    v = speed or ex.speed
    return min(v * math.sqrt(0.5 * m / (0.5 * k)) if k > 0 else 1e-3 * ex.radius, 0.1 * ex.radius)


@dataclass
class Collision:
    """Geometry of a two-body collision plus a ball hitting a wall (all knobs in one place)."""

    speed_factor: float = 1.0  # approach speed / example speed
    impact: float = 0.3  # impact parameter / (R_i + R_j)
    radius_ratio: float = 0.8  # R_j / R_i
    density_ratio: float = 1.5  # rho_j / rho_i
    friction: float | None = None  # None: the example's
    spin: float = 0.2  # initial spin of ball i, in units of speed / R_i
    wall_angle: float = 0.5  # incidence on the wall (rad from the normal)
    repeat: float = 0.0  # > 0: a second identical pair, this much further apart (m)
    wall: bool = True


def contact_scenario(target, ex, geo: Collision, safety: float = 0.02, gravity=(0.0, 0.0),
                     capabilities=("energy",), steps: int = 1) -> dict:
    """Particles 0-1 collide (materials a, b), particle 2 hits a fixed wall (material w)."""
    R = ex.radius
    Rj = R * geo.radius_ratio
    v = ex.speed * geo.speed_factor
    mu = ex.friction if geo.friction is None else geo.friction
    rng = _range(target, ex)
    gap = 0.005 * R + rng
    b = geo.impact * (R + Rj)
    dx = math.sqrt((R + Rj + gap) ** 2 - b * b)
    mats = {"a": material(ex.materials[0], ex.density, mu),
            "b": material(ex.materials[1], ex.density * geo.density_ratio, mu),
            "w": material(ex.materials[2], ex.density, mu)}
    parts = [
        {"x": -0.5 * dx, "y": 0.5 * b, "radius": R, "material": "a", "vx": 0.5 * v,
         "spin": geo.spin * v / R},
        {"x": 0.5 * dx, "y": -0.5 * b, "radius": Rj, "material": "b", "vx": -0.5 * v},
    ]
    walls = []
    if geo.wall:
        xw, yw = 20 * R, -10 * R
        parts.append({"x": xw, "y": yw + R + gap, "radius": R, "material": "a",
                      "vx": v * math.sin(geo.wall_angle), "vy": -v * math.cos(geo.wall_angle),
                      "spin": -geo.spin * v / R})
        walls.append({"id": "floor", "points": [[xw - 8 * R, yw], [xw + 8 * R, yw]],
                      "material": "w"})
    if geo.repeat:  # the same pair again, further apart: it collides after the first
        extra = geo.repeat
        for p in parts[:2]:
            q = dict(p)
            q["y"] = p["y"] + 10 * R
            q["x"] = p["x"] + math.copysign(0.5 * extra, p["x"])
            parts.append(q)
    diags = []
    if "energy" in capabilities:
        diags.append({"kind": "energy", "every_steps": BIG})
    if "contact_events" in capabilities:
        diags.append({"kind": "collisions"})
    return {"title": f"conformance: {target.label}", "gravity": list(gravity),
            "materials": mats, "particles": parts, "walls": walls,
            "contact_model": ex.params.model_dump(mode="json"),
            "integration": {"dt": "auto", "safety": safety, "steps": steps},
            "diagnostics": diags}


def _range(target, ex) -> float:
    cm = target.cls
    r = 0.0
    for i in range(3):
        for j in range(3):
            c = np.asarray(cm.pack(ex.params, ex.materials[i], ex.materials[j], i == 2 or j == 2),
                           dtype=float)
            r = max(r, float(cm.interaction_range(c)))
    return r


def build_sim(target, raw: dict):
    """A slot-engine simulation of the short-form scenario ``raw`` in the target's registry
    (the plugin under test included), its law translated into slots by the config preset."""
    from granflow.config import config_model
    from granflow.config.presets import ThirdPartyWholeLaw, slots_from_whole_law
    from granflow.engine.slot_simulation import SlotSimulation

    try:
        slots = slots_from_whole_law(raw)
    except ThirdPartyWholeLaw as exc:
        raise LawBroken("runs on the slot engine", str(exc),
                        {"contact_model": raw.get("contact_model")}) from None
    except ValueError as exc:  # e.g. a third-party contact-scope damping
        from granflow.testing.core import Skipped

        raise Skipped(f"the scenario has no slot equivalent: {exc}") from None
    cfg = config_model(target.registry).model_validate(slots)
    return SlotSimulation(cfg, registry=target.registry)


def transform(raw: dict, rot: float = 0.0, shift=(0.0, 0.0), mirror: bool = False,
              order: list[int] | None = None) -> dict:
    """The same scenario rotated by ``rot`` (rad), shifted, mirrored (x -> -x) and with its
    particles relabelled (new index k holds old particle order[k])."""
    out = copy.deepcopy(raw)
    c, s = math.cos(rot), math.sin(rot)

    def pt(x, y, move=True):
        if mirror:
            x = -x
        x, y = c * x - s * y, s * x + c * y
        return (x + shift[0], y + shift[1]) if move else (x, y)

    for p in out["particles"]:
        p["x"], p["y"] = pt(p["x"], p["y"])
        p["vx"], p["vy"] = pt(p.get("vx", 0.0), p.get("vy", 0.0), move=False)
        if mirror:
            p["spin"] = -p.get("spin", 0.0)
    for w in out["walls"]:
        w["points"] = [list(pt(*q)) for q in w["points"]]
    if order is not None:
        out["particles"] = [out["particles"][k] for k in order]
    return out


def untransform_state(pos, vel, omg, rot=0.0, shift=(0.0, 0.0), mirror=False, order=None):
    """Map a transformed run's final state back to the original frame and labels."""
    c, s = math.cos(-rot), math.sin(-rot)
    p = pos - np.asarray(shift)
    p = np.stack([c * p[:, 0] - s * p[:, 1], s * p[:, 0] + c * p[:, 1]], axis=1)
    v = np.stack([c * vel[:, 0] - s * vel[:, 1], s * vel[:, 0] + c * vel[:, 1]], axis=1)
    w = omg.copy()
    if mirror:
        p[:, 0] *= -1
        v[:, 0] *= -1
        w = -w
    if order is not None:
        inv = np.argsort(order)
        p, v, w = p[inv], v[inv], w[inv]
    return p, v, w


@dataclass
class RunTrace:
    sim: object
    e0: float  # initial kinetic energy (J)
    balance: np.ndarray  # balance after each chunk (J)
    kinetic: np.ndarray
    separated: bool
    steps: int


def run_collisions(sim, max_steps: int = 40000, chunk: int = 20, energy: bool = True,
                   range_: float = 0.0) -> RunTrace:
    """Advance until every pair that touched has separated again (or max_steps)."""
    st = sim.state
    e0 = sim.kinetic_energy()
    bal, kin = [], []
    touched = np.zeros(len(st.pos), bool)
    done = False
    chunk0 = chunk
    while sim.step < max_steps:
        sim.advance(chunk)
        if energy:
            e = sim.energies()
            bal.append(e["balance"])
            kin.append(e["kinetic"])
        if not np.all(np.isfinite(st.pos)) or not np.all(np.isfinite(st.vel)):
            break
        near = _near(sim, range_)
        touched |= near
        # nothing in contact: bigger chunks; in contact: fine sampling of the energy
        chunk = min(4 * chunk0, 2 * chunk) if not near.any() else chunk0
        if touched.all() and not near.any():
            done = True
            # a few more steps so the separation is recorded everywhere
            sim.advance(chunk)
            if energy:
                e = sim.energies()
                bal.append(e["balance"])
                kin.append(e["kinetic"])
            break
    return RunTrace(sim, e0, np.array(bal), np.array(kin), done, sim.step)


def _near(sim, range_: float) -> np.ndarray:
    """Particles closer than touching + range + a small margin to another one or a wall."""
    st = sim.state
    pos, rad = st.pos, st.rad
    n = len(pos)
    margin = 1e-6 * float(rad.max()) + range_
    near = np.zeros(n, bool)
    d = np.hypot(pos[:, None, 0] - pos[None, :, 0], pos[:, None, 1] - pos[None, :, 1])
    lim = rad[:, None] + rad[None, :] + margin
    np.fill_diagonal(d, np.inf)
    near |= (d < lim).any(axis=1)
    for k in range(len(st.wa)):
        a, b = st.wa[k], st.wb[k]
        ab = b - a
        t = np.clip(((pos - a) @ ab) / (ab @ ab), 0.0, 1.0)
        cp = a + t[:, None] * ab
        near |= np.hypot(*(pos - cp).T) < rad + margin
    return near


def require_finite(sim, law: str, inputs: dict) -> None:
    st = sim.state
    for name in ("pos", "vel", "omg"):
        a = getattr(st, name)
        if not np.all(np.isfinite(a)):
            raise LawBroken(law, f"the run produced non-finite {name} by step {sim.step}", inputs)
