"""Triangle meshes for 3D walls, read with trimesh (STL and the other formats it knows).

``mesh_triangles(spec)`` returns the triangles of a config's ``mesh`` wall as an (n, 3, 3)
array in metres (the file's coordinates times ``scale`` plus ``offset``). A relative file is
taken from the current folder; reading a config file makes it relative to that file's folder
first (``granflow.config.loader.FILE_KEYS``). Degenerate (zero-area) triangles are dropped:
they have no normal.
"""
from __future__ import annotations

from functools import lru_cache
from pathlib import Path

import numpy as np


def mesh_triangles(spec) -> np.ndarray:
    """(n, 3, 3) triangle vertices (m) of a ``Mesh`` spec; ValueError with the reason."""
    tri = _read(str(Path(spec.file).resolve()))
    return tri * spec.scale + np.asarray(spec.offset, float)


@lru_cache(maxsize=16)
def _read(path: str) -> np.ndarray:
    if not Path(path).is_file():
        raise ValueError(f"no such mesh file: {path}")
    try:
        import trimesh
    except ImportError:
        raise ValueError("reading a mesh needs trimesh: pip install 'granflow[mesh]'") from None
    try:
        mesh = trimesh.load(path, force="mesh", process=False)
        tri = np.asarray(mesh.triangles, float)
    except Exception as exc:  # noqa: BLE001 - trimesh raises many kinds on a bad file
        raise ValueError(f"{path} is not a readable triangle mesh ({type(exc).__name__}: "
                         f"{exc})") from None
    if tri.ndim != 3 or tri.shape[1:] != (3, 3) or len(tri) == 0:
        raise ValueError(f"{path} holds no triangles")
    if not np.all(np.isfinite(tri)):
        raise ValueError(f"{path} has non-finite vertex coordinates")
    area2 = np.linalg.norm(np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]), axis=1)
    tri = tri[area2 > 1e-12 * max(float(area2.max()), 1e-300)]
    tri.setflags(write=False)
    return tri
