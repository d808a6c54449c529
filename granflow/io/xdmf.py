"""XDMF sidecar describing the HDF5 snapshots as a time series for ParaView (and any reader of
XDMF, such as VTK's ``vtkXdmfReader``).

One temporal collection; each time step is a spatial collection of two uniform grids:

* ``particles``: a ``Polyvertex`` point cloud (geometry ``XY`` in 2D, ``XYZ`` in 3D) with every
  H5MD element of ``/particles/all`` as a point attribute: (N,) frames as scalars (radius,
  ``material`` (the H5MD ``species``), id, removed, the 2D spin), (N, 3) frames as vectors
  (velocity, force, the 3D spin).
* ``walls`` (when walls are present at that time): the frame's rows of ``/walls/mesh``,
  ``Polyline`` segments in 2D and ``Triangle`` cells in 3D, with the cell attribute
  ``wall_row`` (the row of ``/walls``, whose ``id`` names the wall).

Each item is a ``HyperSlab`` of the appendable (T, N, ...) dataset (frame k of it) or of the
concatenated wall arrays (the frame's rows), so the sidecar refers to the data as stored, with
no copy and no XDMF ``Function`` items (ParaView's Xdmf3 reader drops attributes built from
those without a word). The HDF5 file is named by its file name only, so both files may move
together.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from granflow.io import h5md

# numpy dtype kind + size -> XDMF NumberType, Precision
_TYPES = {("f", 8): ("Float", 8), ("f", 4): ("Float", 4), ("i", 8): ("Int", 8),
          ("i", 4): ("Int", 4), ("i", 1): ("Char", 1), ("u", 1): ("UChar", 1),
          ("u", 4): ("UInt", 4), ("b", 1): ("UChar", 1)}


def describe_file(f) -> dict:
    """What the sidecar needs to know of an open output file (h5py): the frame times, the
    shape of one frame and the dtype of each particle element, and the wall rows per frame."""
    g = f[h5md.PARTICLES]
    elements = {h5md.SNAPSHOT_NAMES.get(k, k): (k, tuple(g[k]["value"].shape),
                                                np.dtype(g[k]["value"].dtype))
                for k in g if k != "box"}
    desc = {"times": g["position/time"][()].tolist(), "elements": elements, "walls": None}
    if f"{h5md.WALL_MESH}/points" in f:
        w = f[h5md.WALL_MESH]
        desc["walls"] = {k: w[k][()] for k in ("point_start", "point_count", "cell_start",
                                                 "cell_count")}
        desc["walls"].update({k: (tuple(w[k].shape), np.dtype(w[k].dtype))
                              for k in h5md.WALL_FIELDS})
    return desc


def _item(ref: str, shape: tuple, dtype: np.dtype) -> str:
    ntype, prec = _TYPES.get((dtype.kind, dtype.itemsize), ("Float", 8))
    dims = " ".join(str(s) for s in shape)
    return (f'<DataItem Dimensions="{dims}" NumberType="{ntype}" Precision="{prec}" '
            f'Format="HDF">{ref}</DataItem>')


def _slab(ref: str, shape: tuple, dtype: np.dtype, start: int, count: int) -> str:
    """Rows ``start`` .. ``start + count`` (first axis) of the dataset ``ref`` of ``shape``, as
    an XDMF hyperslab of dimensions (count, *shape[1:]), or of shape[1:] if count is None
    (one frame of a (T, ...) dataset)."""
    rank = len(shape)
    first = [start] + [0] * (rank - 1)
    counts = [1 if count is None else count] + list(shape[1:])
    out = counts[1:] if count is None else counts
    dims = " ".join(str(s) for s in out)
    sel = " ".join(str(v) for v in first + [1] * rank + counts)
    return (f'<DataItem ItemType="HyperSlab" Dimensions="{dims}" Type="HyperSlab">'
            f'<DataItem Dimensions="3 {rank}" Format="XML">{sel}</DataItem>'
            f'{_item(ref, shape, dtype)}</DataItem>')


def _particles(h5name: str, desc: dict, k: int) -> str:
    elements = desc["elements"]
    stored, shape, dtype = elements["position"]
    n, dim = shape[1], shape[2]
    ref = f"{h5name}:/{h5md.PARTICLES}"
    lines = ['      <Grid Name="particles" GridType="Uniform">',
             f'        <Topology TopologyType="Polyvertex" NumberOfElements="{n}"/>',
             f'        <Geometry GeometryType="{"XYZ" if dim == 3 else "XY"}">'
             f'{_slab(f"{ref}/position/value", shape, dtype, k, None)}</Geometry>']
    for name, (stored, shp, dt) in elements.items():
        if name == "position" or len(shp) < 2 or shp[1] != n:
            continue
        if len(shp) == 2:
            kind = "Scalar"
        elif len(shp) == 3 and shp[2] == 3:
            kind = "Vector"
        else:
            continue
        lines.append(f'        <Attribute Name="{name}" AttributeType="{kind}" Center="Node">'
                     f'{_slab(f"{ref}/{stored}/value", shp, dt, k, None)}</Attribute>')
    lines.append("      </Grid>")
    return "\n".join(lines)


def _walls(h5name: str, desc: dict, k: int) -> str | None:
    w = desc["walls"]
    if w is None or w["cell_count"][k] == 0:
        return None
    p0, pn, c0, cn = (int(w[key][k]) for key in ("point_start", "point_count", "cell_start",
                                                  "cell_count"))
    (pshape, pdt), (cshape, cdt), (rshape, rdt) = (w[key] for key in h5md.WALL_FIELDS)
    topology = "Polyline" if cshape[1] == 2 else "Triangle"
    per = ' NodesPerElement="2"' if cshape[1] == 2 else ""
    ref = f"{h5name}:/{h5md.WALL_MESH}"
    geometry = "XYZ" if pshape[1] == 3 else "XY"
    return "\n".join([
        '      <Grid Name="walls" GridType="Uniform">',
        f'        <Topology TopologyType="{topology}" NumberOfElements="{cn}"{per}>'
        f'{_slab(ref + "/cells", cshape, cdt, c0, cn)}</Topology>',
        f'        <Geometry GeometryType="{geometry}">'
        f'{_slab(ref + "/points", pshape, pdt, p0, pn)}</Geometry>',
        '        <Attribute Name="wall_row" AttributeType="Scalar" Center="Cell">'
        f'{_slab(ref + "/row", rshape, rdt, c0, cn)}</Attribute>',
        "      </Grid>"])


def write_xdmf(h5_path: Path, desc: dict) -> Path:
    """Write ``<run>.xdmf`` beside ``<run>.h5`` for the snapshots of ``desc``
    (``describe_file`` of the output)."""
    h5name = Path(h5_path).name
    steps = []
    for k, t in enumerate(desc["times"]):
        parts = [_particles(h5name, desc, k)]
        walls = _walls(h5name, desc, k)
        if walls:
            parts.append(walls)
        steps.append(f'    <Grid Name="step{k}" GridType="Collection" CollectionType="Spatial">\n'
                     f'      <Time Value="{t:.12g}"/>\n' + "\n".join(parts)
                     + "\n    </Grid>")
    text = ('<?xml version="1.0" ?>\n<Xdmf Version="3.0">\n  <Domain>\n'
            '  <Grid Name="snapshots" GridType="Collection" CollectionType="Temporal">\n'
            + "\n".join(steps) + "\n  </Grid>\n  </Domain>\n</Xdmf>\n")
    path = Path(h5_path).with_suffix(".xdmf")
    path.write_text(text)
    return path


def write_xdmf_for(h5_path: Path) -> Path | None:
    """(Re)write the sidecar of an output file from the snapshots it holds; None if none.
    Files in the layout before H5MD are refused: convert them (``granflow upgrade``)."""
    import h5py

    with h5py.File(h5_path, "r") as f:
        if "snapshots" in f and h5md.PARTICLES not in f:
            raise ValueError(f"{h5_path}: snapshots in the layout before H5MD; convert the file "
                             "first (granflow upgrade OLD.h5 NEW.h5)")
        desc = describe_file(f) if h5md.frame_count(f) else None
    return write_xdmf(Path(h5_path), desc) if desc else None
