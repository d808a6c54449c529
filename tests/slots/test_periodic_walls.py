"""Walls in a periodic domain: a particle meets a wall's nearest periodic copy
(granflow/engine/walls.py ``image_point``), so a triangle or segment that straddles the
periodic boundary keeps its contact when the particle is wrapped into the box at a rebuild.

Each test slides a particle across the boundary on a wall piece that straddles it and compares
the run with the same run on a wall that needs no copy (a plane, or a segment longer than the
period): the contact geometry is the same (the projection onto the surface), so the two runs
agree to rounding (1e-9 m, 1e-9 m/s over 25,000 steps). Before copies existed, the wrapped
particle lost its wall contact and the run stopped ("active contacts vanished").
"""
from __future__ import annotations

import numpy as np
import pytest

from granflow.config import validate
from granflow.engine import constants as K
from granflow.engine.slot_simulation import SlotSimulation
from granflow.engine.walls import image_point

R = 0.01
RHO = 2500.0
LENGTH = 0.08  # the period in x (m): three cells of 2 R + skin
CONTACT = {"normal": {"kind": "hooke"}, "damping": {"kind": "viscous", "beta_n": 0.5},
           "tangential": {"kind": "linear_history"}}


def _run(dim, wall):
    """A particle resting on ``wall`` 5 mm before the periodic boundary x = LENGTH, sliding at
    0.3 m/s in +x for 0.05 s (it crosses the boundary after 17 ms): the final state."""
    up = [0.0, 0.0, -9.81] if dim == 3 else [0.0, -9.81]
    mass = (4.0 / 3.0 if dim == 3 else 1.0) * np.pi * R ** dim * RHO
    p = {"x": LENGTH - 0.005, "y": R - mass * 9.81 / 1e6, "radius": R, "material": "g",
         "vx": 0.3}
    if dim == 3:
        p.update(y=0.0, z=R - mass * 9.81 / 1e6)
    cfg = validate({
        "dimension": dim, "gravity": up,
        "domain": {"periodic_x": [0.0, LENGTH]},
        "materials": {"g": {"density": RHO, "friction": 0.5, "kn": 2e6, "kt": 2e6}},
        "contact": CONTACT, "particles": [p],
        "walls": [dict(wall, id="floor", material="g")],
        "integration": {"dt": 2e-6, "duration": 0.05},
    })
    sim = SlotSimulation(cfg)
    sim.run()
    st = sim.state
    assert st.S.i[K.I_NREBUILDS] > 5  # the particle was wrapped at a rebuild
    assert st.S.i[K.I_NWCONTACTS] == 1
    return st.P.pos.copy(), st.P.vel.copy(), st.P.omg.copy()


def _assert_same(a, b):
    for x, y in zip(a, b, strict=True):
        np.testing.assert_allclose(x, y, rtol=0, atol=1e-9)


def test_sphere_sliding_across_the_boundary_on_a_straddling_triangle():
    # at y = 0 the triangle covers 0.057 < x < 0.113 (the sphere's path, wrapped: x > 0.075
    # and x < 0.01); its centre is at x = 0.085, outside the box
    tri = {"triangle": [[0.04, -0.05, 0.0], [0.13, -0.05, 0.0], [0.085, 0.08, 0.0]]}
    plane = {"plane": {"point": [0.0, 0.0, 0.0], "normal": [0.0, 0.0, 1.0]}}
    on_triangle = _run(3, tri)
    assert on_triangle[0][0, 0] < 0.02  # crossed the boundary and was wrapped
    _assert_same(on_triangle, _run(3, plane))


def test_disk_sliding_across_the_boundary_on_a_straddling_segment():
    piece = {"points": [[0.06, 0.0], [0.10, 0.0]]}
    long = {"points": [[-1.0, 0.0], [1.0, 0.0]]}
    on_piece = _run(2, piece)
    assert on_piece[0][0, 0] < 0.02
    _assert_same(on_piece, _run(2, long))


@pytest.mark.parametrize("x, expected", [(0.079, 0.079), (0.001, 0.081), (0.05, 0.05),
                                         (0.039, 0.119)])
def test_image_point_takes_the_copy_whose_centre_is_nearest(x, expected):
    """A segment from x = 0.06 to 0.10 (centre 0.08) in a period of 0.08: a point more than
    half a period from the centre is moved by whole periods towards it; planes never are."""
    geo = np.zeros((1, 12))
    geo[0, :6] = [0.06, 0.0, 0.0, 0.10, 0.0, 0.0]
    f = np.zeros(K.N_F)
    f[K.F_PLO], f[K.F_PHI] = 0.0, LENGTH
    iv = np.zeros(K.N_I, np.int64)
    iv[K.I_PER] = 1
    qx, qy, _ = image_point(K.WALL_SEGMENT, geo, 0, x, 0.3, 0.0, f, iv)
    assert qx == pytest.approx(expected, abs=1e-15)
    assert qy == 0.3  # y is not periodic
    assert image_point(K.WALL_PLANE, geo, 0, x, 0.3, 0.0, f, iv)[0] == x
