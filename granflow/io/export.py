"""Exporting the snapshots of a run (``/particles/all`` of RUN.h5, or ``/snapshots`` of older
files) to formats other tools read as they are (``granflow export``; docs/output-format.md):

* ``vtk``: VTK XML PolyData, per snapshot ``RUN_<k>.vtp`` (particles as vertices with their
  arrays) and ``RUN_walls_<k>.vtp`` (the walls present then: lines in 2D, triangles in 3D),
  tied into a time series by ``RUN.pvd`` (ParaView: open the .pvd). Data arrays are written
  base64-encoded (VTK's ``binary`` format, uncompressed), with numpy only.
* ``lammps-dump``: one LAMMPS text dump ``RUN.dump`` with a frame per snapshot (OVITO reads
  it as a trajectory): ``ITEM: TIMESTEP`` (the step number, time / dt), ``ITEM: NUMBER OF
  ATOMS``, ``ITEM: BOX BOUNDS`` (the box around particles and walls; 2D: z within +-r_max),
  ``ITEM: ATOMS id type x y z vx vy vz radius fx fy fz omegax omegay omegaz removed`` with
  id = config index + 1 and type = material index + 1 (LAMMPS numbers both from 1).
* ``csv``: per snapshot ``RUN_<k>.csv`` (a header line, one row per particle) and
  ``RUN_times.csv`` (snapshot, time, file).

Vectors have three components (z = 0 in 2D); units are SI. Where the snapshots store their
contact network (the snapshots diagnostic's ``contacts: true``), each format writes it too, in
the files of granflow/io/export_contacts.py.
"""
from __future__ import annotations

import base64
from pathlib import Path

import h5py
import numpy as np

from granflow.io import contacts, export_contacts
from granflow.io.snapshots import iter_snapshots, snapshot_count

FORMATS = ("vtk", "lammps-dump", "csv")


def _xyz(points: np.ndarray) -> np.ndarray:
    points = np.asarray(points, float)
    if points.ndim == 2 and points.shape[1] == 3:
        return points
    out = np.zeros((len(points), 3))
    out[:, : points.shape[1]] = points
    return out


def _spin3(spin: np.ndarray) -> np.ndarray:
    """Spins as (N, 3) angular velocities (2D: about z)."""
    spin = np.asarray(spin, float)
    if spin.ndim == 1:
        out = np.zeros((len(spin), 3))
        out[:, 2] = spin
        return out
    return spin


def particle_columns(s: dict) -> dict[str, np.ndarray]:
    """The per-particle arrays of snapshot ``s`` (``read_snapshot``) that every format writes,
    by name: id, material, removed, radius, velocity, force, spin (as (N, 3))."""
    return {"id": s["id"], "material": s["material"], "removed": s["removed"],
            "radius": s["radius"], "velocity": s["velocity"], "force": s["force"],
            "spin": _spin3(s["spin"])}


# -- VTK XML PolyData -----------------------------------------------------------------------
_VTK_TYPES = {("f", 8): "Float64", ("f", 4): "Float32", ("i", 8): "Int64", ("i", 4): "Int32",
              ("i", 1): "Int8", ("u", 1): "UInt8"}


def _data_array(name: str, a: np.ndarray) -> str:
    a = np.ascontiguousarray(a)
    if a.dtype.kind == "b":
        a = a.astype(np.uint8)
    vtype = _VTK_TYPES[(a.dtype.kind, a.dtype.itemsize)]
    a = a.astype(a.dtype.newbyteorder("<"), copy=False)
    comps = 1 if a.ndim == 1 else a.shape[1]
    raw = a.tobytes()
    blob = base64.b64encode(np.uint64(len(raw)).tobytes() + raw).decode("ascii")
    label = f' Name="{name}"' if name else ""
    return (f'<DataArray type="{vtype}"{label} NumberOfComponents="{comps}" '
            f'format="binary">{blob}</DataArray>')


def _polydata(points: np.ndarray, cell_kind: str, cells: np.ndarray,
              point_data: dict | None = None, cell_data: dict | None = None) -> str:
    """A .vtp document: ``cells`` (C, k) point indices, as ``Verts``, ``Lines`` or ``Polys``."""
    points = _xyz(points)
    cells = np.asarray(cells, np.int64)
    cells = cells if cells.ndim == 2 else cells.reshape(len(cells), -1)  # (0, k) stays
    counts = {k: 0 for k in ("Verts", "Lines", "Polys")}
    counts[cell_kind] = len(cells)
    pieces = [f'<Piece NumberOfPoints="{len(points)}" NumberOfVerts="{counts["Verts"]}" '
              f'NumberOfLines="{counts["Lines"]}" NumberOfStrips="0" '
              f'NumberOfPolys="{counts["Polys"]}">',
              f'<Points>{_data_array("", points)}</Points>']
    for tag, data in (("PointData", point_data), ("CellData", cell_data)):
        if data:
            pieces.append(f"<{tag}>" + "".join(_data_array(k, v) for k, v in data.items())
                          + f"</{tag}>")
    offsets = np.arange(1, len(cells) + 1, dtype=np.int64) * cells.shape[1]
    pieces.append(f"<{cell_kind}>{_data_array('connectivity', cells.reshape(-1))}"
                  f"{_data_array('offsets', offsets)}</{cell_kind}>")
    pieces.append("</Piece>")
    return ('<?xml version="1.0"?>\n<VTKFile type="PolyData" version="1.0" '
            'byte_order="LittleEndian" header_type="UInt64">\n<PolyData>\n'
            + "\n".join(pieces) + "\n</PolyData>\n</VTKFile>\n")


def write_vtk(h5_path: Path, out_dir: Path, with_contacts: bool = False) -> list[Path]:
    stem = Path(h5_path).stem
    written, entries = [], []
    with h5py.File(h5_path, "r") as f:
        for k, (_, s) in enumerate(iter_snapshots(f)):
            n = len(s["position"])
            cols = particle_columns(s)
            p = out_dir / f"{stem}_{k:06d}.vtp"
            p.write_text(_polydata(s["position"], "Verts", np.arange(n).reshape(-1, 1), cols))
            written.append(p)
            entries.append((s["time"], 0, p.name))
            if s["walls"] is not None:
                points, cells, row = s["walls"]
                kind = "Lines" if cells.shape[1] == 2 else "Polys"
                w = out_dir / f"{stem}_walls_{k:06d}.vtp"
                w.write_text(_polydata(points, kind, cells, cell_data={"wall_row": row}))
                written.append(w)
                entries.append((s["time"], 1, w.name))
            if with_contacts:
                for part, c in export_contacts.vtk_parts(f, k, s, stem, out_dir, _polydata):
                    written.append(c)
                    entries.append((s["time"], part, c.name))
    pvd = out_dir / f"{stem}.pvd"
    rows = "\n".join(f'    <DataSet timestep="{t:.17g}" part="{part}" file="{name}"/>'
                     for t, part, name in entries)
    pvd.write_text('<?xml version="1.0"?>\n<VTKFile type="Collection" version="0.1">\n'
                   f"  <Collection>\n{rows}\n  </Collection>\n</VTKFile>\n")
    return [pvd, *written]


# -- LAMMPS dump ----------------------------------------------------------------------------
LAMMPS_COLUMNS = ("id type x y z vx vy vz radius fx fy fz omegax omegay omegaz removed").split()


def _box(s: dict) -> np.ndarray:
    """(3, 2) lo, hi per axis: the particles (grown by their radii) and the wall points."""
    pos = _xyz(s["position"])
    r = np.asarray(s["radius"], float)
    rmax = float(r.max()) if len(r) else 0.0
    lo = (pos - r[:, None]).min(axis=0) if len(pos) else np.zeros(3)
    hi = (pos + r[:, None]).max(axis=0) if len(pos) else np.zeros(3)
    if s["walls"] is not None and len(s["walls"][0]):
        wp = _xyz(s["walls"][0])
        lo, hi = np.minimum(lo, wp.min(axis=0)), np.maximum(hi, wp.max(axis=0))
    if np.shape(s["position"])[1] == 2:
        lo[2], hi[2] = -max(rmax, 1e-12), max(rmax, 1e-12)
    return np.stack([lo, hi], axis=1)


def write_lammps_dump(h5_path: Path, out_dir: Path, with_contacts: bool = False) -> list[Path]:
    path = out_dir / f"{Path(h5_path).stem}.dump"
    frames = []  # (k, step, box) for the contacts' dump local
    with h5py.File(h5_path, "r") as f, path.open("w") as out:
        dt = float(f.attrs.get("dt", 0.0))
        for k, (_, s) in enumerate(iter_snapshots(f)):
            c = particle_columns(s)
            step = int(round(s["time"] / dt)) if dt > 0 else k
            box = _box(s)
            frames.append((k, step, box))
            pos = _xyz(s["position"])
            out.write(f"ITEM: TIMESTEP\n{step}\nITEM: NUMBER OF ATOMS\n{len(pos)}\n"
                      "ITEM: BOX BOUNDS ff ff ff\n")
            for lo, hi in box:
                out.write(f"{lo:.17g} {hi:.17g}\n")
            out.write("ITEM: ATOMS " + " ".join(LAMMPS_COLUMNS) + "\n")
            table = np.column_stack([c["id"] + 1, c["material"] + 1, pos, c["velocity"],
                                     c["radius"], c["force"], c["spin"], c["removed"]])
            fmt = ["%d", "%d"] + ["%.17g"] * 13 + ["%d"]
            np.savetxt(out, table, fmt=fmt)
        if with_contacts:
            return [path, *export_contacts.write_dump_local(f, Path(h5_path).stem, out_dir,
                                                            frames)]
    return [path]


# -- CSV ------------------------------------------------------------------------------------
def csv_header(dim: int) -> list[str]:
    axes = "xyz"
    return (["id", "material", "removed", *axes[:dim], "vx", "vy", "vz", "fx", "fy", "fz",
             "radius", "spin_x", "spin_y", "spin_z"])


def write_csv(h5_path: Path, out_dir: Path, with_contacts: bool = False) -> list[Path]:
    stem = Path(h5_path).stem
    written, index = [], ["snapshot,time,file"]
    with h5py.File(h5_path, "r") as f:
        for k, (_, s) in enumerate(iter_snapshots(f)):
            c = particle_columns(s)
            dim = np.shape(s["position"])[1]
            table = np.column_stack([c["id"], c["material"], c["removed"], s["position"],
                                     c["velocity"], c["force"], c["radius"], c["spin"]])
            p = out_dir / f"{stem}_{k:06d}.csv"
            np.savetxt(p, table, delimiter=",", header=",".join(csv_header(dim)), comments="",
                       fmt=["%d", "%d", "%d"] + ["%.17g"] * (table.shape[1] - 3))
            written.append(p)
            index.append(f"{k},{s['time']:.17g},{p.name}")
            if with_contacts:
                written += export_contacts.csv_files(f, k, stem, out_dir)
    times = out_dir / f"{stem}_times.csv"
    times.write_text("\n".join(index) + "\n")
    return [times, *written]


WRITERS = {"vtk": write_vtk, "lammps-dump": write_lammps_dump, "csv": write_csv}


def export_run(h5_path: str | Path, fmt: str, out_dir: str | Path,
               with_contacts: bool | None = None) -> list[Path]:
    """Export the snapshots of ``h5_path`` as ``fmt`` (one of FORMATS) into ``out_dir``
    (created); returns the files written, the index file (.pvd, times.csv) first. The contact
    networks are written where the file stores them (``with_contacts`` None), always (True:
    a ValueError naming the option that stores them when it has none) or never (False)."""
    if fmt not in WRITERS:
        raise ValueError(f"--format '{fmt}': expected one of {', '.join(FORMATS)}")
    h5_path = Path(h5_path)
    if not h5_path.exists():
        raise FileNotFoundError(f"no such output file: {h5_path}")
    with h5py.File(h5_path, "r") as f:
        if not snapshot_count(f):
            raise ValueError(f"{h5_path}: no snapshots (add a 'snapshots' diagnostic to the "
                             "config)")
        stored = contacts.has_contacts(f)
    if with_contacts and not stored:
        raise ValueError(f"--contacts: {h5_path} stores no contact network (run with the "
                         f"{contacts.OPTION})")
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    return WRITERS[fmt](h5_path, out_dir, stored if with_contacts is None else with_contacts)
