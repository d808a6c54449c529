"""Sawtooth surfaces of triangles for rough walls in a box periodic in x and y (3D).

A sawtooth is a row of ridges along y, one every ``pitch`` along x, each of height ``height``
above its valleys (a symmetric triangle wave in x: faces at atan(2 height / pitch) to the
horizontal). It is the shear cell's rough base and lid (granflow.studies.shear_cell): the
particles in its grooves are carried with the wall, so a sheared sample fails inside the bulk
rather than slipping on a smooth face. Why triangles and not one mesh file: the surface has to
tile the periodic cell exactly, and the engine meets each triangle's nearest periodic copy
(docs/physics.md, section 8), so every triangle must be shorter than the period minus a
particle diameter along each axis; the faces are therefore cut along y into pieces no longer
than ``max_piece``. Adjacent triangles share their edges, so the engine merges a sphere's
contacts on them into one per face (``granflow.engine.mesh_merge``).

Units: m. The first vertex of the first triangle lies on a crest (the ``shear_cell``
diagnostic measures the lid-base gap between the first vertices of the two walls).
"""
from __future__ import annotations

import math

import numpy as np


def sawtooth_triangles(length_x: float, length_y: float, pitch: float, height: float,
                       crest_z: float, facing: int, max_piece: float,
                       shift_x: float = 0.0) -> np.ndarray:
    """The (n, 3, 3) triangles (m) of a sawtooth tiling [0, length_x) x [0, length_y).

    ``crest_z`` is the crests' height and ``facing`` the side the material is on: +1 (a base,
    the valleys ``height`` below the crests) or -1 (a lid, valleys above). ``pitch`` must divide
    ``length_x`` into a whole number of teeth; ``shift_x`` moves the crests along x (a lid offset
    from the base). ValueError names the bad argument."""
    for name, v in (("length_x", length_x), ("length_y", length_y), ("pitch", pitch),
                    ("height", height), ("max_piece", max_piece)):
        if not (math.isfinite(v) and v > 0.0):
            raise ValueError(f"sawtooth: {name} must be a finite length > 0 (got {v})")
    if facing not in (1, -1):
        raise ValueError(f"sawtooth: facing must be +1 (base) or -1 (lid) (got {facing})")
    teeth = length_x / pitch
    if abs(teeth - round(teeth)) > 1e-9 * teeth or round(teeth) < 1:
        raise ValueError(f"sawtooth: pitch {pitch} must divide length_x {length_x} into a "
                         f"whole number of teeth (got {teeth:.6g})")
    n_teeth = int(round(teeth))
    n_y = max(1, math.ceil(length_y / max_piece - 1e-9))
    ys = np.linspace(0.0, length_y, n_y + 1)
    valley_z = crest_z - facing * height
    tris = []
    for k in range(n_teeth):
        x_crest = shift_x + k * pitch
        # two faces per tooth: crest -> valley (half a pitch on), valley -> next crest
        for xa, za, xb, zb in ((x_crest, crest_z, x_crest + 0.5 * pitch, valley_z),
                               (x_crest + 0.5 * pitch, valley_z, x_crest + pitch, crest_z)):
            for y0, y1 in zip(ys[:-1], ys[1:], strict=True):
                a, b = (xa, y0, za), (xb, y0, zb)
                c, d = (xb, y1, zb), (xa, y1, za)
                tris.append((a, b, c))
                tris.append((a, c, d))
    return np.asarray(tris, float)
