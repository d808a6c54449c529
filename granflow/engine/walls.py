"""Ball-wall contact geometry (njit): the normal and distance from a wall to a sphere centre.

Each wall kind is a row of ``Walls.geo`` (columns in engine/constants.py). ``wall_normal``
returns (n_x, n_y, n_z, dist): the unit normal from the wall to the centre and the centre's
distance from the wall, so the overlap is R - dist. Planes are one-sided (dist may be negative:
a centre behind the plane still gets pushed back along the normal); the other kinds are
two-sided surfaces (cones: the lateral surface of a truncated cone; meshes: triangles). A
moving wall translates (``translate``): its points move, axes do not.

In a periodic domain every wall but a plane repeats with the period (``image_point``): a
particle meets the copy whose centre is nearest to it along each periodic axis, so a triangle
or a segment that straddles the periodic boundary keeps its contacts when the particle is
wrapped into the box (docs/physics.md, section 8).
"""
from __future__ import annotations

import math

from numba import njit

from granflow.engine.constants import (
    F_PHI,
    F_PLO,
    I_PER,
    WALL_ANNULUS,
    WALL_CONE,
    WALL_CYLINDER,
    WALL_PLANE,
    WALL_SEGMENT,
    WALL_TRIANGLE,
)


@njit
def _towards(px, py, pz, cx, cy, cz):
    dx = px - cx
    dy = py - cy
    dz = pz - cz
    d = math.sqrt(dx * dx + dy * dy + dz * dz)
    if d == 0.0:
        return 0.0, 0.0, 0.0, math.inf  # centre on the surface: no defined normal
    return dx / d, dy / d, dz / d, d


@njit(cache=True)
def closest_on_triangle(px, py, pz, geo, row):
    """The point of the triangle in row ``row`` of geo (vertices at columns 0:3, 3:6, 6:9)
    closest to p (Ericson, Real-Time Collision Detection, 5.1.5)."""
    ax, ay, az = geo[row, 0], geo[row, 1], geo[row, 2]
    abx, aby, abz = geo[row, 3] - ax, geo[row, 4] - ay, geo[row, 5] - az
    acx, acy, acz = geo[row, 6] - ax, geo[row, 7] - ay, geo[row, 8] - az
    apx, apy, apz = px - ax, py - ay, pz - az
    d1 = abx * apx + aby * apy + abz * apz
    d2 = acx * apx + acy * apy + acz * apz
    if d1 <= 0.0 and d2 <= 0.0:
        return ax, ay, az
    bpx, bpy, bpz = px - geo[row, 3], py - geo[row, 4], pz - geo[row, 5]
    d3 = abx * bpx + aby * bpy + abz * bpz
    d4 = acx * bpx + acy * bpy + acz * bpz
    if d3 >= 0.0 and d4 <= d3:
        return geo[row, 3], geo[row, 4], geo[row, 5]
    vc = d1 * d4 - d3 * d2
    if vc <= 0.0 and d1 >= 0.0 and d3 <= 0.0:
        v = d1 / (d1 - d3)
        return ax + v * abx, ay + v * aby, az + v * abz
    cpx, cpy, cpz = px - geo[row, 6], py - geo[row, 7], pz - geo[row, 8]
    d5 = abx * cpx + aby * cpy + abz * cpz
    d6 = acx * cpx + acy * cpy + acz * cpz
    if d6 >= 0.0 and d5 <= d6:
        return geo[row, 6], geo[row, 7], geo[row, 8]
    vb = d5 * d2 - d1 * d6
    if vb <= 0.0 and d2 >= 0.0 and d6 <= 0.0:
        w = d2 / (d2 - d6)
        return ax + w * acx, ay + w * acy, az + w * acz
    va = d3 * d6 - d5 * d4
    if va <= 0.0 and (d4 - d3) >= 0.0 and (d5 - d6) >= 0.0:
        w = (d4 - d3) / ((d4 - d3) + (d5 - d6))
        return (geo[row, 3] + w * (geo[row, 6] - geo[row, 3]),
                geo[row, 4] + w * (geo[row, 7] - geo[row, 4]),
                geo[row, 5] + w * (geo[row, 8] - geo[row, 5]))
    denom = 1.0 / (va + vb + vc)
    v = vb * denom
    w = vc * denom
    return ax + abx * v + acx * w, ay + aby * v + acy * w, az + abz * v + acz * w


@njit
def _axial(px, py, pz, geo, row):
    """(s, radial vector, its length) of p about the axis of row ``row`` of geo (through columns
    0:3, along 3:6)."""
    wx, wy, wz = px - geo[row, 0], py - geo[row, 1], pz - geo[row, 2]
    s = wx * geo[row, 3] + wy * geo[row, 4] + wz * geo[row, 5]
    rx, ry, rz = wx - s * geo[row, 3], wy - s * geo[row, 4], wz - s * geo[row, 5]
    return s, rx, ry, rz, math.sqrt(rx * rx + ry * ry + rz * rz)


@njit(cache=True)
def _centre(kind, geo, row, a):
    """Coordinate a of the centre of wall row ``row``: the copy of the wall a particle meets
    in a periodic domain is the one whose centre is nearest (``image_point``)."""
    if kind == WALL_SEGMENT:
        return 0.5 * (geo[row, a] + geo[row, 3 + a])
    if kind == WALL_TRIANGLE:
        return (geo[row, a] + geo[row, 3 + a] + geo[row, 6 + a]) / 3.0
    if kind == WALL_CONE:  # the middle of the axis between the surface's ends
        return geo[row, a] + 0.5 * (geo[row, 8] + geo[row, 9]) * geo[row, 3 + a]
    return geo[row, a]  # cylinder, annulus: the axis point, their centre


@njit(cache=True)
def image_point(kind, geo, row, px, py, pz, f, iv):
    """The point p moved by whole periods along each periodic axis (``iv[I_PER + a]``, the
    intervals in f[F_PLO + a], f[F_PHI + a]) to within half a period of the wall's centre,
    so that the distance to it is the distance to the wall's nearest periodic copy. Planes,
    one-sided and unbounded, have no copies: p unchanged (as without periodic axes)."""
    if kind == WALL_PLANE:
        return px, py, pz
    return (_nearest_copy(px, kind, geo, row, 0, f, iv),
            _nearest_copy(py, kind, geo, row, 1, f, iv),
            _nearest_copy(pz, kind, geo, row, 2, f, iv))


@njit(cache=True)
def _nearest_copy(x, kind, geo, row, a, f, iv):
    """Coordinate a of p moved by whole periods to within half a period of the wall's centre
    (unchanged along an axis that is not periodic)."""
    if not iv[I_PER + a]:
        return x
    length = f[F_PHI + a] - f[F_PLO + a]
    return x - length * math.floor((x - _centre(kind, geo, row, a)) / length + 0.5)


@njit(cache=True)  # engine-only dependencies: see kernel_cache.sanitise_engine_cache
def wall_normal(kind, geo, row, px, py, pz):
    """(n_x, n_y, n_z, dist) from the wall in row ``row`` of ``Walls.geo`` (of the given kind)
    to the point p (see the module docstring). Rows are indexed, not sliced: no array view (and no
    reference counting) per contact."""
    if kind == WALL_PLANE:
        dist = ((px - geo[row, 0]) * geo[row, 3] + (py - geo[row, 1]) * geo[row, 4]
                + (pz - geo[row, 2]) * geo[row, 5])
        return geo[row, 3], geo[row, 4], geo[row, 5], dist
    if kind == WALL_SEGMENT:
        ex = geo[row, 3] - geo[row, 0]
        ey = geo[row, 4] - geo[row, 1]
        s = ((px - geo[row, 0]) * ex + (py - geo[row, 1]) * ey) / (ex * ex + ey * ey)
        s = min(max(s, 0.0), 1.0)
        return _towards(px, py, pz, geo[row, 0] + s * ex, geo[row, 1] + s * ey, 0.0)
    if kind == WALL_TRIANGLE:
        cx, cy, cz = closest_on_triangle(px, py, pz, geo, row)
        return _towards(px, py, pz, cx, cy, cz)
    if kind == WALL_CYLINDER:
        s, rx, ry, rz, rho = _axial(px, py, pz, geo, row)
        if rho == 0.0:
            return 0.0, 0.0, 0.0, math.inf
        s = min(max(s, -geo[row, 7]), geo[row, 7])
        f = geo[row, 6] / rho
        return _towards(px, py, pz, geo[row, 0] + s * geo[row, 3] + f * rx,
                        geo[row, 1] + s * geo[row, 4] + f * ry,
                        geo[row, 2] + s * geo[row, 5] + f * rz)
    if kind == WALL_ANNULUS:
        s, rx, ry, rz, rho = _axial(px, py, pz, geo, row)
        rc = min(max(rho, geo[row, 6]), geo[row, 7])
        f = rc / rho if rho > 0.0 else 0.0
        return _towards(px, py, pz, geo[row, 0] + f * rx, geo[row, 1] + f * ry, geo[row, 2] + f * rz)
    if kind == WALL_CONE:
        # in the half-plane (s, rho) of p the surface is the segment from (s0, r(s0)) to
        # (s1, r(s1)), r(s) = r0 + slope s: the closest point of that segment
        s, rx, ry, rz, rho = _axial(px, py, pz, geo, row)
        s0, s1, r0, slope = geo[row, 8], geo[row, 9], geo[row, 6], geo[row, 7]
        a0 = r0 + slope * s0
        es = s1 - s0
        er = slope * es
        u = ((s - s0) * es + (rho - a0) * er) / (es * es + er * er)
        u = min(max(u, 0.0), 1.0)
        sc = s0 + u * es
        rc = a0 + u * er
        if rho == 0.0:
            if rc > 0.0:
                return 0.0, 0.0, 0.0, math.inf  # on the axis inside a ring: no defined normal
            f = 0.0
        else:
            f = rc / rho
        return _towards(px, py, pz, geo[row, 0] + sc * geo[row, 3] + f * rx,
                        geo[row, 1] + sc * geo[row, 4] + f * ry,
                        geo[row, 2] + sc * geo[row, 5] + f * rz)
    return 0.0, 0.0, 0.0, math.inf


@njit(cache=True)
def translate(kind, g, dx, dy, dz):
    """Move wall row g by (dx, dy, dz) m."""
    g[0] += dx
    g[1] += dy
    g[2] += dz
    if kind == WALL_SEGMENT or kind == WALL_TRIANGLE:
        g[3] += dx
        g[4] += dy
        g[5] += dz
    if kind == WALL_TRIANGLE:
        g[6] += dx
        g[7] += dy
        g[8] += dz
