"""One contact where a sphere touches an edge or vertex that triangles share
(granflow/engine/mesh_merge.py), on the 3D slot engine.

A flat mesh must act like a plane: the same trajectory to rounding (1e-9 m, 1e-9 m/s) for a
sphere that slides and rolls across its edges and past a vertex six triangles share (without
merging, the neighbours' "ghost" edge contacts push it up and sideways, and the shear spring
restarts at every edge). On a convex ridge a resting sphere has one contact carrying its
weight; in a concave groove it keeps one per face.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from granflow.config import validate
from granflow.engine import constants as K
from granflow.engine.slot_simulation import SlotSimulation

R = 0.01
RHO = 2500.0
KN = 2e6  # particle stiffness (N/m): the ball-wall contact stiffness is KN / 2 (series)
MASS = 4.0 / 3.0 * math.pi * R**3 * RHO
CONTACT = {"normal": {"kind": "hooke"}, "damping": {"kind": "viscous", "beta_n": 0.5},
           "tangential": {"kind": "linear_history"}}


def _run(walls, x, y, z, vx=0.0, duration=0.05, friction=0.5):
    cfg = validate({
        "dimension": 3, "gravity": [0.0, 0.0, -9.81],
        "materials": {"g": {"density": RHO, "friction": friction, "kn": KN, "kt": KN}},
        "contact": CONTACT,
        "particles": [{"x": x, "y": y, "z": z, "radius": R, "material": "g", "vx": vx}],
        "walls": [dict(w, id=f"w{k}", material="g") for k, w in enumerate(walls)],
        "integration": {"dt": 2e-6, "duration": duration},
    })
    sim = SlotSimulation(cfg)
    sim.run()
    return sim


def _fan(n=6, size=0.1):
    """n triangles around the origin in the plane z = 0 (a flat hexagon for n = 6)."""
    pts = [(size * math.cos(2 * math.pi * k / n), size * math.sin(2 * math.pi * k / n), 0.0)
           for k in range(n + 1)]
    return [{"triangle": [[0.0, 0.0, 0.0], list(pts[k]), list(pts[k + 1])]} for k in range(n)]


def _state(sim):
    P = sim.state.P
    return P.pos.copy(), P.vel.copy(), P.omg.copy()


def test_flat_mesh_acts_like_a_plane_across_edges_and_a_shared_vertex():
    """The sphere starts 1e-5 m beside a spoke (within reach of the neighbour's edge), slides
    at 0.5 m/s, turns to rolling and passes 1e-5 m from the vertex the six triangles share."""
    z0 = R - MASS * 9.81 / (KN / 2)
    plane = [{"plane": {"point": [0.0, 0.0, 0.0], "normal": [0.0, 0.0, 1.0]}}]
    on_mesh = _run(_fan(), -0.015, 1e-5, z0, vx=0.5)
    on_plane = _run(plane, -0.015, 1e-5, z0, vx=0.5)
    assert on_mesh.state.P.pos[0, 0] > 0.002  # it went past the vertex
    assert on_mesh.state.S.i[K.I_NWCONTACTS] == 1
    for a, b in zip(_state(on_mesh), _state(on_plane), strict=True):
        np.testing.assert_allclose(a, b, rtol=0, atol=1e-9)


def _roof(slope_deg, ridge_up):
    """Two long triangles meeting along the y axis at z = 0, sloping down (a ridge) or up (a
    groove) at slope_deg either side."""
    s = math.tan(math.radians(slope_deg)) * 0.1 * (-1.0 if ridge_up else 1.0)
    a, b = [0.0, -0.3, 0.0], [0.0, 0.3, 0.0]
    return [{"triangle": [a, b, [-0.1, 0.0, s]]}, {"triangle": [b, a, [0.1, 0.0, s]]}]


def test_sphere_resting_on_a_convex_ridge_has_one_contact_carrying_its_weight():
    k = KN / 2
    sim = _run(_roof(20.0, ridge_up=True), 0.0, 0.0, R, duration=0.03)
    assert sim.state.S.i[K.I_NWCONTACTS] == 1
    overlap = R - sim.state.P.pos[0, 2]
    assert overlap == pytest.approx(MASS * 9.81 / k, rel=1e-3)  # two contacts: half of it


def test_sphere_in_a_concave_groove_keeps_one_contact_per_face():
    """Frictionless (so the faces push along their normals only, 30 deg from vertical):
    2 F cos 30 = m g, F = k d."""
    k = KN / 2
    theta = math.radians(30.0)
    sim = _run(_roof(30.0, ridge_up=False), 0.0, 0.0, R / math.cos(theta), duration=0.03,
               friction=0.0)
    assert sim.state.S.i[K.I_NWCONTACTS] == 2
    # the centre's height above the groove line is (R - d) / cos(theta)
    d = R - sim.state.P.pos[0, 2] * math.cos(theta)
    assert d == pytest.approx(MASS * 9.81 / (2 * math.cos(theta) * k), rel=1e-3)
