"""The ball-wall candidate search of a neighbour-list rebuild: the wall bins
(engine/wall_bins.py) against testing every wall row against every particle.

    python benchmarks/wall_candidates.py [--particles 10000] [--triangles 2000] [--reps 5]

A bed of spheres (radius 5 mm) on a floor meshed into triangles (an STL-like wall of
``--triangles`` rows) inside a 0.5 m square; prints the time of one search each way and the
candidate count (equal by construction; tests/slots/test_wall_bins.py checks the lists).
"""
from __future__ import annotations

import argparse
import time

import numpy as np
from numba import njit

from granflow.engine import constants as K
from granflow.engine.bundles import search_bundles
from granflow.engine.wall_bins import find_wall_pairs_binned
from granflow.engine.walls import image_point, wall_normal


@njit
def every_wall(P, W, f, iv, out_i, out_w):
    """Every wall row against every particle (the search before the wall bins)."""
    n = 0
    for i in range(P.pos.shape[0]):
        for w in range(W.kind.shape[0]):
            q = image_point(W.kind[w], W.geo, w, P.pos[i, 0], P.pos[i, 1], P.pos[i, 2], f, iv)
            if wall_normal(W.kind[w], W.geo, w, q[0], q[1], q[2])[3] < (
                    P.rad[i] + f[K.F_RANGE] + f[K.F_SKIN]):
                if n < out_i.shape[0]:
                    out_i[n] = i
                    out_w[n] = w
                n += 1
    return n


def floor_mesh(triangles: int, size: float = 0.5) -> tuple[np.ndarray, np.ndarray]:
    """(kinds, geometry rows) of a square floor of about ``triangles`` triangles."""
    m = max(1, int(np.sqrt(triangles / 2)))
    xs = np.linspace(0.0, size, m + 1)
    rows = []
    for a in range(m):
        for b in range(m):
            p00, p10 = (xs[a], xs[b], 0.0), (xs[a + 1], xs[b], 0.0)
            p01, p11 = (xs[a], xs[b + 1], 0.0), (xs[a + 1], xs[b + 1], 0.0)
            rows.append([*p00, *p10, *p11, 0, 0, 0])
            rows.append([*p00, *p11, *p01, 0, 0, 0])
    geo = np.array(rows, float)
    return np.full(len(geo), K.WALL_TRIANGLE, np.int64), geo


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--particles", type=int, default=10000)
    ap.add_argument("--triangles", type=int, default=2000)
    ap.add_argument("--reps", type=int, default=5)
    a = ap.parse_args(argv)
    rng = np.random.default_rng(1)
    n = a.particles
    pos = np.column_stack([rng.uniform(0, 0.5, n), rng.uniform(0, 0.5, n),
                           rng.uniform(0.004, 0.1, n)])
    P, W = search_bundles(pos, np.full(n, 0.005), *floor_mesh(a.triangles))
    f = np.zeros(K.N_F)
    iv = np.zeros(K.N_I, np.int64)
    f[K.F_RMAX], f[K.F_SKIN] = 0.005, 0.001
    out_i = np.zeros(20 * n, np.int64)
    out_w = np.zeros(20 * n, np.int64)
    print(f"{n} spheres, {len(W.kind)} floor triangles")
    for name, fn in (("wall bins", find_wall_pairs_binned), ("every wall", every_wall)):
        count = fn(P, W, f, iv, out_i, out_w)  # compile
        t = []
        for _ in range(a.reps):
            t0 = time.perf_counter()
            fn(P, W, f, iv, out_i, out_w)
            t.append(time.perf_counter() - t0)
        print(f"  {name:>10}: {min(t) * 1e3:9.2f} ms per search (best of {a.reps}), "
              f"{count} candidates")


if __name__ == "__main__":
    main()
