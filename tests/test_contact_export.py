"""The contact network stored with the snapshots (``snapshots`` with ``contacts: true``, slot
engine) and exported by ``granflow export``: the stored network is the engine's
``contact_network()`` with particles named by id; the contact forces on each particle plus
its weight are the force it was integrated with (Newton's second law, m a = sum F); each
export format read back by an independent parser and compared with ``/contacts``.

One small run (18 disks packed touching on the floor of a box, 400 steps), with the kernel
combination of tests/diagnostics (Hooke + viscous dashpots) plus the contact forces that
tests/diagnostics/test_pictures.py also compiles."""
from __future__ import annotations

import csv
import shutil
import xml.etree.ElementTree as ET

import h5py
import numpy as np
import pytest

from granflow.cli import main
from granflow.engine.slot_simulation import SlotSimulation
from granflow.experiment import run_experiment
from granflow.io import contacts, h5md_check
from granflow.io.export_contacts import PAIR_COLUMNS, WALL_COLUMNS
from granflow.io.snapshots import iter_snapshots
from tests.conftest import build
from tests.diagnostics import G, R, ball, base, wall
from tests.test_export import etree_arrays, parse_lammps_dump

EVERY = 200
# touching neighbours and the bottom row with the floor overlap by 0.1 um, about the static
# overlap under the column's weight (m g / kn = 0.05 um per disk), so the bed starts near rest
OVERLAP = 1e-7
GAP = 2 * R - OVERLAP


def packed() -> dict:
    parts = [ball(0.001 + R + GAP * i, R - OVERLAP + GAP * j) for i in range(6) for j in range(3)]
    box = wall("box", [(0, 0.05), (0, 0), (0.001 + 2 * R + 5 * GAP + 0.0005, 0),
                       (0.001 + 2 * R + 5 * GAP + 0.0005, 0.05)])
    return base(parts, [box], [{"kind": "snapshots", "every_steps": EVERY, "contacts": True}],
                duration=400e-5, beta_n=0.3, kn=1e5)


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    path = tmp_path_factory.mktemp("contacts") / "run.h5"
    with pytest.MonkeyPatch.context() as mp:
        # re-sort by cell at the start as larger runs do, so that slots differ from ids
        mp.setattr(SlotSimulation, "RESORT_BELOW", 0)
        res = run_experiment(build(packed()), path, echo=lambda *a: None, progress=False)
    with h5py.File(path) as f:
        snaps = [s for _, s in iter_snapshots(f)]
        nets = [contacts.read(f, k) for k in range(len(snaps))]
    return path, res.sim, snaps, nets


def test_the_stored_network_is_the_engines(run):
    path, sim, snaps, nets = run
    assert isinstance(sim, SlotSimulation)
    assert not np.array_equal(sim.slot_of, np.arange(len(sim.slot_of)))  # re-sorted
    assert len(snaps) == 1 + 400 // EVERY and snaps[-1]["step"] == sim.step
    net, last = sim.contact_network(), nets[-1]
    ids = np.empty(len(sim.slot_of), np.int64)
    ids[sim.slot_of] = np.arange(len(ids))
    assert len(net["i"]) >= 12 and len(net["wall_i"]) >= 6  # the columns and the floor
    engine = {(ids[a], ids[b]): f for a, b, f in zip(net["i"], net["j"], net["force"],
                                                    strict=True)}
    p = last["pairs"]
    stored = {(a, b): fn + ft for a, b, fn, ft in zip(p["i"], p["j"], p["force_n"],
                                                      p["force_t"], strict=True)}
    assert stored.keys() == engine.keys()
    for key, f in engine.items():
        np.testing.assert_allclose(stored[key][:2], f, rtol=0, atol=1e-12 * np.abs(f).max())
    # the branch vector joins the centres of the snapshot's particles; normal and tangential
    # components are orthogonal
    pos = snaps[-1]["position"]
    np.testing.assert_allclose(p["branch"][:, :2], pos[p["j"]] - pos[p["i"]], atol=1e-15)
    np.testing.assert_allclose(np.einsum("kd,kd->k", p["force_t"], p["normal"]), 0,
                               atol=1e-12 * np.abs(p["force_n"]).max())
    w = last["walls"]
    assert sorted(zip(w["i"], w["wall"], strict=True)) == sorted(
        zip(ids[net["wall_i"]], net["wall_row"], strict=True))


def test_contact_forces_and_weight_give_the_force_integrated(run):
    """Per particle, sum of its contact forces + m g = the stored force (m a), at every
    snapshot with contacts; tolerance 1e-9 of the largest force (round-off)."""
    _, sim, snaps, nets = run
    mass = sim.in_config_order(sim.state.P.mass)
    g = np.array([0.0, -G, 0.0])
    for s, c in zip(snaps[1:], nets[1:], strict=True):
        total = np.zeros((len(mass), 3))
        p, w = c["pairs"], c["walls"]
        np.add.at(total, p["i"], p["force_n"] + p["force_t"])
        np.add.at(total, p["j"], -(p["force_n"] + p["force_t"]))
        np.add.at(total, w["i"], w["force"])
        scale = np.abs(s["force"]).max()
        np.testing.assert_allclose(total + mass[:, None] * g, s["force"], rtol=0,
                                   atol=1e-9 * scale)
        # a bed started near rest: the floor carries its weight, to within the damped
        # oscillation about rest left after 200 steps (15 % after 200, 1 % after 400 here)
        floor_up = w["force"][:, 1].sum()
        assert floor_up == pytest.approx(mass.sum() * G, rel=0.25)


def test_layout_units_and_h5md_check(run, tmp_path):
    path = run[0]
    with h5py.File(path) as f:
        assert h5md_check.problems(f) == []
        g = f["contacts/pairs"]
        assert len(g["offset"]) == len(g["count"]) == len(f["particles/all/position/step"])
        assert g["offset"][-1] + g["count"][-1] == len(g["i"])
        assert g["force_n"].attrs["unit"] == "N" and g["branch"].attrs["unit"] == "m"
        assert f["contacts/walls/force"].attrs["unit"] == "N"
    # a resumed run drops the contacts of the snapshots it writes again
    copy = tmp_path / "copy.h5"
    shutil.copy(path, copy)
    with h5py.File(copy, "a") as f:
        first = contacts.read(f, 0)
        contacts.truncate(f, 1)
        assert len(f["contacts/pairs/count"]) == 1
        assert len(f["contacts/pairs/i"]) == len(first["pairs"]["i"])


def test_lammps_dump_local_reads_back(run, tmp_path):
    path, _, snaps, nets = run
    assert main(["export", str(path), "--format", "lammps-dump", "-o", str(tmp_path)]) == 0
    pairs = parse_lammps_dump((tmp_path / "run_contacts.dump").read_text(), "ENTRIES")
    walls = parse_lammps_dump((tmp_path / "run_wall_contacts.dump").read_text(), "ENTRIES")
    assert len(pairs) == len(walls) == len(snaps)
    for fr, fw, s, c in zip(pairs, walls, snaps, nets, strict=True):
        e, p = fr["entries"], c["pairs"]
        assert fr["step"] == s["step"] and list(e) == PAIR_COLUMNS
        assert np.array_equal(e["id1"], p["i"] + 1) and np.array_equal(e["id2"], p["j"] + 1)
        assert np.array_equal(e["fn"], np.linalg.norm(p["force_n"], axis=1))
        assert np.array_equal(np.column_stack([e["ftx"], e["fty"], e["ftz"]]), p["force_t"])
        ew = fw["entries"]
        assert list(ew) == WALL_COLUMNS
        assert np.array_equal(ew["wall"], c["walls"]["wall"] + 1)
        assert np.array_equal(np.column_stack([ew["fx"], ew["fy"]]), c["walls"]["force"][:, :2])


def test_csv_reads_back(run, tmp_path):
    path, _, snaps, nets = run
    assert main(["export", str(path), "--format", "csv", "-o", str(tmp_path)]) == 0
    for k, c in enumerate(nets):
        with (tmp_path / f"run_contacts_{k:06d}.csv").open() as fh:
            rows = list(csv.DictReader(fh))
        assert len(rows) == len(c["pairs"]["i"])
        got = np.array([[float(r[col]) for col in PAIR_COLUMNS] for r in rows]).reshape(-1, 16)
        assert np.array_equal(got[:, :2], np.column_stack([c["pairs"]["i"], c["pairs"]["j"]]))
        assert np.array_equal(got[:, 4:7], c["pairs"]["force_n"])
        with (tmp_path / f"run_wall_contacts_{k:06d}.csv").open() as fh:
            assert [int(r["id"]) for r in csv.DictReader(fh)] == c["walls"]["i"].tolist()


def test_vtk_contact_lines_read_back(run, tmp_path):
    path, _, snaps, nets = run
    assert main(["export", str(path), "--format", "vtk", "-o", str(tmp_path)]) == 0
    sets = ET.parse(tmp_path / "run.pvd").getroot().findall("./Collection/DataSet")
    files = [d.get("file") for d in sets if d.get("part") == "2"]
    assert len(files) == len(snaps)
    for name, s, c in zip(files, snaps, nets, strict=True):
        a = etree_arrays(tmp_path / name)
        p = c["pairs"]
        m = len(p["i"])
        assert np.array_equal(a["id1"], p["i"]) and np.array_equal(a["force_t"].reshape(-1, 3),
                                                                   p["force_t"])
        pts = a["Points"].reshape(-1, 3)
        assert np.array_equal(pts[:m, :2], s["position"][p["i"]])
        np.testing.assert_allclose(pts[m:, :2], s["position"][p["j"]], atol=1e-15)
    vtk = pytest.importorskip("vtk", reason="the etree check above ran; VTK reader not installed")
    from vtk.util.numpy_support import vtk_to_numpy

    r = vtk.vtkXMLPolyDataReader()
    r.SetFileName(str(tmp_path / files[-1]))
    r.Update()
    pd = r.GetOutput()
    assert pd.GetNumberOfLines() == len(nets[-1]["pairs"]["i"])
    assert np.array_equal(vtk_to_numpy(pd.GetCellData().GetArray("fn")),
                          np.linalg.norm(nets[-1]["pairs"]["force_n"], axis=1))


def test_no_contacts_stored_is_named(run, tmp_path, capsys):
    bare = tmp_path / "bare.h5"
    shutil.copy(run[0], bare)
    with h5py.File(bare, "a") as f:
        del f["contacts"]
    assert main(["export", str(bare), "--format", "csv", "--contacts", "-o",
                 str(tmp_path / "out")]) == 2
    assert "contacts: true" in capsys.readouterr().err
    # without --contacts the particles are exported alone
    assert main(["export", str(bare), "--format", "csv", "-o", str(tmp_path / "out")]) == 0
    assert not list((tmp_path / "out").glob("*contacts*"))
