"""One contact where a sphere touches the edge or vertex that mesh triangles share (njit).

A triangle mesh is a set of separate triangle walls. A sphere on the edge two triangles share
is within reach of both, and each would push it with the full force of one contact; a sphere
over a face near an edge or vertex is also within reach of the neighbours' edges and vertices
("ghost" contacts). The wall pass therefore compares the triangle contacts of each particle
before evaluating them (``merge_triangle_contacts``): a contact is dropped when its closest
point lies on another touching triangle whose closest point is nearer to the centre (or as near,
for the one of the two first in wall order). That point is then part of the nearer triangle,
so the touch is the nearer contact's: a sphere over a face keeps the face contact, one on a
ridge or a shared vertex keeps one of the edge or vertex contacts, one in a concave groove
keeps one per face (neither face's point lies on the other). The order (distance, wall order)
is strict, so the nearest contact of a touch is never dropped.

When the contact kept is new but a dropped one was active (the sphere rolled over an edge onto
the next triangle), the dropped contact's history (shear spring, its tangent, its start time)
moves to the kept one, so the tangential force carries on across the mesh. A 2D polyline's
segments are not merged (PFC2D's rule, which the 2D thesis results follow). Only the first
``MAX_BLOCK`` wall candidates of a particle are compared. docs/physics.md, section 8.
"""
from __future__ import annotations

import math

from numba import njit

from granflow.engine.constants import WALL_TRIANGLE
from granflow.engine.rows import copy_row
from granflow.engine.walls import closest_on_triangle, image_point

MAX_BLOCK = 16   # wall candidates of one particle that the merging compares
N_SLOT = 6       # per candidate in ``slots``: closest point - centre (3), distance, touching, by
TOL = 1e-9       # same point: closer than TOL R_i (m)
N_SCRATCH = MAX_BLOCK * N_SLOT  # the length of ``slots``


@njit(cache=True)
def block_end(q_i, npairs, b0):
    """One past the last wall candidate of particle q_i[b0] (candidates sorted by particle)."""
    b1 = b0
    while b1 < npairs and q_i[b1] == q_i[b0]:
        b1 += 1
    return b1


@njit(cache=True)
def merge_triangle_contacts(b0, b1, i, P, W, wpairs, wrng, f, iv, drop, slots):
    """Mark in ``drop`` (length MAX_BLOCK, indexed by k - b0) the triangle contacts among
    particle i's wall candidates b0 <= k < b1 that repeat a nearer contact (module docstring),
    and move an active dropped contact's history to the new contact that replaces it.
    ``slots`` is scratch (N_SCRATCH). Returns the number dropped."""
    m = min(b1 - b0, MAX_BLOCK)
    for s in range(MAX_BLOCK):
        drop[s] = 0.0
    ntri = 0
    for s in range(m):
        if W.kind[wpairs.w[b0 + s]] == WALL_TRIANGLE:
            ntri += 1
    if ntri < 2:
        return 0
    pos = P.pos
    ri = P.rad[i]
    mi = P.mat[i]
    px = pos[i, 0]
    py = pos[i, 1]
    pz = pos[i, 2] if pos.shape[1] == 3 else 0.0
    ntouch = 0
    for s in range(m):
        w = wpairs.w[b0 + s]
        slots[s * N_SLOT + 4] = 0.0
        if W.kind[w] != WALL_TRIANGLE or W.act[w] == 0:
            continue
        qx, qy, qz = image_point(W.kind[w], W.geo, w, px, py, pz, f, iv)
        cx, cy, cz = closest_on_triangle(qx, qy, qz, W.geo, w)
        rx, ry, rz = cx - qx, cy - qy, cz - qz
        d = math.sqrt(rx * rx + ry * ry + rz * rz)
        if 0.0 < d < ri + wrng[mi, W.mat[w]]:
            slots[s * N_SLOT] = rx
            slots[s * N_SLOT + 1] = ry
            slots[s * N_SLOT + 2] = rz
            slots[s * N_SLOT + 3] = d
            slots[s * N_SLOT + 4] = 1.0
            ntouch += 1
    if ntouch < 2:
        return 0
    tol2 = (TOL * ri) ** 2
    ndrop = 0
    for s in range(m):
        if slots[s * N_SLOT + 4] == 0.0:
            continue
        ds = slots[s * N_SLOT + 3]
        for s2 in range(m):
            if s2 == s or slots[s2 * N_SLOT + 4] == 0.0:
                continue
            d2 = slots[s2 * N_SLOT + 3]
            if (d2 < ds or (d2 == ds and s2 < s)) and _on_triangle(
                    s, s2, b0, px, py, pz, W, wpairs, f, iv, slots, tol2):
                drop[s] = 1.0
                slots[s * N_SLOT + 5] = s2
                ndrop += 1
                break
    for s in range(m):  # an active dropped contact hands its history to the contact kept
        if drop[s] == 0.0 or wpairs.act[b0 + s] == 0:
            continue
        r = s
        while drop[r] != 0.0:  # ends: each step goes to a strictly nearer contact
            r = int(slots[r * N_SLOT + 5])
        if wpairs.act[b0 + r] == 0:
            _hand_over(wpairs, b0 + s, b0 + r)
    return ndrop


@njit(cache=True)
def _on_triangle(s, s2, b0, px, py, pz, W, wpairs, f, iv, slots, tol2):
    """Whether contact s's closest point lies on the triangle of contact s2 (seen from the
    particle's copy near s2: the offset from the centre is the same in every copy)."""
    w2 = wpairs.w[b0 + s2]
    qx, qy, qz = image_point(W.kind[w2], W.geo, w2, px, py, pz, f, iv)
    ex = qx + slots[s * N_SLOT]
    ey = qy + slots[s * N_SLOT + 1]
    ez = qz + slots[s * N_SLOT + 2]
    cx, cy, cz = closest_on_triangle(ex, ey, ez, W.geo, w2)
    dx = cx - ex
    dy = cy - ey
    dz = cz - ez
    return dx * dx + dy * dy + dz * dz < tol2


@njit(cache=True)
def _hand_over(wpairs, src, dst):
    """Contact dst continues contact src: its history, tangent, start time and stored terms."""
    wpairs.act[dst] = 1
    copy_row(wpairs.hist, dst, wpairs.hist, src)
    copy_row(wpairs.t1, dst, wpairs.t1, src)
    copy_row(wpairs.cf, dst, wpairs.cf, src)
    wpairs.t0[dst] = wpairs.t0[src]
