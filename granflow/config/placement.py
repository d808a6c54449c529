"""Where the particles given one by one start, checked against the domain and the walls before
anything is compiled (2D and 3D).

A particle that starts where the run cannot sensibly begin is a config error, not something
the engine quietly copes with:

- outside a periodic interval ``domain.periodic_x|y|z = [lo, hi)``: allowed ``lo <= x < hi``;
- below the sink (``domain.sink_y`` in 2D, ``sink_z`` in 3D): it would be removed at the first
  step; allowed: centre at or above the sink height;
- behind a one-sided wall (a 3D ``plane``, whose normal points to the particles' side): it is
  outside the walls;
- centred on a wall, or pressed into it by half its radius or more: allowed: the centre at
  least ``radius / 2`` from the wall's surface (an initial overlap below half the radius).

The region particles are packed (``pack``, 3D) or generated (``generate``, 2D) in must lie
inside the periodic intervals and above the sink.

Distances are to the wall's surface as the config gives it (positions of t = 0; 2D polylines,
3D planes, triangles, meshes, cylinders, annuli and cones). Units: m. Rules stated for users
in docs/config-reference.md.
"""
from __future__ import annotations

import numpy as np

MAX_LISTED = 20  # problems listed before "... (further ... not listed)"


def placement_problems(cfg) -> list[str]:
    """One line per particle that starts outside the domain, below the sink, behind or on a
    wall, and per generation region (``pack``, ``generate``) reaching outside the periodic
    domain or below the sink (empty: all placed sensibly)."""
    out = _region_problems(cfg)
    if not cfg.particles:
        return out
    dim = getattr(cfg, "dimension", 2)
    pos = np.array([(p.x, p.y, p.z)[:dim] for p in cfg.particles], dtype=np.float64)
    radius = np.array([p.radius for p in cfg.particles], dtype=np.float64)
    out += _domain_problems(cfg, pos, dim)
    out += _wall_problems(cfg, pos, radius, dim)
    if len(out) > MAX_LISTED:
        out = out[:MAX_LISTED] + [f"... ({len(out) - MAX_LISTED} further placement problems not "
                                  "listed)"]
    return out


def _domain_problems(cfg, pos: np.ndarray, dim: int) -> list[str]:
    out = []
    axes = "xyz"[:dim]
    for a, axis in enumerate(axes):
        iv = getattr(cfg.domain, f"periodic_{axis}", None)
        if iv is None:
            continue
        lo, hi = iv
        for k in np.flatnonzero((pos[:, a] < lo) | (pos[:, a] >= hi)):
            out.append(f"particles.{k}.{axis}: {pos[k, a]:g} is outside the periodic interval "
                       f"domain.periodic_{axis} = [{lo:g}, {hi:g}) (allowed: {lo:g} <= {axis} "
                       f"< {hi:g})")
    sink = cfg.domain.sink_z if dim == 3 else cfg.domain.sink_y
    if sink is not None:
        axis = axes[-1]
        for k in np.flatnonzero(pos[:, dim - 1] < sink):
            out.append(f"particles.{k}.{axis}: {pos[k, dim - 1]:g} is below the sink "
                       f"domain.sink_{axis} = {sink:g}, so the particle would be removed at the "
                       f"first step (allowed: {axis} >= {sink:g})")
    return out


def _region_extent(cfg) -> tuple[str, np.ndarray, np.ndarray] | None:
    """(key, lower corner, upper corner) of the region particles are generated or packed in;
    None without one (or when a named region is unknown: reported elsewhere)."""
    if getattr(cfg, "pack", None) is not None:
        r = cfg.pack.region
        if r.kind == "box":
            return "pack.region", np.asarray(r.lo, float), np.asarray(r.hi, float)
        base = np.asarray(r.base, float)
        half = np.array([r.radius, r.radius, 0.0])
        return "pack.region", base - half, base + half + np.array([0.0, 0.0, r.height])
    gen = getattr(cfg, "generate", None)
    if gen is not None:
        poly = gen.region
        if isinstance(poly, str):
            regions = cfg.geometry.regions() if getattr(cfg, "geometry", None) else {}
            if poly not in regions:
                return None
            poly = regions[poly]
        pts = np.asarray(poly, float)
        return "generate.region", pts.min(axis=0), pts.max(axis=0)
    return None


def _region_problems(cfg) -> list[str]:
    extent = _region_extent(cfg)
    if extent is None:
        return []
    key, lo, hi = extent
    dim = len(lo)
    axes = "xyz"[:dim]
    out = []
    for a, axis in enumerate(axes):
        iv = getattr(cfg.domain, f"periodic_{axis}", None)
        if iv is not None and (lo[a] < iv[0] or hi[a] > iv[1]):
            out.append(f"{key}: reaches {axis} = {lo[a]:g} .. {hi[a]:g}, outside the periodic "
                       f"interval domain.periodic_{axis} = [{iv[0]:g}, {iv[1]:g}) (allowed: a "
                       "region inside it)")
    sink = cfg.domain.sink_z if dim == 3 else cfg.domain.sink_y
    if sink is not None and lo[-1] < sink:
        out.append(f"{key}: reaches down to {axes[-1]} = {lo[-1]:g}, below the sink "
                   f"domain.sink_{axes[-1]} = {sink:g}: particles placed there would be removed "
                   f"at the first step (allowed: a region above {sink:g})")
    return out


def _wall_problems(cfg, pos: np.ndarray, radius: np.ndarray, dim: int) -> list[str]:
    walls = cfg.all_walls() if hasattr(cfg, "all_walls") else list(cfg.walls)
    out = []
    for w in walls:
        dist, one_sided = _distance_to_wall(w, pos, dim)
        if dist is None:
            continue
        behind = np.flatnonzero(dist < 0.0) if one_sided else np.array([], dtype=np.int64)
        near = np.flatnonzero((np.abs(dist) < 0.5 * radius) & ~(one_sided & (dist < 0.0)))
        for k in behind:
            out.append(f"particles.{k}: its centre is behind the one-sided wall '{w.id}' "
                       f"(signed distance {dist[k]:.4g} m), outside the walls (allowed: on the "
                       "side the plane's normal points to)")
        for k in near:
            out.append(f"particles.{k}: its centre is {abs(dist[k]):.4g} m from wall '{w.id}', "
                       f"overlapping it by {radius[k] - abs(dist[k]):.4g} m "
                       f"(radius {radius[k]:.4g} m; allowed: centre at least radius/2 = "
                       f"{0.5 * radius[k]:.4g} m from the wall)")
    return out


def _distance_to_wall(w, pos: np.ndarray, dim: int):
    """Distances (m) of the points ``pos`` to the wall's surface, and whether they are signed
    (a one-sided plane: negative behind it). (None, False) for a wall of the other dimension
    (reported elsewhere)."""
    if w.points is not None:
        if dim != 2:
            return None, False
        pts = np.asarray(w.points, dtype=np.float64)
        d = np.min([_segment_distance(pos, a, b) for a, b in zip(pts[:-1], pts[1:],
                                                                   strict=True)], axis=0)
        return d, False
    if dim != 3:
        return None, False
    if w.plane is not None:
        n = _unit(w.plane.normal)
        return (pos - np.asarray(w.plane.point, dtype=np.float64)) @ n, True
    if w.triangle is not None:
        return _triangle_distance(pos, np.asarray([w.triangle], dtype=np.float64)), False
    if w.mesh is not None:
        from granflow.geometry.mesh import mesh_triangles

        try:
            tri = mesh_triangles(w.mesh)
        except ValueError:
            return None, False  # an unreadable mesh is reported by the dimension checks
        return _triangle_distance(pos, tri), False
    if w.cylinder is not None:
        c = w.cylinder
        s, rho = _axial(pos, c.point, c.axis)
        half = np.inf if c.length is None else 0.5 * c.length
        return np.hypot(np.maximum(np.abs(s) - half, 0.0), rho - c.radius), False
    if w.annulus is not None:
        a = w.annulus
        h, rho = _axial(pos, a.centre, a.normal)
        return np.hypot(h, rho - np.clip(rho, a.inner_radius, a.outer_radius)), False
    if w.cone is not None:
        c = w.cone
        s, rho = _axial(pos, c.point, c.axis)
        meridian = np.stack([s, rho], axis=1)
        return _segment_distance(meridian, np.array([0.0, c.radius_start]),
                                 np.array([c.length, c.radius_end])), False
    return None, False


def _unit(v) -> np.ndarray:
    v = np.asarray(v, dtype=np.float64)
    return v / np.linalg.norm(v)


def _axial(pos: np.ndarray, point, axis) -> tuple[np.ndarray, np.ndarray]:
    """Coordinate along an axis through ``point`` and distance from it."""
    u = _unit(axis)
    rel = pos - np.asarray(point, dtype=np.float64)
    s = rel @ u
    return s, np.linalg.norm(rel - np.outer(s, u), axis=1)


def _segment_distance(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distances of points ``p`` (n, d) to the segment a-b."""
    ab = b - a
    t = np.clip((p - a) @ ab / (ab @ ab), 0.0, 1.0)
    return np.linalg.norm(p - (a + np.outer(t, ab)), axis=1)


def _triangle_distance(p: np.ndarray, tri: np.ndarray) -> np.ndarray:
    """Distances of points ``p`` (n, 3) to the nearest of the triangles ``tri`` (m, 3, 3): the
    distance to the plane where the projection falls inside, else to the nearest edge."""
    best = np.full(len(p), np.inf)
    for a, b, c in tri:
        n = np.cross(b - a, c - a)
        n /= np.linalg.norm(n)
        h = (p - a) @ n
        q = p - np.outer(h, n)
        inside = np.ones(len(p), dtype=bool)
        for u, v in ((a, b), (b, c), (c, a)):
            inside &= (np.cross(v - u, q - u) @ n) >= 0.0
        edge = np.min([_segment_distance(p, a, b), _segment_distance(p, b, c),
                       _segment_distance(p, c, a)], axis=0)
        best = np.minimum(best, np.where(inside, np.abs(h), edge))
    return best
