"""Verlet neighbour lists with a linked-cell search, and history carry-over on rebuild.

Candidate pairs are those closer than R_i + R_j + range + skin; the lists are rebuilt only
when a particle has moved more than skin/2 (or a particle plus a wall more than the skin)
since the last rebuild, so between rebuilds no contact can be missed. Lists are kept sorted by
(i, j) (ball-wall: (i, wall)), so carrying each contact's state (history, activity, times)
over to the new list is one O(pairs) merge. Periodic images are handled by storing, per pair,
the shift to add to particle j's position; positions are wrapped into the box at rebuilds only,
so shifts stay valid between rebuilds. No allocation happens here: buffers too small make the
rebuild stop with a STATUS_GROW_* code and the Python side enlarges them and retries.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from granflow.engine.geometry import closest_on_segment
from granflow.engine.layout import (
    F_PX_HI,
    F_PX_LO,
    F_PY_HI,
    F_PY_LO,
    F_RANGE,
    F_RMAX,
    F_SKIN,
    FIX_REMOVED,
    I_LOST,
    I_NEEDED,
    I_NPAIRS,
    I_NREBUILDS,
    I_NWPAIRS,
    I_PER_X,
    I_PER_Y,
    I_REBUILD,
    I_STATUS,
    STATUS_BOX_TOO_SMALL,
    STATUS_GROW_CELLS,
    STATUS_GROW_PAIRS,
    STATUS_GROW_WPAIRS,
)


@njit
def wrap_positions(pos, sim_f, sim_i):
    """Bring positions back into the periodic box (only called at rebuilds)."""
    n = pos.shape[0]
    if sim_i[I_PER_X]:
        lo = sim_f[F_PX_LO]
        length = sim_f[F_PX_HI] - lo
        for i in range(n):
            pos[i, 0] = lo + (pos[i, 0] - lo) % length
    if sim_i[I_PER_Y]:
        lo = sim_f[F_PY_LO]
        length = sim_f[F_PY_HI] - lo
        for i in range(n):
            pos[i, 1] = lo + (pos[i, 1] - lo) % length


@njit
def _grid_axis(coord, periodic, lo_p, hi_p, cutoff):
    """Origin, cell size and cell count along one axis."""
    if periodic:
        length = hi_p - lo_p
        nc = int(math.floor(length / cutoff))
        return lo_p, length / max(nc, 1), nc
    lo = np.inf
    hi = -np.inf
    for i in range(coord.shape[0]):
        c = coord[i]
        if c < lo:
            lo = c
        if c > hi:
            hi = c
    size = cutoff
    nc = int(math.floor((hi - lo) / size)) + 1
    return lo, size, nc


@njit
def build_cells(pos, fix, cutoff, cell_head, cell_next, sim_f, sim_i):
    """Fill the linked cells; returns (x0, hx, nx, y0, hy, ny) or nx = -1 on failure."""
    n = pos.shape[0]
    per_x = sim_i[I_PER_X] != 0
    per_y = sim_i[I_PER_Y] != 0
    x0, hx, nx = _grid_axis(pos[:, 0], per_x, sim_f[F_PX_LO], sim_f[F_PX_HI], cutoff)
    y0, hy, ny = _grid_axis(pos[:, 1], per_y, sim_f[F_PY_LO], sim_f[F_PY_HI], cutoff)
    if (per_x and nx < 3) or (per_y and ny < 3):
        sim_i[I_STATUS] = STATUS_BOX_TOO_SMALL
        return x0, hx, -1, y0, hy, ny
    # open domains spread out (particles falling away): coarsen instead of exploding
    while not per_x and not per_y and nx * ny > 4 * n + 64:
        hx *= 2.0
        hy *= 2.0
        nx = (nx + 1) // 2
        ny = (ny + 1) // 2
    if nx * ny > cell_head.shape[0]:
        sim_i[I_STATUS] = STATUS_GROW_CELLS
        sim_i[I_NEEDED] = nx * ny
        return x0, hx, -1, y0, hy, ny
    cell_head[: nx * ny] = -1
    for i in range(n):
        if fix[i] & FIX_REMOVED:
            continue
        cx = min(int((pos[i, 0] - x0) / hx), nx - 1)
        cy = min(int((pos[i, 1] - y0) / hy), ny - 1)
        c = cx + nx * cy
        cell_next[i] = cell_head[c]
        cell_head[c] = i
    return x0, hx, nx, y0, hy, ny


@njit
def find_pairs(pos, rad, fix, cell_head, cell_next, sim_f, sim_i, out_i, out_j, out_sh):
    """Candidate ball-ball pairs sorted by (i, j); returns the count (or -1 if out of room)."""
    n = pos.shape[0]
    skin = sim_f[F_SKIN]
    extra = sim_f[F_RANGE] + skin
    cutoff = 2.0 * sim_f[F_RMAX] + extra
    x0, hx, nx, y0, hy, ny = build_cells(pos, fix, cutoff, cell_head, cell_next, sim_f, sim_i)
    if nx < 0:
        return -1
    per_x = sim_i[I_PER_X] != 0
    per_y = sim_i[I_PER_Y] != 0
    lx = sim_f[F_PX_HI] - sim_f[F_PX_LO]
    ly = sim_f[F_PY_HI] - sim_f[F_PY_LO]
    cap = out_i.shape[0]
    count = 0
    for i in range(n):
        start = count
        if fix[i] & FIX_REMOVED:
            continue
        cx = min(int((pos[i, 0] - x0) / hx), nx - 1)
        cy = min(int((pos[i, 1] - y0) / hy), ny - 1)
        for dy in range(-1, 2):
            ccy = cy + dy
            sy = 0.0
            if ccy < 0 or ccy >= ny:
                if not per_y:
                    continue
                sy = ly if ccy >= ny else -ly
                ccy = ccy % ny
            for dx in range(-1, 2):
                ccx = cx + dx
                sx = 0.0
                if ccx < 0 or ccx >= nx:
                    if not per_x:
                        continue
                    sx = lx if ccx >= nx else -lx
                    ccx = ccx % nx
                j = cell_head[ccx + nx * ccy]
                while j >= 0:
                    if j > i:
                        ddx = pos[i, 0] - pos[j, 0] - sx
                        ddy = pos[i, 1] - pos[j, 1] - sy
                        lim = rad[i] + rad[j] + extra
                        if ddx * ddx + ddy * ddy < lim * lim:
                            if count < cap:
                                # insertion sort by j inside particle i's block
                                k = count
                                while k > start and out_j[k - 1] > j:
                                    out_i[k] = out_i[k - 1]
                                    out_j[k] = out_j[k - 1]
                                    out_sh[k, 0] = out_sh[k - 1, 0]
                                    out_sh[k, 1] = out_sh[k - 1, 1]
                                    k -= 1
                                out_i[k] = i
                                out_j[k] = j
                                out_sh[k, 0] = sx
                                out_sh[k, 1] = sy
                            count += 1
                    j = cell_next[j]
    if count > cap:
        sim_i[I_STATUS] = STATUS_GROW_PAIRS
        sim_i[I_NEEDED] = count
        return -1
    return count


@njit
def find_wall_pairs(pos, rad, fix, wa, wb, wact, sim_f, sim_i, out_i, out_w):
    """Candidate ball-wall pairs sorted by (i, wall); returns the count or -1."""
    extra = sim_f[F_RANGE] + sim_f[F_SKIN]
    cap = out_i.shape[0]
    count = 0
    for i in range(pos.shape[0]):
        if fix[i] & FIX_REMOVED:
            continue
        for w in range(wa.shape[0]):
            if wact[w] == 0:
                continue
            cx, cy = closest_on_segment(pos[i, 0], pos[i, 1], wa[w, 0], wa[w, 1], wb[w, 0], wb[w, 1])
            ddx = pos[i, 0] - cx
            ddy = pos[i, 1] - cy
            lim = rad[i] + extra
            if ddx * ddx + ddy * ddy < lim * lim:
                if count < cap:
                    out_i[count] = i
                    out_w[count] = w
                count += 1
    if count > cap:
        sim_i[I_STATUS] = STATUS_GROW_WPAIRS
        sim_i[I_NEEDED] = count
        return -1
    return count


@njit
def merge_state(n_old, old_i, old_j, n_new, new_i, new_j, act, hist, t0, tf, cf, nrm,
                s_act, s_hist, s_t0, s_tf, s_cf, s_nrm, hist_init):
    """Carry per-contact state from the old sorted list into the new one (in scratch arrays).

    Returns the number of active old contacts that found no place in the new list."""
    a = 0
    lost = 0
    for b in range(n_new):
        bi = new_i[b]
        bj = new_j[b]
        while a < n_old and (old_i[a] < bi or (old_i[a] == bi and old_j[a] < bj)):
            if act[a]:
                lost += 1
            a += 1
        if a < n_old and old_i[a] == bi and old_j[a] == bj:
            s_act[b] = act[a]
            s_hist[b, :] = hist[a, :]
            s_t0[b] = t0[a]
            s_tf[b] = tf[a]
            s_cf[b, :] = cf[a, :]
            s_nrm[b, :] = nrm[a, :]
            a += 1
        else:
            s_act[b] = 0
            s_hist[b, :] = hist_init
            s_t0[b] = 0.0
            s_tf[b] = 0.0
            s_cf[b, :] = 0.0
            s_nrm[b, :] = 0.0
    while a < n_old:
        if act[a]:
            lost += 1
        a += 1
    return lost


@njit
def _copy_back(n, s_i, s_j, s_act, s_hist, s_t0, s_tf, s_cf, s_nrm,
               p_i, p_j, act, hist, t0, tf, cf, nrm):
    for k in range(n):
        p_i[k] = s_i[k]
        p_j[k] = s_j[k]
        act[k] = s_act[k]
        hist[k, :] = s_hist[k, :]
        t0[k] = s_t0[k]
        tf[k] = s_tf[k]
        cf[k, :] = s_cf[k, :]
        nrm[k, :] = s_nrm[k, :]


@njit(cache=True)  # engine-only dependencies: see kernel_cache.sanitise_engine_cache
def rebuild(pos, rad, fix, pos_ref, wa, wb, wact, wdisp,
            p_i, p_j, p_sh, p_act, p_hist, p_t0, p_tf, p_cf, p_nrm,
            s_i, s_j, s_sh, s_act, s_hist, s_t0, s_tf, s_cf, s_nrm,
            q_i, q_w, q_act, q_hist, q_t0, q_tf, q_cf, q_nrm,
            r_i, r_w, r_act, r_hist, r_t0, r_tf, r_cf, r_nrm,
            cell_head, cell_next, hist_init, sim_f, sim_i):
    """Rebuild both neighbour lists; False if a buffer was too small (see sim_i[I_STATUS])."""
    wrap_positions(pos, sim_f, sim_i)
    n_new = find_pairs(pos, rad, fix, cell_head, cell_next, sim_f, sim_i, s_i, s_j, s_sh)
    if n_new < 0:
        return False
    nw_new = find_wall_pairs(pos, rad, fix, wa, wb, wact, sim_f, sim_i, r_i, r_w)
    if nw_new < 0:
        return False
    # contacts of particles that just fell into the sink end here (no deletion event)
    for k in range(sim_i[I_NPAIRS]):
        if (fix[p_i[k]] | fix[p_j[k]]) & FIX_REMOVED:
            p_act[k] = 0
    for k in range(sim_i[I_NWPAIRS]):
        if fix[q_i[k]] & FIX_REMOVED:
            q_act[k] = 0
    lost = merge_state(sim_i[I_NPAIRS], p_i, p_j, n_new, s_i, s_j, p_act, p_hist, p_t0, p_tf,
                       p_cf, p_nrm, s_act, s_hist, s_t0, s_tf, s_cf, s_nrm, hist_init)
    lost += merge_state(sim_i[I_NWPAIRS], q_i, q_w, nw_new, r_i, r_w, q_act, q_hist, q_t0, q_tf,
                        q_cf, q_nrm, r_act, r_hist, r_t0, r_tf, r_cf, r_nrm, hist_init)
    _copy_back(n_new, s_i, s_j, s_act, s_hist, s_t0, s_tf, s_cf, s_nrm,
               p_i, p_j, p_act, p_hist, p_t0, p_tf, p_cf, p_nrm)
    for k in range(n_new):
        p_sh[k, 0] = s_sh[k, 0]
        p_sh[k, 1] = s_sh[k, 1]
    _copy_back(nw_new, r_i, r_w, r_act, r_hist, r_t0, r_tf, r_cf, r_nrm,
               q_i, q_w, q_act, q_hist, q_t0, q_tf, q_cf, q_nrm)
    sim_i[I_NPAIRS] = n_new
    sim_i[I_NWPAIRS] = nw_new
    sim_i[I_LOST] += lost
    sim_i[I_NREBUILDS] += 1
    sim_i[I_REBUILD] = 0
    pos_ref[:, :] = pos
    wdisp[:] = 0.0
    return True


@njit(cache=True)
def build_csr(n, p_i, p_j, n_pairs, q_i, n_wpairs, istart, jstart, jlist, wstart):
    """Per-particle index of the sorted contact lists, for the parallel force gather:
    pairs istart[i]..istart[i+1] have i first; jlist[jstart[i]..jstart[i+1]] lists (in pair
    order) the pairs with i second; wall pairs wstart[i]..wstart[i+1] belong to i."""
    istart[:] = 0
    jstart[:] = 0
    wstart[:] = 0
    for k in range(n_pairs):
        istart[p_i[k] + 1] += 1
        jstart[p_j[k] + 1] += 1
    for k in range(n_wpairs):
        wstart[q_i[k] + 1] += 1
    for i in range(n):
        istart[i + 1] += istart[i]
        jstart[i + 1] += jstart[i]
        wstart[i + 1] += wstart[i]
    fill = jstart[:n].copy()
    for k in range(n_pairs):
        j = p_j[k]
        jlist[fill[j]] = k
        fill[j] += 1
