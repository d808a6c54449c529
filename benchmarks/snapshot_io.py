"""Snapshot output cost: the H5MD layout (appendable (T, N, 3) datasets, granflow/io/h5md.py)
against the layout before it (one HDF5 group per snapshot), for the same data.

Prints per layout: the time to write T snapshots of N particles (all elements the snapshots
diagnostic writes), the file size, the time to read one snapshot back, and the time to read
one particle's trajectory (all T positions of particle i). Nothing is asserted: figures only.

    python benchmarks/snapshot_io.py [--particles 20000] [--snapshots 100]
"""
from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import h5py
import numpy as np

from granflow.io import h5md


def frames(n: int, t: int, seed: int = 1):
    rng = np.random.default_rng(seed)
    for k in range(t):
        yield k, {"position": rng.random((n, 3)), "velocity": rng.random((n, 3)),
                  "force": rng.random((n, 3)), "spin": rng.random(n), "radius": np.full(n, 1e-3),
                  "material": np.zeros(n, np.int64), "id": np.arange(n, dtype=np.int64),
                  "removed": np.zeros(n, np.int8)}


def write_h5md(path: Path, n: int, t: int) -> None:
    with h5py.File(path, "w") as f:
        h5md.write_metadata(f)
        h5md.write_box(f, ["none"] * 3, [1.0] * 3, [0.0] * 3, 2)
        for k, arrays in frames(n, t):
            h5md.append_frame(f, 100 * k, 0.01 * k, arrays)
            f.flush()


def write_groups(path: Path, n: int, t: int) -> None:
    with h5py.File(path, "w") as f:
        for k, arrays in frames(n, t):
            g = f.create_group(f"snapshots/{k:06d}")
            g.attrs["time"] = 0.01 * k
            for name, a in arrays.items():
                g.create_dataset(name, data=a)
            f.flush()


def timed(fn, *args) -> float:
    t0 = time.perf_counter()
    fn(*args)
    return time.perf_counter() - t0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--particles", type=int, default=20000)
    ap.add_argument("--snapshots", type=int, default=100)
    args = ap.parse_args()
    n, t, i = args.particles, args.snapshots, args.particles // 2
    with tempfile.TemporaryDirectory() as tmp:
        new, old = Path(tmp) / "h5md.h5", Path(tmp) / "groups.h5"
        rows = []
        w = timed(write_h5md, new, n, t)
        with h5py.File(new) as f:
            one = timed(lambda: f["particles/all/position/value"][t // 2])
            traj = timed(lambda: f["particles/all/position/value"][:, i])
        rows.append(("H5MD (T, N, 3)", w, new.stat().st_size, one, traj))
        w = timed(write_groups, old, n, t)
        with h5py.File(old) as f:
            one = timed(lambda: f[f"snapshots/{t // 2:06d}/position"][()])
            traj = timed(lambda: np.array([f[f"snapshots/{k:06d}/position"][i]
                                           for k in range(t)]))
        rows.append(("group per snapshot", w, old.stat().st_size, one, traj))
    print(f"{t} snapshots of {n} particles (8 elements each)")
    print(f"{'layout':<20} {'write s':>9} {'MB':>8} {'1 snapshot ms':>14} {'1 trajectory ms':>16}")
    for name, w, size, one, traj in rows:
        print(f"{name:<20} {w:9.3f} {size / 1e6:8.2f} {one * 1e3:14.3f} {traj * 1e3:16.3f}")


if __name__ == "__main__":
    main()
