"""The H5MD 1.1 layout of the snapshots (granflow/io/h5md.py), for both engines (whole-law 2D,
slots 2D and 3D): the file passes the structural check against the specification
(granflow/io/h5md_check.py), one particle's trajectory is ``position/value[:, i]`` and follows
free fall until the sink, a removed particle keeps its row, and the check itself finds what
does not conform. Also: truncation for a resumed run, the box of a periodic domain, and
``granflow upgrade`` of a file in the layout before H5MD."""
from __future__ import annotations

import h5py
import numpy as np
import pytest

import granflow
from granflow.cli import main
from granflow.io import h5md, h5md_check
from granflow.io.hdf5 import RunWriter
from granflow.io.snapshots import iter_snapshots, read_snapshot, snapshot_count
from tests import output_runs as runs
from tests.output_runs import case_fixture  # noqa: F401 (the fixture "case")
from tests.test_snapshot_layout_compat import old_layout_file


def test_output_conforms_to_h5md(case):
    name, path, _ = case
    with h5py.File(path) as f:
        assert h5md_check.problems(f) == []
        assert list(f["h5md"].attrs["version"]) == [1, 1]
        assert f["h5md/creator"].attrs["name"] == "granflow"
        assert f["h5md/creator"].attrs["version"] == granflow.__version__
        g = f["particles/all"]
        assert {"position", "velocity", "force", "species", "id", "radius", "removed",
                "spin"} <= set(g)
        units = {k: g[k]["value"].attrs.get("unit") for k in g if k != "box"}
        assert units["position"] == "m" and units["velocity"] == "m s-1"
        assert units["force"] == "N" and units["radius"] == "m"
        assert g["position/time"].attrs["unit"] == "s"
        # every element shares position's step and time (hard links), steps are time / dt
        for k in g:
            el = g[k] if k != "box" else g["box/edges"]
            assert el["step"] == g["position/step"] and el["time"] == g["position/time"]
        dt = f.attrs["dt"]
        assert np.array_equal(g["position/step"][()], np.rint(g["position/time"][()] / dt))
        box = g["box"]
        assert box.attrs["dimension"] == 3 and list(box.attrs["boundary"]) == ["none"] * 3
        assert box.attrs["run_dimension"] == (3 if name.endswith("3d") else 2)


def test_trajectory_is_a_column_and_removed_particles_keep_their_row(case):
    name, path, raw = case
    up = 2 if name.endswith("3d") else 1
    with h5py.File(path) as f:
        g = f["particles/all"]
        t = g["position/time"][()]
        pos, removed = g["position/value"][()], g["removed/value"][()]
        assert pos.shape == (len(t), len(raw["particles"]), 3)
        assert np.array_equal(g["id/value"][()], np.tile(np.arange(5), (len(t), 1)))
        for k, s in iter_snapshots(f):  # the reader's frame k is row k of every element
            assert np.array_equal(s["position"], pos[k, :, : s["position"].shape[1]])
    if up == 1:
        assert np.all(pos[:, :, 2] == 0.0)  # 2D runs are stored with z = 0
    for i in runs.FALLING:
        y0 = raw["particles"][i]["z" if up == 2 else "y"]
        flag = np.array([runs.free_fall_removed(y0, tk) for tk in t])
        assert np.array_equal(removed[:, i].astype(bool), flag)
        free = ~flag
        # free fall from rest, leapfrog: within g dt t of the exact parabola
        exact = y0 - 0.5 * runs.G * t[free] ** 2
        assert np.allclose(pos[free, i, up], exact, atol=runs.G * runs.DT * t.max() + 1e-12)
        frozen = pos[flag, i]
        assert len(frozen) >= 1 and np.all(frozen == frozen[0])  # frozen where it crossed
        assert frozen[0][up] < runs.SINK


def test_observables_link_the_time_series(tmp_path, monkeypatch):
    monkeypatch.setenv("GRANFLOW_AUTHOR", "A. Author")
    path = tmp_path / "obs.h5"
    w = RunWriter(path, "", [], dt=0.5)
    w.timeseries("energy", {"t": np.array([0.5, 1.0, 2.0]), "kinetic": np.array([1.0, 2, 3])},
                 units="J")
    w.close()
    with h5py.File(path) as f:
        assert h5md_check.problems(f) == []
        el = f["observables/energy/kinetic"]
        assert el["value"] == f["timeseries/energy/kinetic"]  # a link, not a copy
        assert el["time"] == f["timeseries/energy/t"]
        assert el["step"][()].tolist() == [1, 2, 4] and el["value"].attrs["unit"] == "J"
        assert f["h5md/author"].attrs["name"] == "A. Author"


def _frames(path, n_frames, n=3, walls=True):
    w = RunWriter(path, "", [], dt=1e-3)
    def position(k):
        return np.column_stack([np.full(n, 0.1 * k), np.arange(n), np.zeros(n)])

    w.box(*h5md.box_of([(0.0, 2.0), None, None], position(0), np.full(n, 0.1),
                       np.zeros((0, 2))), 2)
    for k in range(n_frames):
        pos = position(k)
        walls_k = (np.array([[0.0, -1.0], [1.0, -1.0 - k]]), np.array([[0, 1]]),
                   np.array([0])) if walls and k != 1 else (np.zeros((0, 2)),
                                                            np.zeros((0, 2), int),
                                                            np.zeros(0, int))
        w.snapshot(k * 0.01, {"position": pos, "velocity": pos, "id": np.arange(n)},
                   step=10 * k, walls=walls_k)
    return w


def test_periodic_box_truncation_and_refused_frames(tmp_path):
    path = tmp_path / "frames.h5"
    w = _frames(path, 4)
    with pytest.raises(ValueError, match="increase"):
        w.snapshot(0.0, {"position": np.zeros((3, 3)), "velocity": np.zeros((3, 3)),
                         "id": np.arange(3)}, step=30)
    with pytest.raises(ValueError, match="N stays constant"):
        w.snapshot(0.5, {"position": np.zeros((2, 3)), "velocity": np.zeros((2, 3)),
                         "id": np.arange(2)}, step=50)
    w.close()
    with h5py.File(path) as f:
        box = f["particles/all/box"]
        assert list(box.attrs["boundary"]) == ["periodic", "none", "none"]
        assert box["edges/value"][0][0] == 2.0 and box["lower"][0] == 0.0
        # open axes: the particles' extent grown by their radius
        assert box["edges/value"][0][1] == pytest.approx(2.0 + 0.2)
        assert read_snapshot(f, 1)["walls"][2].size == 0  # no walls in frame 1
        assert read_snapshot(f, 3)["walls"][0][1].tolist() == [1.0, -4.0]
    with h5py.File(path, "a") as f:
        h5md.truncate(f, 2)
    with h5py.File(path) as f:
        assert h5md_check.problems(f) == []
        assert snapshot_count(f) == 2 and len(f["particles/all/box/edges/value"]) == 2
        assert f["walls/mesh/points"].shape == (2, 2) and len(f["walls/mesh/cell_count"]) == 2
    w = RunWriter.reopen(path, 2)  # a resumed run appends after the kept frames
    w.snapshot(0.02, {"position": np.ones((3, 3)), "velocity": np.ones((3, 3)),
                      "id": np.arange(3)}, step=20, walls=(np.ones((1, 2)), np.zeros((0, 2)),
                                                           np.zeros(0)))
    w.close()
    with h5py.File(path) as f:
        assert h5md_check.problems(f) == []
        assert f["particles/all/position/step"][()].tolist() == [0, 10, 20]
        assert read_snapshot(f, -1)["walls"][0].tolist() == [[1.0, 1.0]]
    with h5py.File(path, "a") as f:  # back to no frames: the box stays, frames append again
        h5md.truncate(f, 0)
        assert snapshot_count(f) == 0 and "walls/mesh" not in f
        h5md.append_frame(f, 0, 0.0, {"position": np.zeros((3, 3))})
        assert h5md_check.problems(f) == [] and len(f["particles/all/box/edges/value"]) == 1


@pytest.mark.parametrize("damage, found", [
    (lambda f: f["h5md"].attrs.__setitem__("version", [1, 0]), "version"),
    (lambda f: f["h5md/creator"].attrs.__delitem__("version"), "creator"),
    (lambda f: f["particles/all/box"].attrs.__setitem__("boundary", ["periodic", "none"]),
     "boundary"),
    (lambda f: f["particles/all/box"].__delitem__("edges"), "edges"),
    (lambda f: f["particles/all/position/step"].__setitem__(2, 5), "increase"),
    (lambda f: f["particles/all/velocity"].__delitem__("value"), "value"),
    (lambda f: f.create_dataset("particles/all/force", data=np.zeros((4, 3, 2))), "force"),
    (lambda f: f.create_dataset("particles/all/species", data=np.zeros((4, 2))), "N ="),
    (lambda f: f["particles/all/id/value"].attrs.__setitem__("unit", 3), "unit"),
])
def test_structural_check_finds_what_does_not_conform(tmp_path, damage, found):
    path = tmp_path / "frames.h5"
    _frames(path, 4).close()
    with h5py.File(path, "a") as f:
        assert h5md_check.problems(f) == []
        damage(f)
        assert any(found in p for p in h5md_check.problems(f)), h5md_check.problems(f)


def test_upgrade_converts_the_earlier_layout(tmp_path, capsys):
    old = old_layout_file(tmp_path / "old.h5")
    with h5py.File(old) as f:
        before = [s for _, s in iter_snapshots(f)]
    with pytest.raises(ValueError, match="upgrade"):
        RunWriter.reopen(old, 1)
    new = tmp_path / "new.h5"
    assert main(["upgrade", str(old), str(new)]) == 0
    assert main(["upgrade", str(old), str(new)]) == 2  # no overwriting
    assert main(["upgrade", str(new), str(tmp_path / "again.h5")]) == 2  # already H5MD
    assert "error" in capsys.readouterr().err
    with h5py.File(new) as f:
        assert h5md_check.problems(f) == []
        after = [s for _, s in iter_snapshots(f)]
        assert f["particles/all/position/step"][()].tolist() == [0, 1000]
        assert [w.decode() for w in f["walls/id"][()]] == ["floor", "gate"]
    assert len(after) == len(before) == 2
    for a, b in zip(before, after, strict=True):
        assert a["time"] == b["time"]
        for key in ("position", "velocity", "force", "spin", "radius", "material", "id",
                    "removed"):
            assert np.array_equal(a[key], b[key]), key
    assert new.with_suffix(".xdmf").exists()


def test_upgrade_of_the_layout_before_h5md_gives_the_run_back(case, tmp_path):
    """A run's snapshots written back in the layout of the version before H5MD (one group per
    snapshot, with 3-vectors, id, removed and wall cells), then upgraded: the same file again."""
    name, path, _ = case
    old, new = tmp_path / "before.h5", tmp_path / "after.h5"
    with h5py.File(path) as f, h5py.File(old, "w") as g:
        for k, v in f.attrs.items():
            g.attrs[k] = v
        f.copy(f["walls"], g, name="walls")
        del g["walls/mesh"]
        for k, s in iter_snapshots(f):
            grp = g.create_group(f"snapshots/{k:06d}")
            grp.attrs["time"] = s["time"]
            for key in ("position", "velocity", "spin", "radius", "material", "force", "id",
                        "removed"):
                grp[key] = s[key]
            for key, a in zip(("wall_points", "wall_cells", "wall_row"), s["walls"], strict=True):
                grp[key] = a
    assert main(["upgrade", str(old), str(new)]) == 0
    with h5py.File(path) as a, h5py.File(new) as b:
        assert h5md_check.problems(b) == []
        for k in ("position", "velocity", "force", "spin", "radius", "species", "id", "removed",
                  "box/edges"):
            assert np.array_equal(a[f"particles/all/{k}/value"][()],
                                  b[f"particles/all/{k}/value"][()]), k
        assert np.array_equal(a["particles/all/position/step"][()],
                              b["particles/all/position/step"][()])
        for k in ("points", "cells", "row", "cell_start", "cell_count"):
            assert np.array_equal(a[f"walls/mesh/{k}"][()], b[f"walls/mesh/{k}"][()]), k
