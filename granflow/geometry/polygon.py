"""Vectorised helpers on 2D polygons.

Polygon-polygon intersections (set-up time: exclusion regions, porosity regions) go through
shapely; the per-point tests stay here in numpy (and numba), and the exact area of a disk
inside a polygon is granflow_plugins.diagnostics.porosity.disk_polygon_area (closed form,
which shapely would only approximate with a buffered polygon).

A polygon is a ``(k, 2)`` float array of vertices in metres, implicitly closed (the last vertex
joins the first); either orientation. A two-vertex "polygon" is a line segment: it has zero area
and contains no point, but has a boundary (this is how a thin two-sided baffle is excluded from
particle generation).

The ``_nb`` functions at the end are the same tests for one point, compiled with numba, for the
particle generator's inner loop.
"""
from __future__ import annotations

import numpy as np
from numba import njit

__all__ = ["as_polygon", "area", "signed_area", "contains", "distance_to_boundary",
           "bounding_box", "intersection_area"]


def as_polygon(poly) -> np.ndarray:
    """``poly`` as a ``(k, 2)`` float64 array (k >= 2, finite coordinates in m)."""
    p = np.asarray(poly, dtype=np.float64)
    if p.ndim != 2 or p.shape[1] != 2 or p.shape[0] < 2:
        raise ValueError("a polygon is a (k, 2) array of vertices with k >= 2, got shape "
                         f"{p.shape}")
    if not np.all(np.isfinite(p)):
        raise ValueError("polygon vertices must be finite")
    return p


def _points(pts) -> np.ndarray:
    q = np.asarray(pts, dtype=np.float64)
    if q.ndim == 1 and q.shape[0] == 2:
        q = q[None, :]
    if q.ndim != 2 or q.shape[1] != 2:
        raise ValueError(f"points are an (n, 2) array, got shape {q.shape}")
    return q


def signed_area(poly) -> float:
    """Shoelace area (m^2): positive for counter-clockwise vertices, negative for clockwise."""
    p = as_polygon(poly)
    x, y = p[:, 0], p[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))


def area(poly) -> float:
    """Enclosed area (m^2), the absolute shoelace sum; 0 for a segment."""
    return abs(signed_area(poly))


def bounding_box(poly) -> tuple[float, float, float, float]:
    """``(xmin, ymin, xmax, ymax)`` of the vertices (m)."""
    p = as_polygon(poly)
    return (float(p[:, 0].min()), float(p[:, 1].min()), float(p[:, 0].max()),
            float(p[:, 1].max()))


def contains(poly, pts) -> np.ndarray:
    """Whether each point (``(n, 2)``, m) is inside the polygon, by the even-odd rule; ``(n,)``
    bool. Points exactly on the boundary may go either way; a segment contains nothing."""
    p = as_polygon(poly)
    q = _points(pts)
    if p.shape[0] < 3:
        return np.zeros(q.shape[0], dtype=bool)
    ax, ay = p[:, 0][None, :], p[:, 1][None, :]
    bx, by = np.roll(p[:, 0], -1)[None, :], np.roll(p[:, 1], -1)[None, :]
    px, py = q[:, 0][:, None], q[:, 1][:, None]
    straddles = (ay > py) != (by > py)
    with np.errstate(divide="ignore", invalid="ignore"):
        x_cross = ax + (py - ay) * (bx - ax) / (by - ay)
    crossings = straddles & (px < x_cross)
    return (np.count_nonzero(crossings, axis=1) % 2) == 1


def distance_to_boundary(poly, pts) -> np.ndarray:
    """Smallest distance (m) from each point (``(n, 2)``, m) to any edge of the polygon;
    ``(n,)``, the same inside and outside."""
    p = as_polygon(poly)
    q = _points(pts)
    a = p if p.shape[0] > 2 else p[:1]          # a segment has one edge, not two
    b = np.roll(p, -1, axis=0)[: a.shape[0]]
    d = b - a                                   # (k, 2)
    len2 = np.einsum("ij,ij->i", d, d)
    rel = q[:, None, :] - a[None, :, :]         # (n, k, 2)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = np.einsum("nkj,kj->nk", rel, d) / len2[None, :]
    t = np.where(len2[None, :] > 0, np.clip(t, 0.0, 1.0), 0.0)
    foot = rel - t[:, :, None] * d[None, :, :]
    return np.sqrt(np.min(np.einsum("nkj,nkj->nk", foot, foot), axis=1))


def intersection_area(p, q) -> float:
    """Area (m^2) of the intersection of two simple polygons (either may be non-convex, either
    orientation), by shapely (GEOS) at set-up time; 0 when either is a segment. A polygon
    whose edges cross is refused (its interior is ambiguous)."""
    import shapely

    p, q = as_polygon(p), as_polygon(q)
    if p.shape[0] < 3 or q.shape[0] < 3:
        return 0.0
    # subnormal coordinates (|x| < 2.2e-308 m) flushed to 0: GEOS's predicates lose them and
    # returned half the area for a triangle with a vertex at x = 5e-324
    p, q = (np.where(np.abs(v) < np.finfo(float).tiny, 0.0, v) for v in (p, q))
    shapes = [shapely.Polygon(v) for v in (p, q)]
    for v, shape in zip((p, q), shapes, strict=True):
        if not shape.is_valid:
            raise ValueError(f"polygon {v.tolist()} is not simple ({shapely.is_valid_reason(shape)})"
                             ": give its vertices in order around it, without crossing edges")
    return float(shapely.intersection(*shapes).area)


# --- single-point kernels for numba ------------------------------------------------------------

@njit(cache=True)
def contains_nb(verts, lo, hi, px, py):
    """Even-odd test of (px, py) against the polygon ``verts[lo:hi]`` (needs hi - lo >= 3)."""
    inside = False
    if hi - lo < 3:
        return False
    j = hi - 1
    for i in range(lo, hi):
        ax, ay = verts[j, 0], verts[j, 1]
        bx, by = verts[i, 0], verts[i, 1]
        if (ay > py) != (by > py):
            if px < ax + (py - ay) * (bx - ax) / (by - ay):
                inside = not inside
        j = i
    return inside


@njit(cache=True)
def distance_nb(verts, lo, hi, px, py):
    """Smallest distance from (px, py) to an edge of the polygon ``verts[lo:hi]`` (a segment
    when hi - lo == 2)."""
    best = np.inf
    n = hi - lo
    n_edges = 1 if n == 2 else n
    for e in range(n_edges):
        i = lo + e
        k = lo + (e + 1) % n
        ax, ay = verts[i, 0], verts[i, 1]
        dx, dy = verts[k, 0] - ax, verts[k, 1] - ay
        rx, ry = px - ax, py - ay
        len2 = dx * dx + dy * dy
        t = 0.0
        if len2 > 0.0:
            t = (rx * dx + ry * dy) / len2
            t = min(max(t, 0.0), 1.0)
        fx, fy = rx - t * dx, ry - t * dy
        d2 = fx * fx + fy * fy
        if d2 < best:
            best = d2
    return np.sqrt(best)


def check_region(v, what: str, need_area: bool = True):
    """Validate a region given in a config: a (non-empty) region name, or a polygon of at least
    3 vertices with, if ``need_area``, a non-zero area. Returns it unchanged."""
    if isinstance(v, str):
        if not v:
            raise ValueError(f"{what}: give a region name or a list of [x, y] vertices")
        return v
    if len(v) < 3:
        raise ValueError(f"{what}: a polygon needs at least 3 vertices, got {len(v)}")
    if need_area and not area(np.asarray(v, float)) > 0:
        raise ValueError(f"{what} {[list(p) for p in v]}: the polygon has zero area")
    return v
