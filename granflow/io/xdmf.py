"""XDMF sidecar describing the HDF5 snapshots as a temporal collection of point clouds."""
from __future__ import annotations

from pathlib import Path


def write_xdmf(h5_path: Path, times: list[float], sizes: list[int], dim: int = 2) -> Path:
    """Write ``<run>.xdmf`` beside ``<run>.h5``; ParaView reads it as particles over time
    (radius, velocity vectors and spin as point attributes; 2D positions as XY geometry, 3D
    positions as XYZ with velocity and spin as plain 3-vector datasets)."""
    if dim == 3:
        return _write_xdmf3(h5_path, times, sizes)
    h5name = h5_path.name
    steps = []
    for k, (t, n) in enumerate(zip(times, sizes, strict=True)):
        g = f"{h5name}:/snapshots/{k:06d}"
        def item(name, dims, g=g):
            return (f'<DataItem Dimensions="{dims}" NumberType="Float" Precision="8" '
                    f'Format="HDF">{g}/{name}</DataItem>')
        steps.append(f"""    <Grid Name="step{k}" GridType="Uniform">
      <Time Value="{t:.12g}"/>
      <Topology TopologyType="Polyvertex" NumberOfElements="{n}"/>
      <Geometry GeometryType="XY">{item("position", f"{n} 2")}</Geometry>
      <Attribute Name="radius" AttributeType="Scalar" Center="Node">{item("radius", n)}</Attribute>
      <Attribute Name="spin" AttributeType="Scalar" Center="Node">{item("spin", n)}</Attribute>
      <Attribute Name="velocity" AttributeType="Vector" Center="Node">
        <DataItem ItemType="Function" Function="JOIN($0, $1, 0*$0)" Dimensions="{n} 3">
          <DataItem ItemType="HyperSlab" Dimensions="{n} 1">
            <DataItem Dimensions="3 2" Format="XML">0 0 1 1 {n} 1</DataItem>
            {item("velocity", f"{n} 2")}
          </DataItem>
          <DataItem ItemType="HyperSlab" Dimensions="{n} 1">
            <DataItem Dimensions="3 2" Format="XML">0 1 1 1 {n} 1</DataItem>
            {item("velocity", f"{n} 2")}
          </DataItem>
        </DataItem>
      </Attribute>
    </Grid>""")
    text = ('<?xml version="1.0" ?>\n<Xdmf Version="3.0">\n  <Domain>\n'
            '  <Grid Name="particles" GridType="Collection" CollectionType="Temporal">\n'
            + "\n".join(steps) + "\n  </Grid>\n  </Domain>\n</Xdmf>\n")
    path = h5_path.with_suffix(".xdmf")
    path.write_text(text)
    return path


def _write_xdmf3(h5_path: Path, times: list[float], sizes: list[int]) -> Path:
    h5name = h5_path.name
    steps = []
    for k, (t, n) in enumerate(zip(times, sizes, strict=True)):
        g = f"{h5name}:/snapshots/{k:06d}"

        def item(name, dims, g=g):
            return (f'<DataItem Dimensions="{dims}" NumberType="Float" Precision="8" '
                    f'Format="HDF">{g}/{name}</DataItem>')

        steps.append(f"""    <Grid Name="step{k}" GridType="Uniform">
      <Time Value="{t:.12g}"/>
      <Topology TopologyType="Polyvertex" NumberOfElements="{n}"/>
      <Geometry GeometryType="XYZ">{item("position", f"{n} 3")}</Geometry>
      <Attribute Name="radius" AttributeType="Scalar" Center="Node">{item("radius", n)}</Attribute>
      <Attribute Name="velocity" AttributeType="Vector" Center="Node">{item("velocity", f"{n} 3")}</Attribute>
      <Attribute Name="spin" AttributeType="Vector" Center="Node">{item("spin", f"{n} 3")}</Attribute>
    </Grid>""")
    text = ('<?xml version="1.0" ?>\n<Xdmf Version="3.0">\n  <Domain>\n'
            '  <Grid Name="particles" GridType="Collection" CollectionType="Temporal">\n'
            + "\n".join(steps) + "\n  </Grid>\n  </Domain>\n</Xdmf>\n")
    path = h5_path.with_suffix(".xdmf")
    path.write_text(text)
    return path
