"""Snapshots of both engines (whole-law 2D, slots 2D and 3D) read back through VTK's XDMF
reader, as ParaView reads them: velocity, force, id, material and the removed flag arrive on the
particles with the values of the HDF5 file and of the physics (free fall, sink), and the walls
present at each time arrive as a second grid (a removed wall disappears, a moving one moves), and
one frame renders from those grids off screen."""
from __future__ import annotations

import h5py
import numpy as np
import pytest

from granflow.cli.plot import load_snapshot
from granflow.io.snapshots import iter_snapshots
from tests import output_runs as runs
from tests.output_runs import case_fixture  # noqa: F401 (the fixture "case")

vtk = pytest.importorskip("vtk")
from vtk.util.numpy_support import vtk_to_numpy  # noqa: E402


def read_xdmf(path):
    """{time: {block name: vtk dataset}} of every time step of the sidecar."""
    reader = vtk.vtkXdmfReader()
    reader.SetFileName(str(path.with_suffix(".xdmf")))
    reader.UpdateInformation()
    times = reader.GetOutputInformation(0).Get(vtk.vtkStreamingDemandDrivenPipeline.TIME_STEPS())
    out = {}
    for t in times:
        reader.UpdateTimeStep(t)
        mb = reader.GetOutputDataObject(0)
        blocks = {}
        for b in range(mb.GetNumberOfBlocks()):
            name = mb.GetMetaData(b).Get(vtk.vtkCompositeDataSet.NAME()).split("[")[0]
            blk = vtk.vtkUnstructuredGrid()
            blk.DeepCopy(mb.GetBlock(b))
            blocks[name] = blk
        out[round(t, 9)] = blocks
    return out


def point_array(ds, name):
    arr = ds.GetPointData().GetArray(name)
    assert arr is not None, f"no point array {name}"
    return vtk_to_numpy(arr)


def test_particles_arrive_with_their_values(case):
    name, path, raw = case
    dim = 3 if name.endswith("3d") else 2
    xdmf = read_xdmf(path)
    with h5py.File(path) as f:
        snaps = list(iter_snapshots(f))
    assert len(snaps) == len(xdmf) == round(runs.DURATION / (runs.DT * runs.SNAPSHOT_EVERY)) + 1
    materials = list(raw["materials"])
    expected_material = [materials.index(p["material"]) for p in raw["particles"]]
    y0 = np.array([p["z" if dim == 3 else "y"] for p in raw["particles"]])
    seen_removed = 0
    for _, s in snaps:
        t = s["time"]
        grid = xdmf[round(t, 9)]["particles"]
        pts = vtk_to_numpy(grid.GetPoints().GetData())
        assert np.array_equal(pts[:, :dim], s["position"])
        vel = point_array(grid, "velocity")
        assert vel.shape == (5, 3) and np.array_equal(vel, s["velocity"])
        assert np.array_equal(point_array(grid, "force"), s["force"])
        assert point_array(grid, "id").tolist() == [0, 1, 2, 3, 4]
        assert point_array(grid, "material").tolist() == expected_material
        assert np.array_equal(point_array(grid, "radius"), s["radius"])
        removed = point_array(grid, "removed")
        for k in range(5):
            want = k in runs.FALLING and runs.free_fall_removed(y0[k], t)
            assert bool(removed[k]) == want, (t, k)
            seen_removed += want
            if k in runs.FALLING and not want:
                # free fall from rest: the half-step velocity is -g t within one step
                assert abs(vel[k, dim - 1] + runs.G * t) <= 2 * runs.G * runs.DT, (t, k)
                assert np.allclose(np.delete(vel[k], dim - 1), 0.0, atol=1e-9)
    assert seen_removed >= 3  # particle 3 in the last three snapshots' times 0.08.., 4 at 0.12


def wall_rows(blocks) -> list[int]:
    if "walls" not in blocks:
        return []
    return vtk_to_numpy(blocks["walls"].GetCellData().GetArray("wall_row")).tolist()


def test_walls_grid_per_snapshot(case):
    name, path, raw = case
    xdmf = read_xdmf(path)
    with h5py.File(path) as f:
        ids = [w.decode() for w in f["walls/id"][()]]
    for t, blocks in xdmf.items():
        rows = wall_rows(blocks)
        present = {ids[r] for r in rows}
        lid = "tube" if name.endswith("3d") else "lid"
        assert (lid in present) == (t < runs.LID_REMOVED_AT), t
        walls = blocks["walls"]
        pts = vtk_to_numpy(walls.GetPoints().GetData())
        if name.endswith("3d"):
            assert all(walls.GetCellType(c) == vtk.VTK_TRIANGLE for c in range(len(rows)))
            assert {"floor", "floor2", "ground"} <= present
            # the floor triangle's corners are where the config put them
            k = rows.index(ids.index("floor"))
            cell = walls.GetCell(k)
            corners = pts[[cell.GetPointId(i) for i in range(3)]]
            assert np.allclose(corners, raw["walls"][0]["triangle"])
            # the infinite ground plane is drawn as a patch in its plane covering the run
            g = [c for c, r in enumerate(rows) if ids[r] == "ground"]
            ground = pts[[walls.GetCell(c).GetPointId(i) for c in g for i in range(3)]]
            assert np.allclose(ground[:, 2], -0.5)
            assert ground[:, 0].min() < -0.02 and ground[:, 0].max() > 0.30
        else:
            assert {walls.GetCellType(c) for c in range(len(rows))} <= {vtk.VTK_LINE,
                                                                      vtk.VTK_POLY_LINE}
            assert sorted(present) == sorted({"floor", "slider"} | ({"lid"} if t < 0.05 else set()))
            k = rows.index(ids.index("slider"))
            cell = walls.GetCell(k)
            a = pts[cell.GetPointId(0)]
            # the slider moves at a constant velocity: x = x0 + v t (exactly, per step)
            assert a[0] == pytest.approx(-0.05 + runs.SLIDER_VX * t, abs=1e-9)


def test_plot_frame_reader_uses_the_snapshot_walls(case):
    name, path, _ = case
    if name.endswith("3d"):
        with pytest.raises(ValueError, match="3D"):
            load_snapshot(path, -1)
        return
    first, last = load_snapshot(path, 0), load_snapshot(path, -1)
    assert len(first["walls"]) == 4 and len(last["walls"]) == 2  # the lid's two segments gone
    assert last["velocity"].shape == (5, 3) and last["walls"].shape == (2, 2, 2)


def _render(blocks, size=200):
    """An off-screen picture (H, W, 3 uint8) of a 2D snapshot as ParaView draws it from the
    XDMF reader's grids: particles as disks of their radius (flat red), walls as lines (flat
    grey) on black, seen along -z with a parallel camera; the renderer and its window, for
    projections."""
    disk = vtk.vtkSphereSource()
    disk.SetThetaResolution(24)
    disk.SetPhiResolution(12)
    disk.SetRadius(1.0)  # scaled by the radius array
    glyph = vtk.vtkGlyph3D()
    glyph.SetInputData(blocks["particles"])
    glyph.SetInputArrayToProcess(0, 0, 0, vtk.vtkDataObject.FIELD_ASSOCIATION_POINTS, "radius")
    glyph.SetSourceConnection(disk.GetOutputPort())
    glyph.SetScaleModeToScaleByScalar()
    glyph.SetScaleFactor(1.0)
    ren = vtk.vtkRenderer()
    ren.SetBackground(0, 0, 0)
    for source, colour in ((glyph, (1, 0, 0)), (blocks.get("walls"), (0.5, 0.5, 0.5))):
        if source is None:
            continue
        mapper = vtk.vtkDataSetMapper()
        mapper.ScalarVisibilityOff()
        if isinstance(source, vtk.vtkAlgorithm):
            mapper.SetInputConnection(source.GetOutputPort())
        else:
            mapper.SetInputData(source)
        actor = vtk.vtkActor()
        actor.SetMapper(mapper)
        prop = actor.GetProperty()
        prop.SetColor(*colour)
        prop.SetAmbient(1.0)
        prop.SetDiffuse(0.0)
        prop.SetLineWidth(3)
        ren.AddActor(actor)
    win = vtk.vtkRenderWindow()
    win.SetOffScreenRendering(1)
    win.AddRenderer(ren)
    win.SetSize(size, size)
    ren.GetActiveCamera().ParallelProjectionOn()
    ren.ResetCamera()
    win.Render()
    grab = vtk.vtkWindowToImageFilter()
    grab.SetInput(win)
    grab.SetInputBufferTypeToRGB()
    grab.Update()
    image = vtk_to_numpy(grab.GetOutput().GetPointData().GetScalars())
    return image.reshape(size, size, 3)[::-1], ren, win  # rows from the top; the window
    # stays alive for the renderer's world-to-display projection


def test_one_frame_renders_from_the_xdmf_grids(case):
    """What ParaView shows: every particle of the last snapshot where its centre projects,
    and the walls present (the issue's 'render one frame' check)."""
    name, path, _ = case
    if name.endswith("3d"):
        pytest.skip("the picture check is 2D (seen along -z)")
    blocks = read_xdmf(path)[max(read_xdmf(path))]
    image, ren, _win = _render(blocks)
    if not image.any():
        pytest.skip("VTK cannot render off screen here (no EGL or OSMesa)")
    red = (image[..., 0] > 200) & (image[..., 1] < 60)
    grey = (np.abs(image.astype(int) - 128) < 30).all(axis=-1)
    pts = vtk_to_numpy(blocks["particles"].GetPoints().GetData())
    radius = point_array(blocks["particles"], "radius")
    h = image.shape[0]

    def pixel(point):
        ren.SetWorldPoint(*point, 1.0)
        ren.WorldToDisplay()
        x, y, _ = ren.GetDisplayPoint()
        return h - 1 - round(y), round(x)

    for p, r in zip(pts, radius, strict=True):  # red within half a radius of the centre
        (row, col), (_, edge) = pixel(p), pixel(p + [r, 0.0, 0.0])
        k = max(1, (edge - col) // 2)
        assert red[row - k:row + k + 1, col - k:col + k + 1].any(), f"no particle drawn at {p}"
    assert grey.sum() > 50  # the walls (floor and slider) are drawn
    assert red.sum() < 0.5 * red.size  # not a picture filled with one colour
