"""Contact events on the slot engine: the ``collisions`` diagnostic in 2D (the same records as
the whole-law engine, to round-off) and in 3D (closed forms, rotation invariance, walls).

Closed forms: the Hooke + viscous head-on collision (docs/physics.md, damped oscillator).
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from granflow.analysis.analytic import hooke_dashpot_collision
from granflow.config import validate
from granflow.engine.slot_simulation import SlotSimulation
from tests.conftest import two_balls
from tests.slots.forms import as_slots

KN = 1e6       # contact stiffness of the 3D runs (N/m): particle springs 2 KN in series
RHO = 2500.0
R = 0.01


def records(sim) -> dict[str, np.ndarray]:
    (diag,) = [d for d in sim.diagnostics if d.name == "collisions"]
    return diag.table()


def ball_wall_2d(engine_slots: bool) -> dict:
    """A disk thrown at 30 degrees onto a floor segment, spin free (2D)."""
    raw = {
        "materials": {"ball": {"density": 1.0, "friction": 0.3, "kn": 1e8, "ks": 1e8}},
        "particles": [{"x": 0.0, "y": 0.5005, "radius": 0.5, "material": "ball",
                       "vx": 25.0, "vy": -43.3}],
        "walls": [{"id": "floor", "points": [[-5.0, 0.0], [5.0, 0.0]], "material": "ball"}],
        "contact_model": {"kind": "hooke"},
        "damping": [{"kind": "viscous", "beta_n": 0.3}],
        "integration": {"dt": 1e-6, "duration": 1.5e-3},
        "diagnostics": [{"kind": "collisions"}],
    }
    if engine_slots:
        raw = as_slots(raw)
        raw["diagnostics"] = [{"kind": "collisions"}]
    return raw


KN2 = 0.5e8  # contact stiffness of the 2D runs (N/m): the particles' 1e8 N/m in series


def test_2d_collisions_match_the_damped_oscillator():
    """On the slot engine alone: the head-on pair (m_eff = m / 2) and the oblique ball-wall
    impact (m_eff = m; friction does not change the linear normal law) give the closed form's
    e_n within 0.003 and t_c within 1 % (tests/test_thesis_cases.py's tolerances: the dashpot
    sees the half-step velocity, a first-order error in dt)."""
    raw = as_slots(two_balls(beta_n=0.2))
    raw["diagnostics"] = [{"kind": "collisions"}]
    for cfg, kind, share in ((raw, 0, 0.5), (ball_wall_2d(True), 1, 1.0)):
        sim = SlotSimulation(validate(cfg))
        sim.run()
        rec = records(sim)
        ref = hooke_dashpot_collision(KN2, share * sim.state.mass[0], 0.2 if kind == 0 else 0.3,
                                      tension=True)
        assert len(rec["i"]) == 1 and rec["kind"][0] == kind
        assert abs(rec["e_n"][0] - ref["e_n"]) <= 0.003
        assert rec["t_c"][0] == pytest.approx(ref["t_c"], rel=0.01)


# -- 3D -------------------------------------------------------------------------------------
CONTACT3 = {"normal": {"kind": "hooke"}, "damping": {"kind": "viscous", "beta_n": 0.2},
            "tangential": {"kind": "linear_history", "cap": "spring"},
            "fn_crit": "elastic", "lever_arm": "radius"}


def sphere_mass(r=R):
    return 4.0 / 3.0 * math.pi * r**3 * RHO


def pair3(x0, x1, v0, v1, w0=(0, 0, 0), walls=(), friction=0.3, duration=1.5e-3):
    particles = [{"x": float(x[0]), "y": float(x[1]), "z": float(x[2]), "radius": R,
                  "material": "g", "vx": float(v[0]), "vy": float(v[1]), "vz": float(v[2]),
                  "spin": [float(c) for c in w]}
                 for x, v, w in ((x0, v0, w0), (x1, v1, (0, 0, 0))) if x is not None]
    return validate({
        "dimension": 3, "gravity": [0, 0, 0],
        "materials": {"g": {"density": RHO, "friction": friction, "kn": 2 * KN, "kt": 2 * KN}},
        "contact": CONTACT3, "particles": particles, "walls": list(walls),
        "integration": {"dt": 2e-7, "duration": duration},
        "diagnostics": [{"kind": "collisions"}],
    })


def run3(cfg):
    sim = SlotSimulation(cfg)
    sim.run()
    return records(sim)


def test_3d_head_on_collision_matches_the_damped_oscillator():
    """e_n within 0.2 % and t_c within one step of the closed form (the recorder interpolates
    contact start and end inside their steps)."""
    gap = 1e-5
    rec = run3(pair3((-R - gap, 0, 0), (R + gap, 0, 0), (1.0, 0, 0), (-1.0, 0, 0)))
    ref = hooke_dashpot_collision(KN, 0.5 * sphere_mass(), 0.2, tension=True)
    assert len(rec["i"]) == 1 and rec["kind"][0] == 0
    assert rec["e_n"][0] == pytest.approx(ref["e_n"], rel=2e-3)
    assert abs(rec["t_c"][0] - ref["t_c"]) <= 2e-7
    assert rec["psi1"][0] == pytest.approx(0.0, abs=1e-12)


def _rotation(axis, angle):
    a = np.asarray(axis, float) / np.linalg.norm(axis)
    k = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return np.eye(3) + math.sin(angle) * k + (1 - math.cos(angle)) * k @ k


def test_3d_oblique_collision_records_are_rotation_invariant():
    """An oblique, spinning, frictional collision and the same one turned about an arbitrary
    axis give the same e_n, psi1, psi2, t_c (1e-9 relative): the records are frame-free."""
    x0, x1 = np.array([-0.0095, 0.01, 0.0]), np.array([0.0085, 0.0, 0.0])
    v0, v1 = np.array([1.0, -0.2, 0.1]), np.array([-0.5, 0.0, 0.0])
    w0 = np.array([0.0, 30.0, 80.0])
    base = run3(pair3(x0, x1, v0, v1, w0))
    q = _rotation((1.0, 2.0, 0.5), 0.7)
    turned = run3(pair3(q @ x0, q @ x1, q @ v0, q @ v1, q @ w0))
    assert len(base["i"]) == 1
    assert 0.1 < base["psi1"][0] and base["psi2"][0] != 0.0  # a real oblique case
    for f in ("e_n", "psi1", "psi2", "t_c", "t_force", "vn_before", "vt_before",
              "e_n_sep", "psi1_sep", "psi2_sep"):
        assert turned[f][0] == pytest.approx(base[f][0], rel=1e-9, abs=1e-12), f


def test_3d_ball_wall_collision_is_recorded_with_the_wall_row():
    """A sphere thrown onto a plane: one ball-wall record, j the wall row, e_n of the damped
    oscillator with the sphere's mass (the wall is rigid and infinitely heavy)."""
    floor = {"id": "floor", "plane": {"point": [0, 0, 0], "normal": [0, 0, 1]}, "material": "g"}
    rec = run3(pair3((0, 0, R + 1e-5), None, (0.3, 0.1, -1.0), None, walls=[floor]))
    assert len(rec["i"]) == 1 and rec["kind"][0] == 1 and rec["j"][0] == 0
    # ball and wall springs (the same material) in series: KN, against the sphere's mass
    ref = hooke_dashpot_collision(KN, sphere_mass(), 0.2, tension=True)
    assert rec["e_n"][0] == pytest.approx(ref["e_n"], rel=2e-3)
    assert rec["vn_before"][0] == pytest.approx(-1.0, rel=1e-9)


def test_3d_timeseries_records_the_force_on_a_wall():
    """A sphere settled on a plane: the timeseries' wall.floor.fz is minus its weight (1e-6
    relative; the particles' force on the wall), wall.floor.z the plane's point, and an
    unknown wall id is refused with the walls there are."""
    floor = {"id": "floor", "plane": {"point": [0, 0, 0], "normal": [0, 0, 1]}, "material": "g"}
    cfg = pair3((0, 0, R), None, (0, 0, 0), None, walls=[floor], duration=0.02)
    raw = cfg.model_dump(exclude_none=True)
    raw["gravity"] = [0.0, 0.0, -9.81]
    raw["diagnostics"].append({"kind": "timeseries", "every_steps": 1000,
                               "quantities": ["wall.floor.fz", "wall.floor.z", "wall.floor.vx"]})
    sim = SlotSimulation(validate(raw))
    sim.run()
    (ts,) = [d for d in sim.diagnostics if d.name == "timeseries"]
    fz, z, vx = np.array(ts.rows[-1])
    assert fz == pytest.approx(-9.81 * sphere_mass(), rel=1e-6)
    assert z == 0.0 and vx == 0.0
    raw["diagnostics"][-1]["quantities"] = ["wall.roof.fz"]
    with pytest.raises(ValueError, match="unknown wall 'roof'.*floor"):
        SlotSimulation(validate(raw))
