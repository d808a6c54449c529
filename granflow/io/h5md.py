"""The H5MD 1.1 layout of a run's particle snapshots and time series (docs/output-format.md).

H5MD ("HDF5 for molecular data", version 1.1) stores each per-particle quantity as one
*time-dependent element*: a group with ``step`` (T,) int64, ``time`` (T,) float64 (s) and
``value`` (T, N, ...) datasets, appendable along T, so that one particle's trajectory is
``/particles/all/position/value[:, i]`` and a snapshot is ``value[k]``. What this module writes:

    /h5md                      attrs version = [1, 1]
        author                 attrs name
        creator                attrs name = "granflow", version
        modules/units          attrs version = [1, 0], system = "SI"
    /particles/all/box         attrs dimension = 3, boundary ("periodic" | "none" per axis),
                               run_dimension (2 or 3); edges/{step,time,value (T, 3)} m;
                               lower (3,) m (granflow's: the lower corner)
    /particles/all/<element>/  step, time (hard links to position's), value (T, N[, 3])
                               with attr unit (SI, udunits notation); elements position,
                               velocity, force, spin, radius, species (material index), id,
                               removed
    /walls/mesh/               the walls present at each snapshot as cells: step, time (links
                               to position's), points (sum P, D), cells (sum C, 2|3), row
                               (sum C,), point_start, point_count, cell_start, cell_count (T,)
    /observables/<series>/<column>/  step, time, value: hard links to /timeseries (no copy)

Positions and vectors have three components in 2D too (z = 0; the box's z is "none"), as
VTK, OVITO and MDAnalysis's H5MD reader (which needs a 3D box) expect; ``run_dimension`` tells
2D runs apart. N is the same in every frame: a particle removed by the sink keeps its row (``removed`` = 1,
frozen where it crossed the sink), so row i is particle i of the config in every frame.
H5MD allows groups it does not specify (``/timeseries``, ``/tables``, ``/summary``, ``/walls``
are granflow's own); ``granflow.io.h5md_check`` checks a file against the specification.
"""
from __future__ import annotations

import getpass
import os

import h5py
import numpy as np

from granflow._version import __version__

VERSION = (1, 1)
UNITS_MODULE_VERSION = (1, 0)
GROUP = "all"
PARTICLES = f"particles/{GROUP}"
WALL_MESH = "walls/mesh"
OBSERVABLES = "observables"
# snapshot array name -> H5MD element name (H5MD calls the particle type "species")
ELEMENT_NAMES = {"material": "species"}
SNAPSHOT_NAMES = {v: k for k, v in ELEMENT_NAMES.items()}
# SI units in udunits notation (the H5MD units module); integer labels (id, species, removed)
# carry none
UNITS = {"position": "m", "velocity": "m s-1", "force": "N", "spin": "rad s-1", "radius": "m",
         "edges": "m", "time": "s"}
WALL_FIELDS = ("points", "cells", "row")
_FRAME_BYTES = 1 << 20  # target chunk size of a value dataset (bytes)


def as_three(a: np.ndarray) -> np.ndarray:
    """(N, 2) or (N, 3) vectors as a new (N, 3) float array, z = 0 for 2D ones."""
    a = np.asarray(a, float)
    out = np.zeros((len(a), 3))
    out[:, : a.shape[1]] = a
    return out


def _author() -> str:
    """The H5MD author: $GRANFLOW_AUTHOR, else the user name the run was started under."""
    if os.environ.get("GRANFLOW_AUTHOR"):
        return os.environ["GRANFLOW_AUTHOR"]
    try:
        return getpass.getuser()
    except (KeyError, OSError):  # no user name in the environment or the password database
        return "unknown"


def write_metadata(f: h5py.File, author: str | None = None) -> None:
    """The mandatory ``/h5md`` group: specification version, author, creator, units module."""
    g = f.require_group("h5md")
    g.attrs["version"] = np.array(VERSION, dtype=np.int32)
    g.require_group("author").attrs["name"] = author or _author()
    creator = g.require_group("creator")
    creator.attrs["name"] = "granflow"
    creator.attrs["version"] = __version__
    units = g.require_group("modules/units")
    units.attrs["version"] = np.array(UNITS_MODULE_VERSION, dtype=np.int32)
    units.attrs["system"] = "SI"


def write_box(f: h5py.File, boundary: list[str], edges, lower, run_dimension: int) -> None:
    """``/particles/all/box`` of dimension 3: ``boundary`` per axis ("periodic" or "none"),
    ``edges`` (3,) m the box lengths (a time-dependent element: one row per frame, constant)
    and ``lower`` (3,) m its lower corner (granflow's addition); attribute ``run_dimension``
    (2 or 3) says which axes the run uses (2D runs are stored with z = 0)."""
    for b in boundary:
        if b not in ("periodic", "none"):
            raise ValueError(f"box boundary '{b}': allowed are 'periodic' and 'none'")
    g = f.require_group(PARTICLES)
    if "box" in g:
        del g["box"]
    box = g.create_group("box")
    box.attrs["dimension"] = np.int32(len(boundary))
    box.attrs["boundary"] = np.array(boundary, dtype=h5py.string_dtype())
    box.attrs["run_dimension"] = np.int32(run_dimension)
    edges = _appendable(box.create_group("edges"), "value", np.asarray(edges, float))
    edges.attrs["unit"] = UNITS["edges"]
    box.create_dataset("lower", data=np.asarray(lower, float)).attrs["unit"] = UNITS["edges"]


def box_of(periodic: list, pos: np.ndarray, rad: np.ndarray, wall_points: np.ndarray):
    """(boundary, edges, lower) of the box (m): ``periodic`` holds per axis of ``pos`` its
    interval (lo, hi) or None (open); an open axis spans the particles (grown by their radii)
    and the wall points given (padded with z = 0 where they have fewer axes than ``pos``)."""
    pos = np.asarray(pos, float)
    dim = pos.shape[1]
    rad = np.asarray(rad, float)[:, None]
    walls = np.asarray(wall_points, float)
    walls = walls.reshape(-1, walls.shape[-1] if walls.ndim == 2 else dim)
    padded = np.zeros((len(walls), dim))
    padded[:, : walls.shape[1]] = walls
    pts = np.vstack([pos - rad, pos + rad, padded])
    lower, upper = pts.min(axis=0), pts.max(axis=0)
    for a, iv in enumerate(periodic):
        if iv is not None:
            lower[a], upper[a] = iv
    return ["none" if iv is None else "periodic" for iv in periodic], upper - lower, lower


def _appendable(g: h5py.Group, name: str, first: np.ndarray) -> h5py.Dataset:
    """A dataset ``name`` in ``g`` growing along a new first axis, holding ``first`` as row 0."""
    first = np.asarray(first)
    row_bytes = max(1, first.nbytes)
    # frames per chunk: several small frames (up to 64 KiB), one large frame (split along N
    # beyond 1 MiB), so that writing a snapshot rewrites no chunk written before
    rows = max(1, min(64, (_FRAME_BYTES // 16) // row_bytes))
    inner = first.shape
    if first.ndim and first.nbytes > _FRAME_BYTES:  # split very large frames along N
        n_max = max(1, _FRAME_BYTES // max(1, first[0].nbytes))
        pieces = -(-first.shape[0] // n_max)  # equal pieces: no chunk mostly empty
        inner = (-(-first.shape[0] // pieces),) + first.shape[1:]
    chunks = (rows,) + tuple(max(1, s) for s in inner)
    return g.create_dataset(name, data=first[None], maxshape=(None,) + first.shape,
                            chunks=chunks)


def _check_frame(d: h5py.Dataset, row) -> None:
    shape = np.shape(row)
    if shape != d.shape[1:]:
        raise ValueError(f"{d.name}: frame of shape {shape}, the earlier frames have "
                         f"{d.shape[1:]} (N stays constant: removed particles keep their row)")


def _append(d: h5py.Dataset, row) -> None:
    row = np.asarray(row)
    _check_frame(d, row)
    d.resize(d.shape[0] + 1, axis=0)
    d[-1] = row


def frame_count(f: h5py.File) -> int:
    """The number of frames (snapshots) in ``/particles/all``; 0 if none."""
    return len(f[PARTICLES]["position/step"]) if f"{PARTICLES}/position" in f else 0


def append_frame(f: h5py.File, step: int, time: float, arrays: dict[str, np.ndarray]) -> int:
    """Append one snapshot: every array of ``arrays`` (keyed by snapshot name, see
    ``ELEMENT_NAMES``) to its element, ``step`` and ``time`` (s) once (the elements share
    position's). Returns the frame index."""
    g = f.require_group(PARTICLES)
    if "position" not in g:
        pos = g.create_group("position")
        _appendable(pos, "step", np.int64(step))
        _appendable(pos, "time", np.float64(time)).attrs["unit"] = UNITS["time"]
        for name, a in arrays.items():
            el = g.require_group(ELEMENT_NAMES.get(name, name))
            value = _appendable(el, "value", a)
            if name in UNITS:
                value.attrs["unit"] = UNITS[name]
            if name != "position":
                el["step"], el["time"] = pos["step"], pos["time"]  # hard links
        if "box/edges" in g:
            g["box/edges"]["step"], g["box/edges"]["time"] = pos["step"], pos["time"]
        return 0
    pos = g["position"]
    steps = pos["step"]
    last = int(steps[-1])
    if step <= last:
        raise ValueError(f"snapshot at step {step}: H5MD steps increase strictly, the last is "
                         f"{last}")
    stored = set(g) - {"box"}
    missing = {SNAPSHOT_NAMES.get(k, k) for k in stored} - set(arrays)
    extra = [name for name in arrays if ELEMENT_NAMES.get(name, name) not in stored]
    if missing or extra:
        raise ValueError(f"snapshot without {sorted(missing)} / with {extra}: every frame holds "
                         "the elements of the first")
    values = {name: g[ELEMENT_NAMES.get(name, name)]["value"] for name in arrays}
    for name, a in arrays.items():  # all checked before anything is appended
        _check_frame(values[name], a)
    _append(steps, step)
    _append(pos["time"], time)
    for name, a in arrays.items():
        _append(values[name], a)
    if "box/edges" in g:
        edges = g["box/edges/value"]
        _append(edges, edges[-1])
    return len(pos["step"]) - 1


def append_walls(f: h5py.File, points: np.ndarray, cells: np.ndarray, row: np.ndarray) -> None:
    """Append the walls present at the frame just appended (``append_frame``): (P, D) points,
    (C, 2|3) cells indexing those points, (C,) rows of ``/walls``; see
    granflow/io/wall_mesh.py."""
    pos = f[PARTICLES]["position"]
    k = len(pos["step"]) - 1
    g = f.require_group(WALL_MESH)
    new = {"points": np.asarray(points, float), "cells": np.asarray(cells, np.int64),
           "row": np.asarray(row, np.int64)}
    if "points" not in g:
        g["step"], g["time"] = pos["step"], pos["time"]
        for name, a in new.items():
            g.create_dataset(name, shape=(0,) + a.shape[1:], dtype=a.dtype,
                             maxshape=(None,) + a.shape[1:], chunks=(256,) + a.shape[1:])
        g["points"].attrs["unit"] = UNITS["position"]
        for name in ("point_start", "point_count", "cell_start", "cell_count"):
            g.create_dataset(name, shape=(0,), maxshape=(None,), dtype=np.int64, chunks=(64,))
    if len(g["point_count"]) != k:
        raise ValueError(f"walls of frame {k}: {len(g['point_count'])} frames of walls stored")
    for name, a in new.items():
        d = g[name]
        start = d.shape[0]
        d.resize(start + len(a), axis=0)
        d[start:] = a
        if name != "row":
            _append(g[f"{name[:-1]}_start"], start)
            _append(g[f"{name[:-1]}_count"], len(a))


def read_walls(f: h5py.File, k: int):
    """(points, cells, row) of the walls at frame ``k``, or None if the file stores none."""
    if f"{WALL_MESH}/points" not in f:
        return None
    g = f[WALL_MESH]
    p0, pn = int(g["point_start"][k]), int(g["point_count"][k])
    c0, cn = int(g["cell_start"][k]), int(g["cell_count"][k])
    return g["points"][p0:p0 + pn], g["cells"][c0:c0 + cn], g["row"][c0:c0 + cn]


def truncate(f: h5py.File, frames: int) -> None:
    """Keep the first ``frames`` frames of the particles and walls (a resumed run writes the
    later ones again)."""
    if frame_count(f) <= frames:
        return
    g = f[PARTICLES]
    if frames == 0:  # back to the state before the first frame: the box with its first edges
        for name in [k for k in g if k != "box"]:
            del g[name]
        if "box/edges" in g:
            edges = g["box/edges"]
            del edges["step"], edges["time"]
            edges["value"].resize(1, axis=0)
        if WALL_MESH in f:
            del f[WALL_MESH]
        return
    g["position/step"].resize(frames, axis=0)
    g["position/time"].resize(frames, axis=0)
    for name in g:
        g[name if name != "box" else "box/edges"]["value"].resize(frames, axis=0)
    if f"{WALL_MESH}/points" in f:
        w = f[WALL_MESH]
        for what in ("point", "cell"):
            end = int(w[f"{what}_start"][frames - 1] + w[f"{what}_count"][frames - 1])
            w[f"{what}_start"].resize(frames, axis=0)
            w[f"{what}_count"].resize(frames, axis=0)
            for name in ((f"{what}s",) if what == "point" else ("cells", "row")):
                w[name].resize(end, axis=0)


def link_observables(f: h5py.File, name: str, dt: float | None) -> None:
    """``/observables/<name>/<column>`` as H5MD elements over the columns of
    ``/timeseries/<name>``: ``value`` and ``time`` are hard links to its datasets (no copy),
    ``step`` = round(t / dt) (shared by the columns). Needs the run's ``dt``; nothing without."""
    ts = f[f"timeseries/{name}"]
    if dt is None or "t" not in ts:
        return
    obs = f.require_group(OBSERVABLES)
    if name in obs:
        del obs[name]
    g = obs.create_group(name)
    t = ts["t"]
    t.attrs["unit"] = UNITS["time"]
    unit = str(ts.attrs.get("units", ""))
    step = None
    for col in ts:
        if col == "t":
            continue
        el = g.create_group(col)
        if step is None:
            step = el.create_dataset("step", data=np.rint(t[()] / dt).astype(np.int64))
        else:
            el["step"] = step
        el["time"], el["value"] = t, ts[col]
        if unit and unit != "SI" and ":" not in unit:  # one unit for every column
            ts[col].attrs["unit"] = unit


def drop_observables(f: h5py.File) -> None:
    """Remove ``/observables`` (before ``/timeseries`` is written anew)."""
    if OBSERVABLES in f:
        del f[OBSERVABLES]
