"""Reading the snapshots of an output file (layout in docs/output-format.md): the H5MD layout
written now (``/particles/all``, granflow/io/h5md.py) and the two layouts before it (one group
``/snapshots/<k>`` per snapshot).

Every reader in granflow goes through ``snapshot_count``, ``snapshot_times`` and
``read_snapshot``, which give every snapshot the same shape whatever the layout: velocity and
force (N, 3) (z = 0 in 2D), ``material`` (the H5MD ``species``), id (the config index),
removed (0 where not stored), and the wall cells when stored (else ``None``). Files of the
earliest layout hold 2D velocity and force as (N, 2) and no id, removed or wall cells.
"""
from __future__ import annotations

import numpy as np

from granflow.io import h5md

# the per-snapshot wall datasets of the layout before H5MD
LEGACY_WALL_DATASETS = ("wall_points", "wall_cells", "wall_row")


def is_legacy(f) -> bool:
    """Whether an open h5py file holds its snapshots in the layout before H5MD."""
    return "snapshots" in f and h5md.PARTICLES not in f


def _legacy_names(f) -> list[str]:
    return sorted(f["snapshots"].keys())


def snapshot_count(f) -> int:
    """The number of snapshots of an open h5py file (0 if none)."""
    return len(_legacy_names(f)) if is_legacy(f) else h5md.frame_count(f)


def snapshot_times(f) -> np.ndarray:
    """The times (s) of the snapshots of an open h5py file, in order."""
    if is_legacy(f):
        return np.array([f["snapshots"][k].attrs["time"] for k in _legacy_names(f)], float)
    if not h5md.frame_count(f):
        return np.zeros(0)
    return f[h5md.PARTICLES]["position/time"][()]


def _read_legacy(f, k: int) -> dict:
    g = f["snapshots"][_legacy_names(f)[k]]
    out = {name: g[name][()] for name in g if name not in LEGACY_WALL_DATASETS}
    out["time"] = float(g.attrs["time"])
    out["walls"] = (tuple(g[name][()] for name in LEGACY_WALL_DATASETS)
                    if all(name in g for name in LEGACY_WALL_DATASETS) else None)
    return out


def _read_h5md(f, k: int) -> dict:
    g = f[h5md.PARTICLES]
    out = {h5md.SNAPSHOT_NAMES.get(name, name): g[name]["value"][k] for name in g
           if name != "box"}
    dim = int(g["box"].attrs["run_dimension"]) if "box" in g else out["position"].shape[1]
    out["position"] = out["position"][:, :dim]  # 2D runs are stored with z = 0
    out["time"] = float(g["position/time"][k])
    out["step"] = int(g["position/step"][k])
    out["walls"] = h5md.read_walls(f, k)
    return out


def read_snapshot(f, k: int) -> dict:
    """Snapshot ``k`` (0 the first; negative counts from the end) of an open h5py file as a
    dict of arrays: time (s), position (N, D), velocity and force (N, 3), spin ((N,) in 2D,
    (N, 3) in 3D), radius, material, id, removed, and walls = (points, cells, row) or None
    (see granflow/io/wall_mesh.py); ``step`` too where the file stores it."""
    n_snaps = snapshot_count(f)
    if not -n_snaps <= k < n_snaps:
        raise IndexError(f"snapshot {k}: the file has {n_snaps} snapshots "
                         f"(allowed: {-n_snaps} .. {n_snaps - 1})")
    k %= n_snaps
    out = _read_legacy(f, k) if is_legacy(f) else _read_h5md(f, k)
    n = len(out["position"])
    for name in ("velocity", "force"):
        if name in out and out[name].shape[1] == 2:
            out[name] = h5md.as_three(out[name])
    if "spin" in out and out["spin"].ndim == 2 and out["spin"].shape[1] == 1:
        out["spin"] = out["spin"].reshape(n)
    out.setdefault("id", np.arange(n, dtype=np.int64))
    out.setdefault("removed", np.zeros(n, np.int8))
    return out


def iter_snapshots(f):
    """(index, snapshot dict) of every snapshot of an open h5py file, in time order."""
    for k in range(snapshot_count(f)):
        yield k, read_snapshot(f, k)
