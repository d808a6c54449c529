"""Walls as drawable cells for the snapshots: line segments in 2D, triangles in 3D.

The engines keep walls as analytic primitives (granflow.engine.constants ``WALL_*``: segments,
planes, triangles, cylinders, annuli, cones). Viewers such as ParaView need points and cells,
so each snapshot stores the walls present at its time as

* ``points`` (P, D) m: the cells' corner points;
* ``cells`` (C, 2) (2D: segments) or (C, 3) (3D: triangles), int64 indices into ``points``;
* ``row`` (C,) int64: the row of ``/walls`` each cell comes from (a segment of the whole-law
  engine, a primitive of the slot engine), whose ``id`` names the wall.

Curved walls are cut into ``N_AROUND`` facets around their axis. Planes and cylinders without
an end are infinite; they are drawn as a finite patch of half-width ``extent`` (m) about the
point nearest to ``centre`` (the middle of what the run holds, see ``drawing_extent``).
"""
from __future__ import annotations

import numpy as np

from granflow.engine import constants as K

N_AROUND = 32


def segment_cells(a: np.ndarray, b: np.ndarray, active: np.ndarray):
    """2D wall segments (a, b: (S, 2) end points; active: (S,) flags) as
    (points, cells, row): one cell per present segment."""
    rows = np.flatnonzero(np.asarray(active) != 0)
    points = np.empty((2 * len(rows), 2))
    points[0::2] = a[rows]
    points[1::2] = b[rows]
    cells = np.arange(2 * len(rows), dtype=np.int64).reshape(-1, 2)
    return points, cells, rows.astype(np.int64)


def drawing_extent(points: np.ndarray, radii: np.ndarray | None = None,
                   more: list[np.ndarray] = ()) -> tuple[np.ndarray, float]:
    """(centre, half-width) m of the box around ``points`` (grown by ``radii``) and the points
    in ``more``: where and how large infinite walls are drawn (half the box diagonal, plus
    10 %)."""
    pts = [np.asarray(points, float).reshape(-1, 3)]
    r = np.zeros(len(pts[0])) if radii is None else np.asarray(radii, float)
    lo = [pts[0].min(axis=0) - (r.max() if len(r) else 0.0)] if len(pts[0]) else []
    hi = [pts[0].max(axis=0) + (r.max() if len(r) else 0.0)] if len(pts[0]) else []
    for p in more:
        p = np.asarray(p, float).reshape(-1, 3)
        if len(p):
            lo.append(p.min(axis=0))
            hi.append(p.max(axis=0))
    if not lo:
        return np.zeros(3), 1.0
    lo, hi = np.min(lo, axis=0), np.max(hi, axis=0)
    half = 0.55 * float(np.linalg.norm(hi - lo))
    return 0.5 * (lo + hi), half if half > 0 else 1.0


def finite_wall_points(kind: np.ndarray, geo: np.ndarray) -> np.ndarray:
    """Points of the bounded 3D walls (triangle corners, ends of finite cylinders and cones,
    annulus centres grown by their outer radius): what ``drawing_extent`` should cover."""
    out = []
    for k, g in zip(kind, geo, strict=True):
        p, u = g[0:3], g[3:6]
        if k == K.WALL_TRIANGLE:
            out += [g[0:3], g[3:6], g[6:9]]
        elif k == K.WALL_CYLINDER and np.isfinite(g[7]):
            out += [p - g[7] * u - g[6], p + g[7] * u + g[6]]
        elif k == K.WALL_ANNULUS:
            out += [p - g[7], p + g[7]]
        elif k == K.WALL_CONE:
            for s in (g[8], g[9]):
                r = abs(g[6] + g[7] * s)
                out += [p + s * u - r, p + s * u + r]
    return np.array(out).reshape(-1, 3)


def _frame(u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Two unit vectors perpendicular to the unit vector u and to each other."""
    helper = np.array([1.0, 0, 0]) if abs(u[0]) < 0.9 else np.array([0, 1.0, 0])
    e1 = np.cross(u, helper)
    e1 /= np.linalg.norm(e1)
    return e1, np.cross(u, e1)


def _band(p, u, s0, r0, s1, r1):
    """Triangles of the surface of revolution between (s0, r0) and (s1, r1) about the axis
    through p along u: (points (2 N, 3), cells (2 N, 3))."""
    e1, e2 = _frame(u)
    phi = np.linspace(0.0, 2 * np.pi, N_AROUND, endpoint=False)
    ring = np.cos(phi)[:, None] * e1 + np.sin(phi)[:, None] * e2
    points = np.vstack([p + s0 * u + r0 * ring, p + s1 * u + r1 * ring])
    k = np.arange(N_AROUND)
    nxt = (k + 1) % N_AROUND
    lower = np.stack([k, nxt, N_AROUND + k], 1)          # two points on ring 0
    upper = np.stack([nxt, N_AROUND + nxt, N_AROUND + k], 1)  # two points on ring 1
    # a ring of radius 0 (an apex, a disk without a hole) is one point: a fan of triangles
    parts = [c for c, r in ((lower, r0), (upper, r1)) if r != 0.0]
    return points, np.vstack(parts)


def _plane(p, n, centre, half):
    e1, e2 = _frame(n)
    c = centre - np.dot(centre - p, n) * n
    corners = np.array([c + half * (sx * e1 + sy * e2)
                        for sx, sy in ((-1, -1), (1, -1), (1, 1), (-1, 1))])
    return corners, np.array([[0, 1, 2], [0, 2, 3]])


def primitive_cells(kind: int, g: np.ndarray, centre: np.ndarray, half: float):
    """One 3D wall primitive (a ``Walls.geo`` row of the given kind) as (points, triangles)."""
    p, u = g[0:3], g[3:6]
    if kind == K.WALL_TRIANGLE:
        return np.array([g[0:3], g[3:6], g[6:9]]), np.array([[0, 1, 2]])
    if kind == K.WALL_PLANE:
        return _plane(p, u, centre, half)
    if kind == K.WALL_CYLINDER:
        if np.isfinite(g[7]):
            s0, s1 = -g[7], g[7]
        else:
            mid = float(np.dot(centre - p, u))
            s0, s1 = mid - half, mid + half
        return _band(p, u, s0, g[6], s1, g[6])
    if kind == K.WALL_ANNULUS:
        return _band(p, u, 0.0, g[6], 0.0, g[7])
    if kind == K.WALL_CONE:
        return _band(p, u, g[8], g[6] + g[7] * g[8], g[9], g[6] + g[7] * g[9])
    raise ValueError(f"wall kind {kind}: no drawing for it")


def shape_cells(kind: np.ndarray, geo: np.ndarray, active: np.ndarray, dim: int,
                centre: np.ndarray | None = None, half: float = 1.0):
    """The slot engine's walls (kind, geo rows, active flags) as (points, cells, row): in 2D
    the segments (a at columns 0:2, b at 3:5), in 3D triangles (see the module docstring)."""
    rows = np.flatnonzero(np.asarray(active) != 0)
    if dim == 2:
        return segment_cells(geo[:, 0:2], geo[:, 3:5], np.asarray(active))
    centre = np.zeros(3) if centre is None else np.asarray(centre, float)
    points, cells, owner = [], [], []
    # triangles (mesh walls can have thousands) in one go, the other primitives one by one
    tri_rows = rows[np.asarray(kind)[rows] == K.WALL_TRIANGLE]
    if len(tri_rows):
        points.append(geo[tri_rows, 0:9].reshape(-1, 3))
        cells.append(np.arange(3 * len(tri_rows)).reshape(-1, 3))
        owner.append(tri_rows.astype(np.int64))
    n = 3 * len(tri_rows)
    for r in rows[np.asarray(kind)[rows] != K.WALL_TRIANGLE]:
        pts, tri = primitive_cells(int(kind[r]), geo[r], centre, half)
        points.append(pts)
        cells.append(tri + n)
        owner.append(np.full(len(tri), r, np.int64))
        n += len(pts)
    if not points:
        return np.zeros((0, 3)), np.zeros((0, 3), np.int64), np.zeros(0, np.int64)
    return np.vstack(points), np.vstack(cells).astype(np.int64), np.concatenate(owner)
