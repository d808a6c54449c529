"""Verlet lists for the slot engine: linked cells in 2D or 3D, history carried over on rebuild.

Candidates are pairs closer than R_i + R_j + range + skin (ball-wall: R_i + range + skin). The
lists are rebuilt when a particle has moved more than skin/2 (or a particle plus a wall more
than the skin) since the last rebuild. Lists are sorted by (i, j) / (i, wall), so the
contacts' state moves to the new list in one merge; periodic images store the shift of j.
No allocation: a buffer too small stops the rebuild with a STATUS_GROW_* code, Python enlarges
it and the chunk is retried. D = pos.shape[1] (2 or 3); in 2D the z axis has one cell.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from granflow.engine.constants import (
    F_PHI,
    F_PLO,
    F_RANGE,
    F_RMAX,
    F_SKIN,
    FIX_REMOVED,
    I_LOST,
    I_NEEDED,
    I_NPAIRS,
    I_NREBUILDS,
    I_NWPAIRS,
    I_PER,
    I_REBUILD,
    I_STATUS,
    STATUS_BOX_TOO_SMALL,
    STATUS_GROW_CELLS,
    STATUS_GROW_PAIRS,
    STATUS_GROW_WPAIRS,
)
from granflow.engine.rows import copy_row, fill_1d, fill_2d, fill_row, set_row
from granflow.engine.wall_bins import find_wall_pairs_binned


@njit
def wrap_positions(pos, f, iv):
    """Bring positions back into the periodic box (only at rebuilds, so shifts stay valid)."""
    for a in range(pos.shape[1]):
        if iv[I_PER + a]:
            lo = f[F_PLO + a]
            length = f[F_PHI + a] - lo
            for i in range(pos.shape[0]):
                pos[i, a] = lo + (pos[i, a] - lo) % length


@njit
def _axis(pos, fix, a, periodic, lo_p, hi_p, cutoff):
    """(origin, cell size, cell count) along axis a."""
    if a >= pos.shape[1]:
        return 0.0, 1.0, 1
    if periodic:
        length = hi_p - lo_p
        nc = int(math.floor(length / cutoff))
        return lo_p, length / max(nc, 1), nc
    lo = np.inf
    hi = -np.inf
    for i in range(pos.shape[0]):
        if fix[i] & FIX_REMOVED:
            continue
        c = pos[i, a]
        lo = min(lo, c)
        hi = max(hi, c)
    if lo > hi:
        return 0.0, cutoff, 1
    return lo, cutoff, int(math.floor((hi - lo) / cutoff)) + 1


@njit
def _cell(x, lo, h, nc):
    return min(max(int((x - lo) / h), 0), nc - 1)


@njit
def _neighbour_cell(k, nc, periodic, length):
    """Cell index k along one axis of nc cells: (the cell, the periodic shift (m) of the
    particles seen through it, outside: True when there is no such cell)."""
    if 0 <= k < nc:
        return k, 0.0, False
    if not periodic:
        return k, 0.0, True
    return k % nc, length if k >= nc else -length, False


@njit
def find_pairs(P, idx, f, iv, out_i, out_j, out_sh):
    """Candidate ball-ball pairs sorted by (i, j); the count, or -1 (see iv[I_STATUS])."""
    pos = P.pos
    rad = P.rad
    fix = P.fix
    n = pos.shape[0]
    dim = pos.shape[1]
    extra = f[F_RANGE] + f[F_SKIN]
    cutoff = 2.0 * f[F_RMAX] + extra
    per = np.zeros(3, np.bool_)
    lo = np.zeros(3)
    h = np.ones(3)
    nc = np.ones(3, np.int64)
    length = np.zeros(3)
    for a in range(3):
        per[a] = a < dim and iv[I_PER + a] != 0
        lo[a], h[a], nc[a] = _axis(pos, fix, a, per[a], f[F_PLO + a], f[F_PHI + a], cutoff)
        length[a] = f[F_PHI + a] - f[F_PLO + a]
        if per[a] and nc[a] < 3:
            iv[I_STATUS] = STATUS_BOX_TOO_SMALL
            return -1
    # open domains spread out (particles falling away): coarsen instead of exploding
    while not (per[0] or per[1] or per[2]) and nc[0] * nc[1] * nc[2] > 4 * n + 64:
        for a in range(dim):
            h[a] *= 2.0
            nc[a] = (nc[a] + 1) // 2
    ncell = nc[0] * nc[1] * nc[2]
    head = idx.cell_head
    nxt = idx.cell_next
    if ncell > head.shape[0]:
        iv[I_STATUS] = STATUS_GROW_CELLS
        iv[I_NEEDED] = ncell
        return -1
    fill_1d(head, ncell, -1)
    for i in range(n):
        if fix[i] & FIX_REMOVED:
            continue
        c = _cell(pos[i, 0], lo[0], h[0], nc[0]) + nc[0] * _cell(pos[i, 1], lo[1], h[1], nc[1])
        if dim == 3:
            c += nc[0] * nc[1] * _cell(pos[i, 2], lo[2], h[2], nc[2])
        nxt[i] = head[c]
        head[c] = i
    cap = out_i.shape[0]
    count = 0
    zr = 1 if dim == 3 else 0
    sh = np.zeros(3)
    for i in range(n):
        if fix[i] & FIX_REMOVED:
            continue
        start = count
        cx = _cell(pos[i, 0], lo[0], h[0], nc[0])
        cy = _cell(pos[i, 1], lo[1], h[1], nc[1])
        cz = _cell(pos[i, 2], lo[2], h[2], nc[2]) if dim == 3 else 0
        for oz in range(-zr, zr + 1):
            kz, sh[2], off = _neighbour_cell(cz + oz, nc[2], per[2], length[2])
            if off:
                continue
            for oy in range(-1, 2):
                ky, sh[1], off = _neighbour_cell(cy + oy, nc[1], per[1], length[1])
                if off:
                    continue
                for ox in range(-1, 2):
                    kx, sh[0], off = _neighbour_cell(cx + ox, nc[0], per[0], length[0])
                    if off:
                        continue
                    j = head[kx + nc[0] * (ky + nc[1] * kz)]
                    while j >= 0:
                        if j > i:
                            d2 = 0.0
                            for a in range(dim):
                                d = pos[i, a] - pos[j, a] - sh[a]
                                d2 += d * d
                            lim = rad[i] + rad[j] + extra
                            if d2 < lim * lim:
                                if count < cap:
                                    k = count  # insertion sort by j inside i's block
                                    while k > start and out_j[k - 1] > j:
                                        out_i[k] = out_i[k - 1]
                                        out_j[k] = out_j[k - 1]
                                        for a in range(dim):
                                            out_sh[k, a] = out_sh[k - 1, a]
                                        k -= 1
                                    out_i[k] = i
                                    out_j[k] = j
                                    for a in range(dim):
                                        out_sh[k, a] = sh[a]
                                count += 1
                        j = nxt[j]
    if count > cap:
        iv[I_STATUS] = STATUS_GROW_PAIRS
        iv[I_NEEDED] = count
        return -1
    return count


@njit
def find_wall_pairs(P, W, f, iv, out_i, out_w):
    """Candidate ball-wall pairs sorted by (i, wall); the count or -1. In a periodic domain a
    particle is a candidate of a wall's nearest copy (walls.image_point); the walls a
    particle tests come from a grid of wall bins (engine/wall_bins.py)."""
    count = find_wall_pairs_binned(P, W, f, iv, out_i, out_w)
    if count > out_i.shape[0]:
        iv[I_STATUS] = STATUS_GROW_WPAIRS
        iv[I_NEEDED] = count
        return -1
    return count


@njit
def _merge(n_old, old, old_j, n_new, new_i, new_j, scratch, hist_init):
    """Carry per-contact state from the old sorted list into the new one (into scratch);
    ``old_j`` is the old list's second key (j or wall). Returns the number of active old
    contacts that found no place (must be 0)."""
    a = 0
    lost = 0
    for b in range(n_new):
        bi = new_i[b]
        bj = new_j[b]
        while a < n_old and (old.i[a] < bi or (old.i[a] == bi and old_j[a] < bj)):
            if old.act[a]:
                lost += 1
            a += 1
        if a < n_old and old.i[a] == bi and old_j[a] == bj:
            scratch.act[b] = old.act[a]
            copy_row(scratch.hist, b, old.hist, a)
            scratch.t0[b] = old.t0[a]
            copy_row(scratch.t1, b, old.t1, a)
            copy_row(scratch.cf, b, old.cf, a)
            a += 1
        else:
            scratch.act[b] = 0
            set_row(scratch.hist, b, hist_init)
            scratch.t0[b] = 0.0
            fill_row(scratch.t1, b, 0.0)
            fill_row(scratch.cf, b, 0.0)
    while a < n_old:
        if old.act[a]:
            lost += 1
        a += 1
    return lost


@njit
def _copy_back(n, scratch, dst, scratch_j, dst_j):
    for k in range(n):
        dst.i[k] = scratch.i[k]
        dst_j[k] = scratch_j[k]
        dst.act[k] = scratch.act[k]
        copy_row(dst.hist, k, scratch.hist, k)
        dst.t0[k] = scratch.t0[k]
        copy_row(dst.t1, k, scratch.t1, k)
        copy_row(dst.cf, k, scratch.cf, k)


@njit
def build_csr(n, pairs, n_pairs, wpairs, n_wpairs, idx):
    """Per-particle index: pairs istart[i]..istart[i+1] have i first; jrow[k] is pair k's row
    among the pairs that have its j second (jstart[j] <= jrow[k] < jstart[j + 1], in pair
    order: the parallel cycle writes pair k's force on j into row jrow[k] of pairs.pf, so
    that j's rows are read in one sweep); wall pairs wstart[i]..wstart[i+1]."""
    istart = idx.istart
    jstart = idx.jstart
    wstart = idx.wstart
    fill_1d(istart, n + 1, 0)
    fill_1d(jstart, n + 1, 0)
    fill_1d(wstart, n + 1, 0)
    for k in range(n_pairs):
        istart[pairs.i[k] + 1] += 1
        jstart[pairs.j[k] + 1] += 1
    for k in range(n_wpairs):
        wstart[wpairs.i[k] + 1] += 1
    for i in range(n):
        istart[i + 1] += istart[i]
        jstart[i + 1] += jstart[i]
        wstart[i + 1] += wstart[i]
    fill = np.empty(n, np.int64)
    for i in range(n):
        fill[i] = jstart[i]
    for k in range(n_pairs):
        j = pairs.j[k]
        idx.jrow[k] = fill[j]
        fill[j] += 1


@njit(cache=True)  # engine-only dependencies: see kernel_cache.sanitise_engine_cache
def rebuild(P, W, pairs, spairs, wpairs, swpairs, idx, hist_init, f, iv):
    """Rebuild both lists and the CSR index; False if a buffer was too small."""
    wrap_positions(P.pos, f, iv)
    n_new = find_pairs(P, idx, f, iv, spairs.i, spairs.j, spairs.sh)
    if n_new < 0:
        return False
    nw_new = find_wall_pairs(P, W, f, iv, swpairs.i, swpairs.w)
    if nw_new < 0:
        return False
    fix = P.fix
    for k in range(iv[I_NPAIRS]):  # contacts of removed particles end here
        if (fix[pairs.i[k]] | fix[pairs.j[k]]) & FIX_REMOVED:
            pairs.act[k] = 0
    for k in range(iv[I_NWPAIRS]):
        if fix[wpairs.i[k]] & FIX_REMOVED or W.act[wpairs.w[k]] == 0:
            wpairs.act[k] = 0
    lost = _merge(iv[I_NPAIRS], pairs, pairs.j, n_new, spairs.i, spairs.j, spairs, hist_init)
    lost += _merge(iv[I_NWPAIRS], wpairs, wpairs.w, nw_new, swpairs.i, swpairs.w, swpairs,
                   hist_init)
    _copy_back(n_new, spairs, pairs, spairs.j, pairs.j)
    for k in range(n_new):
        copy_row(pairs.sh, k, spairs.sh, k)
    _copy_back(nw_new, swpairs, wpairs, swpairs.w, wpairs.w)
    iv[I_NPAIRS] = n_new
    iv[I_NWPAIRS] = nw_new
    iv[I_LOST] += lost
    iv[I_NREBUILDS] += 1
    iv[I_REBUILD] = 0
    for i in range(P.pos.shape[0]):
        copy_row(P.pos_ref, i, P.pos, i)
    fill_1d(W.disp, W.disp.shape[0], 0.0)
    build_csr(P.pos.shape[0], pairs, n_new, wpairs, nw_new, idx)
    fill_2d(pairs.pf, 0.0)  # rows move with jrow; a row stays zero while its pair does not touch
    return True
