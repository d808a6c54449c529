"""Converting an output file written before the H5MD layout (one ``/snapshots/<k>`` group per
snapshot) into the current layout (``granflow upgrade OLD.h5 NEW.h5``; docs/output-format.md).

Everything but the snapshots is copied as it is (root attributes, ``/timeseries``, ``/tables``,
``/walls``, ``/summary``); the snapshots, read through ``granflow.io.snapshots.read_snapshot``
(so files of the earliest layout get 3-vectors, ids and the removed flag too), are appended to
``/particles/all`` and ``/walls/mesh``; the box comes from the config's ``domain``, the
``/observables`` from the time series, and the XDMF sidecar is written beside NEW.h5.
"""
from __future__ import annotations

from pathlib import Path

import h5py
import numpy as np
import yaml

from granflow.io import h5md
from granflow.io.snapshots import iter_snapshots, read_snapshot, snapshot_count
from granflow.io.xdmf import describe_file, write_xdmf

_NOT_ELEMENTS = ("time", "step", "walls")


def _periodic(f, dim: int) -> list:
    raw = yaml.safe_load(f.attrs.get("config_yaml", "")) or {}
    domain = raw.get("domain") or {}
    return [domain.get(f"periodic_{axis}") for axis in "xyz"[:dim]]


def upgrade(old: str | Path, new: str | Path) -> Path:
    """Write ``new``: the output ``old`` in the H5MD layout. Refuses a file already in it and
    an existing ``new``."""
    old, new = Path(old), Path(new)
    if new.exists() or new.resolve() == old.resolve():
        raise FileExistsError(f"{new} exists: give a new file name")
    with h5py.File(old, "r") as src:
        if h5md.PARTICLES in src:
            raise ValueError(f"{old}: already in the H5MD layout")
        with h5py.File(new, "w") as dst:
            for k, v in src.attrs.items():
                dst.attrs[k] = v
            for name in src:
                if name != "snapshots":
                    src.copy(src[name], dst, name=name)
            h5md.write_metadata(dst)
            dt = float(src.attrs["dt"]) if "dt" in src.attrs else None
            if snapshot_count(src):
                first = read_snapshot(src, 0)
                points = first["walls"][0] if first["walls"] is not None else np.zeros(0)
                dim = first["position"].shape[1]
                box = h5md.box_of(_periodic(src, dim) + [None] * (3 - dim),
                                  h5md.as_three(first["position"]), first["radius"], points)
                h5md.write_box(dst, *box, dim)
            for k, s in iter_snapshots(src):
                step = int(round(s["time"] / dt)) if dt else k
                arrays = {n: a for n, a in s.items() if n not in _NOT_ELEMENTS}
                arrays["position"] = h5md.as_three(arrays["position"])
                h5md.append_frame(dst, step, s["time"], arrays)
                if s["walls"] is not None:
                    h5md.append_walls(dst, *s["walls"])
            for name in dst.get("timeseries", {}):
                h5md.link_observables(dst, name, dt)
            if h5md.frame_count(dst):
                write_xdmf(new, describe_file(dst))
    return new
