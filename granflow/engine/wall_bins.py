"""Ball-wall candidates through a grid of wall bins (njit), so a rebuild with many wall rows
(an STL mesh of thousands of triangles) does not test every wall against every particle.

Each bounded wall row (segment, triangle, finite cylinder, annulus, cone) is entered into the
cells of a uniform grid that its axis-aligned bounding box, grown by R_max + range + skin,
overlaps; along a periodic axis the cells wrap, so every periodic copy of the wall is entered.
A particle then tests the walls of its own cell plus the unbounded ones (planes, infinite
cylinders) and the few whose box covers too many cells to be worth entering (more than
``MAX_CELLS_PER_WALL``): a superset of the walls within reach, tested with the exact distance
to the wall's nearest periodic copy as before (walls.image_point). The result is the same
candidate list, sorted by (particle, wall row), as testing every wall (tests/slots/
test_wall_bins.py compares the two). The grid spans the particles (the periodic box along a
periodic axis); cells are at least twice the reach wide, at most 4 N + 64 of them.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from granflow.engine import constants as K
from granflow.engine.walls import image_point, wall_normal

MAX_CELLS_PER_WALL = 4096  # a wall whose box covers more cells is tested by every particle


@njit(cache=True)
def wall_box(kind, geo, row, dim):
    """(lo (3,), hi (3,), bounded) of wall row's axis-aligned bounding box (m); unbounded
    kinds (planes, infinite cylinders) give bounded False."""
    lo = np.full(3, np.inf)
    hi = np.full(3, -np.inf)
    if kind == K.WALL_SEGMENT or kind == K.WALL_TRIANGLE:
        npts = 2 if kind == K.WALL_SEGMENT else 3
        for p in range(npts):
            for a in range(3):
                x = geo[row, 3 * p + a] if a < dim or kind == K.WALL_TRIANGLE else 0.0
                lo[a] = min(lo[a], x)
                hi[a] = max(hi[a], x)
        return lo, hi, True
    if kind == K.WALL_CYLINDER:
        half = geo[row, 7]
        if not math.isfinite(half):
            return lo, hi, False
        for a in range(3):
            ext = abs(geo[row, 3 + a]) * half + geo[row, 6]
            lo[a] = geo[row, a] - ext
            hi[a] = geo[row, a] + ext
        return lo, hi, True
    if kind == K.WALL_ANNULUS:
        for a in range(3):
            lo[a] = geo[row, a] - geo[row, 7]
            hi[a] = geo[row, a] + geo[row, 7]
        return lo, hi, True
    if kind == K.WALL_CONE:
        s0, s1, r0, slope = geo[row, 8], geo[row, 9], geo[row, 6], geo[row, 7]
        rmax = max(abs(r0 + slope * s0), abs(r0 + slope * s1))
        for a in range(3):
            e0 = geo[row, a] + s0 * geo[row, 3 + a]
            e1 = geo[row, a] + s1 * geo[row, 3 + a]
            lo[a] = min(e0, e1) - rmax
            hi[a] = max(e0, e1) + rmax
        return lo, hi, True
    return lo, hi, False  # a plane


@njit(cache=True)
def _grid(P, f, iv, reach):
    """(origin (3,), cell size (3,), cells per axis (3,), periodic (3,)) of the wall grid: over
    the particles present (the periodic interval along a periodic axis), cells at least
    2 reach wide, at most 4 N + 64 in all."""
    pos = P.pos
    dim = pos.shape[1]
    lo = np.zeros(3)
    h = np.ones(3)
    nc = np.ones(3, np.int64)
    per = np.zeros(3, np.bool_)
    n = 0
    for i in range(pos.shape[0]):
        if not P.fix[i] & K.FIX_REMOVED:
            n += 1
    for a in range(dim):
        per[a] = iv[K.I_PER + a] != 0
        if per[a]:
            length = f[K.F_PHI + a] - f[K.F_PLO + a]
            lo[a] = f[K.F_PLO + a]
            nc[a] = max(1, int(length / (2.0 * reach)))
            h[a] = length / nc[a]
            continue
        a_lo = np.inf
        a_hi = -np.inf
        for i in range(pos.shape[0]):
            if P.fix[i] & K.FIX_REMOVED:
                continue
            a_lo = min(a_lo, pos[i, a])
            a_hi = max(a_hi, pos[i, a])
        if a_lo > a_hi:
            a_lo = a_hi = 0.0
        lo[a] = a_lo
        h[a] = 2.0 * reach
        nc[a] = int((a_hi - a_lo) / h[a]) + 1
    while nc[0] * nc[1] * nc[2] > 4 * n + 64:  # coarsen (a spread-out or falling bed)
        for a in range(dim):
            if nc[a] > 1:
                nc[a] = (nc[a] + 1) // 2
                h[a] = h[a] * 2.0 if not per[a] else (f[K.F_PHI + a] - f[K.F_PLO + a]) / nc[a]
    return lo, h, nc, per


@njit(cache=True)
def _cell_range(lo_w, hi_w, a, lo, h, nc, per):
    """First and last cell index along axis a that the interval [lo_w, hi_w] overlaps (along a
    periodic axis: unwrapped indices, possibly beyond [0, nc); all cells if it spans the
    period); (1, 0) when it misses the grid."""
    k0 = int(math.floor((lo_w - lo[a]) / h[a]))
    k1 = int(math.floor((hi_w - lo[a]) / h[a]))
    if per[a]:  # one cell more each side: the copies' cells are found by division too
        k0 -= 1
        k1 += 1
        if k1 - k0 + 1 >= nc[a]:
            return 0, nc[a] - 1
        return k0, k1
    if k1 < 0 or k0 >= nc[a]:
        return 1, 0
    return max(k0, 0), min(k1, nc[a] - 1)


@njit(cache=True)
def find_wall_pairs_binned(P, W, f, iv, out_i, out_w):
    """Candidate ball-wall pairs sorted by (i, wall) through the wall grid; the count (it may
    exceed out_i's length: the caller then grows the buffer)."""
    pos = P.pos
    dim = pos.shape[1]
    nw = W.kind.shape[0]
    reach = f[K.F_RMAX] + f[K.F_RANGE] + f[K.F_SKIN]
    lo, h, nc, per = _grid(P, f, iv, reach)
    ncell = nc[0] * nc[1] * nc[2]
    # walls tested by every particle (unbounded, or too big to enter), in row order
    always = np.empty(nw, np.int64)
    n_always = 0
    # (cell, wall) entries: count, then fill in row order (so each cell's list is sorted)
    count = np.zeros(ncell + 1, np.int64)
    ranges = np.zeros((nw, 6), np.int64)
    entered = np.zeros(nw, np.bool_)
    for w in range(nw):
        if W.act[w] == 0:
            continue
        blo, bhi, bounded = wall_box(W.kind[w], W.geo, w, dim)
        cells = 1
        hit = True
        for a in range(3):
            if a >= dim:
                ranges[w, 2 * a] = 0
                ranges[w, 2 * a + 1] = 0
                continue
            if bounded:
                k0, k1 = _cell_range(blo[a] - reach, bhi[a] + reach, a, lo, h, nc, per)
                if k1 < k0:
                    hit = False
                ranges[w, 2 * a] = k0
                ranges[w, 2 * a + 1] = k1
                cells *= max(k1 - k0 + 1, 1)
        if not hit:
            continue  # out of every particle's reach
        if not bounded or cells > MAX_CELLS_PER_WALL:
            always[n_always] = w
            n_always += 1
            continue
        entered[w] = True
        for kz in range(ranges[w, 4], ranges[w, 5] + 1):
            for ky in range(ranges[w, 2], ranges[w, 3] + 1):
                for kx in range(ranges[w, 0], ranges[w, 1] + 1):
                    count[_flat(kx, ky, kz, nc) + 1] += 1
    for c in range(ncell):
        count[c + 1] += count[c]
    walls = np.empty(max(count[ncell], 1), np.int64)
    fill = count[:ncell].copy()
    for w in range(nw):
        if not entered[w]:
            continue
        for kz in range(ranges[w, 4], ranges[w, 5] + 1):
            for ky in range(ranges[w, 2], ranges[w, 3] + 1):
                for kx in range(ranges[w, 0], ranges[w, 1] + 1):
                    c = _flat(kx, ky, kz, nc)
                    walls[fill[c]] = w
                    fill[c] += 1
    cap = out_i.shape[0]
    n = 0
    for i in range(pos.shape[0]):
        if P.fix[i] & K.FIX_REMOVED:
            continue
        c = _particle_cell(pos, i, dim, lo, h, nc)
        # merge the cell's walls and the always-tested ones, both in row order
        a = count[c]
        a_end = count[c + 1]
        b = 0
        while a < a_end or b < n_always:  # a wall is in one list, at most once
            if b >= n_always or (a < a_end and walls[a] < always[b]):
                w = walls[a]
                a += 1
            else:
                w = always[b]
                b += 1
            pz = pos[i, 2] if dim == 3 else 0.0
            qx, qy, qz = image_point(W.kind[w], W.geo, w, pos[i, 0], pos[i, 1], pz, f, iv)
            _nx, _ny, _nz, dist = wall_normal(W.kind[w], W.geo, w, qx, qy, qz)
            if dist < P.rad[i] + f[K.F_RANGE] + f[K.F_SKIN]:
                if n < cap:
                    out_i[n] = i
                    out_w[n] = w
                n += 1
    return n


@njit(cache=True)
def _flat(kx, ky, kz, nc):
    """The flat index of (possibly unwrapped) cell (kx, ky, kz): wrapped into the grid (a
    periodic axis' copies; along other axes the indices are in range already)."""
    return (kx % nc[0]) + nc[0] * ((ky % nc[1]) + nc[1] * (kz % nc[2]))


@njit(cache=True)
def _particle_cell(pos, i, dim, lo, h, nc):
    c = 0
    stride = 1
    for a in range(3):
        k = 0
        if a < dim:
            k = min(max(int((pos[i, a] - lo[a]) / h[a]), 0), nc[a] - 1)
        c += stride * k
        stride *= nc[a]
    return c
