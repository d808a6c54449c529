"""HDF5 output of a run (layout in docs/output-format.md), readable with plain h5py/numpy.

    /                  attrs: granflow_version, config_yaml, plugin_manifest (JSON),
                              kernel (combination), dt, n_steps, created
    /timeseries/<name> one dataset per column ("t" and the quantities), attrs units
    /tables/<name>     one dataset per column (e.g. collisions)
    /h5md, /particles/all/<element>/{step,time,value}, /walls/mesh, /observables
                       the H5MD 1.1 layout of the snapshots and time series (granflow/io/h5md.py)
    /walls             segment end points a, b (final), wall id per segment (slot engine:
                       kind, geometry, id per primitive)
    /summary           attrs: measured quantities at the end of the run

Snapshots are flushed as they are written. An XDMF sidecar (same name, .xdmf) is kept current
(every 20 snapshots and at the end) so ParaView opens the particles and walls of the snapshots
directly as a time series (granflow/io/xdmf.py).
"""
from __future__ import annotations

import json
import time
from pathlib import Path

import h5py
import numpy as np

from granflow._version import __version__
from granflow.io import contacts, h5md
from granflow.io.xdmf import describe_file, write_xdmf


class RunWriter:
    """Writes one run's output file. ``RunWriter.reopen`` continues a file after a resume."""

    def __init__(self, path: str | Path, config_yaml: str, manifest: list[dict], **attrs):
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self.f = h5py.File(self.path, "w")
        self.f.attrs["granflow_version"] = __version__
        self.f.attrs["config_yaml"] = config_yaml
        self.f.attrs["plugin_manifest"] = json.dumps(manifest)
        self.f.attrs["created"] = time.strftime("%Y-%m-%dT%H:%M:%S%z")
        for k, v in attrs.items():
            self.f.attrs[k] = v
        h5md.write_metadata(self.f)
        self.snapshot_times: list[float] = []

    @classmethod
    def reopen(cls, path: str | Path, snapshots: int) -> RunWriter:
        """Continue the output of an interrupted run from its checkpoint: snapshots after the
        first ``snapshots`` and everything written at the end of a run (time series, tables,
        summary) are dropped, since the resumed run writes them again."""
        self = cls.__new__(cls)
        self.path = Path(path)
        if not self.path.exists():
            raise FileNotFoundError(f"output file '{path}' of the checkpointed run is missing")
        self.f = h5py.File(self.path, "a")
        if "snapshots" in self.f:
            self.f.close()
            raise ValueError(f"'{path}' holds snapshots in the layout of granflow before H5MD; "
                             "resume it with the version that wrote it, or convert it first "
                             "(granflow upgrade OLD.h5 NEW.h5)")
        self.clear_results()
        h5md.truncate(self.f, snapshots)
        contacts.truncate(self.f, snapshots)
        n = h5md.frame_count(self.f)
        self.snapshot_times = (self.f[h5md.PARTICLES]["position/time"][()].tolist()
                               if n else [])
        self.f.attrs["resumed"] = int(self.f.attrs.get("resumed", 0)) + 1
        return self

    def clear_results(self) -> None:
        """Remove what is written at the end of a run (and at checkpoints): time series with
        their H5MD observables, tables, summary."""
        h5md.drop_observables(self.f)
        for group in ("timeseries", "tables", "summary"):
            if group in self.f:
                del self.f[group]

    def timeseries(self, name: str, columns: dict[str, np.ndarray], units: str = "SI",
                   description: str = "") -> None:
        g = self.f.require_group("timeseries").create_group(name)
        g.attrs["units"] = units
        g.attrs["description"] = description or ""
        for k, v in columns.items():
            g.create_dataset(k, data=np.asarray(v))
        dt = self.f.attrs.get("dt")
        h5md.link_observables(self.f, name, float(dt) if dt is not None else None)

    def table(self, name: str, columns: dict[str, np.ndarray], description: str = "") -> None:
        g = self.f.require_group("tables").create_group(name)
        g.attrs["description"] = description or ""
        for k, v in columns.items():
            g.create_dataset(k, data=np.asarray(v))

    def box(self, boundary: list[str], edges, lower, run_dimension: int) -> None:
        """The particles' box (H5MD, 3 axes): "periodic" or "none" per axis, lengths and lower
        corner (m), and the run's dimension (2 or 3)."""
        h5md.write_box(self.f, boundary, edges, lower, run_dimension)

    def snapshot(self, t: float, arrays: dict[str, np.ndarray], step: int,
                 walls: tuple | None = None) -> None:
        """Append one snapshot at time ``t`` (s), step ``step``: the per-particle ``arrays``
        (config order) and the walls present, (points, cells, row) or None."""
        k = h5md.append_frame(self.f, step, t, arrays)
        if walls is not None:
            h5md.append_walls(self.f, *walls)
        self.snapshot_times.append(t)
        self.f.flush()
        if k % 20 == 0:  # keep the sidecar current without rewriting it at every snapshot
            write_xdmf(self.path, describe_file(self.f))

    def contacts(self, pairs: dict[str, np.ndarray], walls: dict[str, np.ndarray]) -> None:
        """The contact network of the snapshot just written (granflow/io/contacts.py)."""
        contacts.append(self.f, pairs, walls)
        self.f.flush()

    def _wall_group(self) -> h5py.Group:
        """``/walls`` without its definition datasets (the per-snapshot ``mesh`` stays)."""
        g = self.f.require_group("walls")
        for k in ("a", "b", "id", "kind", "geometry"):
            if k in g:
                del g[k]
        return g

    def walls(self, a: np.ndarray, b: np.ndarray, ids: list[str]) -> None:
        g = self._wall_group()
        g.create_dataset("a", data=a)
        g.create_dataset("b", data=b)
        g.create_dataset("id", data=np.array(ids, dtype="S"))

    def wall_shapes(self, kind: np.ndarray, geo: np.ndarray, ids: list[str]) -> None:
        """The slot engine's walls: kind (granflow.engine.constants WALL_*) and geometry rows
        (m) per primitive, and the wall id of each."""
        g = self._wall_group()
        g.create_dataset("kind", data=kind)
        g.create_dataset("geometry", data=geo)
        g.create_dataset("id", data=np.array(ids, dtype="S"))

    def summary(self, measured: dict[str, float], **attrs) -> None:
        g = self.f.require_group("summary")
        for k, v in measured.items():
            g.attrs[k] = v
        for k, v in attrs.items():
            g.attrs[k] = v

    def close(self) -> None:
        if self.snapshot_times:
            write_xdmf(self.path, describe_file(self.f))
        if self.f:
            self.f.close()
            self.f = None
