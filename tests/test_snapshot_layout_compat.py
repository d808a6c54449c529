"""Output files of the earliest layout (one ``/snapshots/<k>`` group per snapshot, before
snapshots held 3-vectors, ids, the removed flag and wall cells) still read: ``read_snapshot``
gives them the current shape, ``granflow plot frame`` draws them with the walls of ``/walls``
(less those removed by then) and ``granflow export`` exports them. And ``write_xdmf_for``
rebuilds a run's sidecar from its file alone (files before H5MD: after ``granflow upgrade``)."""
from __future__ import annotations

import csv

import h5py
import numpy as np
import pytest
import yaml

from granflow.cli import main
from granflow.cli.plot import load_snapshot
from granflow.io.snapshots import read_snapshot
from granflow.io.xdmf import write_xdmf_for
from tests import output_runs as runs


def old_layout_file(path):
    """A file in the earlier layout: 2D vectors (N, 2), no id / removed / wall cells."""
    raw = {"walls": [{"id": "floor", "points": [[0, 0], [1, 0]]},
                     {"id": "gate", "points": [[0, 0.5], [1, 0.5]], "remove_at": 0.5}]}
    with h5py.File(path, "w") as f:
        f.attrs["dt"] = 1e-3
        f.attrs["config_yaml"] = yaml.safe_dump(raw)
        for k, t in enumerate((0.0, 1.0)):
            g = f.create_group(f"snapshots/{k:06d}")
            g.attrs["time"] = t
            g["position"] = np.array([[0.2, 0.1 + t], [0.6, 0.1]])
            g["velocity"] = np.array([[1.0, -2.0], [0.0, 0.5]]) * (k + 1)
            g["force"] = np.array([[0.0, -9.81], [0.0, -19.62]])
            g["spin"] = np.array([0.1, -0.2])
            g["radius"] = np.array([0.05, 0.05])
            g["material"] = np.array([0, 1])
        f["walls/a"] = np.array([[0.0, 0.0], [0.0, 0.5]])
        f["walls/b"] = np.array([[1.0, 0.0], [1.0, 0.5]])
        f["walls/id"] = np.array(["floor", "gate"], dtype="S")
    return path


def test_old_layout_reads_in_the_current_shape(tmp_path):
    path = old_layout_file(tmp_path / "old.h5")
    with h5py.File(path) as f:
        s = read_snapshot(f, 1)
    assert s["velocity"].tolist() == [[2.0, -4.0, 0.0], [0.0, 1.0, 0.0]]
    assert s["force"].shape == (2, 3) and s["id"].tolist() == [0, 1]
    assert s["removed"].tolist() == [0, 0] and s["walls"] is None
    first, last = load_snapshot(path, 0), load_snapshot(path, 1)
    assert len(first["walls"]) == 2 and len(last["walls"]) == 1  # the gate removed at 0.5 s
    assert main(["export", str(path), "--format", "csv", "-o", str(tmp_path / "csv")]) == 0
    with (tmp_path / "csv" / "old_000001.csv").open() as fh:
        rows = list(csv.DictReader(fh))
    assert [float(r["vy"]) for r in rows] == [-4.0, 1.0]
    assert [float(r["spin_z"]) for r in rows] == [0.1, -0.2]


def test_sidecar_rebuilt_from_the_file(tmp_path):
    path = tmp_path / "run.h5"
    runs.run_case("short_form_2d", path)
    written = path.with_suffix(".xdmf").read_text()
    path.with_suffix(".xdmf").unlink()
    assert write_xdmf_for(path) == path.with_suffix(".xdmf")
    assert path.with_suffix(".xdmf").read_text() == written
    with pytest.raises(ValueError, match="granflow upgrade"):
        write_xdmf_for(old_layout_file(tmp_path / "bare.h5"))
    with h5py.File(tmp_path / "none.h5", "w"):
        pass
    assert write_xdmf_for(tmp_path / "none.h5") is None
