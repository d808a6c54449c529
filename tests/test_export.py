"""``granflow export``: a 2D whole-law and a 3D slot run exported as VTK (.pvd + .vtp), LAMMPS
dump and CSV, each read back by an independent reader (VTK's XML reader or xml.etree, a dump
parser written here, numpy) and compared with the HDF5 snapshots it came from."""
from __future__ import annotations

import base64
import csv
import xml.etree.ElementTree as ET

import h5py
import numpy as np
import pytest

from granflow.cli import main
from granflow.io.snapshots import iter_snapshots
from tests import output_runs as runs


@pytest.fixture(scope="module", params=["short_form_2d", "slots_3d"])
def run(request, tmp_path_factory):
    path = tmp_path_factory.mktemp(request.param) / "run.h5"
    runs.run_case(request.param, path)
    with h5py.File(path) as f:
        snaps = [s for _, s in iter_snapshots(f)]
        dt = float(f.attrs["dt"])
        ids = [w.decode() for w in f["walls/id"][()]]
    return path, snaps, dt, ids


def xyz(a):
    a = np.asarray(a, float)
    return np.column_stack([a, np.zeros(len(a))]) if a.shape[1] == 2 else a


def spin3(s):
    return (np.column_stack([np.zeros((len(s), 2)), s]) if s.ndim == 1 else s)


# -- LAMMPS dump ----------------------------------------------------------------------------
def parse_lammps_dump(text: str, rows: str = "ATOMS") -> list[dict]:
    """Frames of a LAMMPS text dump (``rows`` "ATOMS") or dump local ("ENTRIES"): timestep,
    box (3, 2), and the rows by column, {column: array}, under "atoms" or "entries"."""
    lines = text.splitlines()
    frames, i = [], 0
    while i < len(lines):
        assert lines[i] == "ITEM: TIMESTEP", lines[i]
        step = int(lines[i + 1])
        assert lines[i + 2] == f"ITEM: NUMBER OF {rows}"
        n = int(lines[i + 3])
        assert lines[i + 4].startswith("ITEM: BOX BOUNDS")
        box = np.array([[float(v) for v in lines[i + 5 + k].split()] for k in range(3)])
        header = lines[i + 8].split()
        assert header[:2] == ["ITEM:", rows]
        cols = header[2:]
        table = np.array([[float(v) for v in lines[i + 9 + k].split()] for k in range(n)])
        table = table.reshape(n, len(cols))
        frames.append({"step": step, "box": box,
                       rows.lower(): dict(zip(cols, table.T, strict=True))})
        i += 9 + n
    return frames


def test_lammps_dump_reads_back(run, tmp_path):
    path, snaps, dt, _ = run
    assert main(["export", str(path), "--format", "lammps-dump", "-o", str(tmp_path)]) == 0
    frames = parse_lammps_dump((tmp_path / "run.dump").read_text())
    assert len(frames) == len(snaps)
    for fr, s in zip(frames, snaps, strict=True):
        a = fr["atoms"]
        assert fr["step"] == round(s["time"] / dt)
        assert a["id"].tolist() == [1, 2, 3, 4, 5] and np.array_equal(a["type"], s["material"] + 1)
        pos = xyz(s["position"])
        got = np.column_stack([a["x"], a["y"], a["z"]])
        assert np.array_equal(got, pos)  # %.17g round-trips float64 exactly
        assert np.array_equal(np.column_stack([a["vx"], a["vy"], a["vz"]]), s["velocity"])
        assert np.array_equal(np.column_stack([a["fx"], a["fy"], a["fz"]]), s["force"])
        assert np.array_equal(np.column_stack([a["omegax"], a["omegay"], a["omegaz"]]),
                              spin3(s["spin"]))
        assert np.array_equal(a["radius"], s["radius"])
        assert np.array_equal(a["removed"], s["removed"])
        # every particle inside the box, radius included
        lo, hi = fr["box"][:, 0], fr["box"][:, 1]
        r = s["radius"][:, None]
        assert np.all(pos - r >= lo - 1e-12) and np.all(pos + r <= hi + 1e-12)
    assert sum(f["atoms"]["removed"].sum() for f in frames) >= 3


# -- CSV ------------------------------------------------------------------------------------
def test_csv_reads_back(run, tmp_path):
    path, snaps, _, _ = run
    assert main(["export", str(path), "--format", "csv", "-o", str(tmp_path)]) == 0
    with (tmp_path / "run_times.csv").open() as fh:
        index = list(csv.DictReader(fh))
    assert len(index) == len(snaps) and [int(r["snapshot"]) for r in index] == list(
        range(len(snaps)))
    for row, s in zip(index, snaps, strict=True):
        assert float(row["time"]) == s["time"]
        table = np.genfromtxt(tmp_path / row["file"], delimiter=",", names=True)
        dim = s["position"].shape[1]
        assert table["id"].tolist() == [0, 1, 2, 3, 4]
        assert np.array_equal(table["material"], s["material"])
        assert np.array_equal(table["removed"], s["removed"])
        pos = np.column_stack([table[a] for a in "xyz"[:dim]])
        assert np.array_equal(pos, s["position"])
        assert np.array_equal(np.column_stack([table["vx"], table["vy"], table["vz"]]),
                              s["velocity"])
        assert np.array_equal(table["radius"], s["radius"])


# -- VTK ------------------------------------------------------------------------------------
def etree_arrays(vtp) -> dict[str, np.ndarray]:
    """The data arrays of a binary (base64, UInt64 header) .vtp, parsed with xml.etree."""
    types = {"Float64": np.float64, "Int64": np.int64, "Int8": np.int8, "UInt8": np.uint8}
    out = {}
    for el in ET.parse(vtp).iter("DataArray"):
        raw = base64.b64decode(el.text)
        n = int(np.frombuffer(raw[:8], np.uint64)[0])
        a = np.frombuffer(raw[8:8 + n], types[el.get("type")])
        comps = int(el.get("NumberOfComponents", 1))
        out[el.get("Name") or "Points"] = a.reshape(-1, comps) if comps > 1 else a
    return out


def test_vtk_pvd_series_reads_back(run, tmp_path):
    path, snaps, _, ids = run
    assert main(["export", str(path), "--format", "vtk", "-o", str(tmp_path)]) == 0
    pvd = ET.parse(tmp_path / "run.pvd").getroot()
    sets = pvd.findall("./Collection/DataSet")
    times = sorted({float(d.get("timestep")) for d in sets})
    assert times == [s["time"] for s in snaps]
    vtk = pytest.importorskip("vtk", reason="the etree check above ran; VTK reader not installed")
    from vtk.util.numpy_support import vtk_to_numpy

    def read(name):
        r = vtk.vtkXMLPolyDataReader()
        r.SetFileName(str(tmp_path / name))
        r.Update()
        assert r.GetErrorCode() == 0
        return r.GetOutput()

    for s, t in zip(snaps, times, strict=True):
        parts = {int(d.get("part")): d.get("file") for d in sets if float(d.get("timestep")) == t}
        pd = read(parts[0])
        assert pd.GetNumberOfVerts() == 5
        assert np.array_equal(vtk_to_numpy(pd.GetPoints().GetData()), xyz(s["position"]))
        for name in ("velocity", "force", "id", "material", "removed", "radius"):
            got = vtk_to_numpy(pd.GetPointData().GetArray(name))
            assert np.array_equal(got, s[name]), name
        assert np.array_equal(vtk_to_numpy(pd.GetPointData().GetArray("spin")), spin3(s["spin"]))
        theirs = etree_arrays(tmp_path / parts[0])
        assert np.array_equal(theirs["velocity"], s["velocity"])
        walls = read(parts[1])
        points, cells, row = s["walls"]
        ncell = walls.GetNumberOfLines() + walls.GetNumberOfPolys()
        assert ncell == len(cells) and np.array_equal(
            vtk_to_numpy(walls.GetCellData().GetArray("wall_row")), row)
        assert np.array_equal(vtk_to_numpy(walls.GetPoints().GetData()), xyz(points))
        assert ("lid" in {ids[r] for r in row} or "tube" in {ids[r] for r in row}) == (
            t < runs.LID_REMOVED_AT)


def test_export_errors(run, tmp_path, capsys):
    path, *_ = run
    assert main(["export", str(tmp_path / "missing.h5"), "--format", "csv"]) == 2
    assert "missing.h5" in capsys.readouterr().err
    empty = tmp_path / "empty.h5"
    with h5py.File(empty, "w") as f:
        f.attrs["dt"] = 1.0
    assert main(["export", str(empty), "--format", "vtk"]) == 2
    assert "no snapshots" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        main(["export", str(path), "--format", "xyz"])
