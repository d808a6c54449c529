"""The slot engine's step loop, compiled once per machine for every plugin combination.

``run_chunk`` advances the state by up to n steps: wall removal, the neighbour rebuild when a
particle or wall has moved far enough, the three passes of the fused cycle (engine/cycle.py:
ball-ball contacts, ball-wall contacts, integration), wall motion and the energy pass. It knows
no plugin: the combination-specific functions (the passes and ``move_walls`` of the fused
module) and the combination-independent ones (rebuild, energy, wall removal) are called through
the addresses in ``Tables.link`` (engine/fnptr.py), which ``fuse.bind`` fills, and the few
flags of the fused cycle it needs are read from there too. So a new combination compiles only
its own passes, and this loop with its Python entry point (which unboxes every bundle, a large
wrapper) comes from numba's cache.
"""
import math

import numpy as np
from numba import njit, prange, types

from granflow.engine import constants as K
from granflow.engine import fnptr
from granflow.engine.rows import fill_2d
from granflow.engine.step import energy_pass, remove_walls
from granflow.engine.verlet import rebuild

# Tables.link: function addresses (FP_*), the fused cycle's flags (F_*, 0 or 1) and the
# number of threads the passes split their chunks over (set before each run_chunk)
FP_PAIR_CHUNKS, FP_WALL_CHUNKS, FP_PARTICLE_CHUNKS, FP_MOVE_WALLS = 0, 1, 2, 3
FP_REBUILD, FP_ENERGY, FP_REMOVE_WALLS = 4, 5, 6
F_ENERGY, F_WALL_EVENTS, F_EVENTS, F_DIRECT = 7, 8, 9, 10
F_THREADS = 11
N_LINK = 16
# work chunks of a pass (cycle.n_chunks) and their partial sums (columns of `chunk`)
NCHUNK = 256
S_STRAIN, S_CONTACTS, S_DMAX2, S_SLIP, S_WCONTACTS, S_NORMAL, S_SLOTDAMP = range(7)
N_S = 7

_pair_chunks = fnptr.caller(FP_PAIR_CHUNKS, types.none)
_wall_chunks = fnptr.caller(FP_WALL_CHUNKS, types.none)
_particle_chunks = fnptr.caller(FP_PARTICLE_CHUNKS, types.none)
_move_walls = fnptr.caller(FP_MOVE_WALLS, types.float64)
_rebuild = fnptr.caller(FP_REBUILD, types.boolean)
_energy_pass = fnptr.caller(FP_ENERGY, types.none)
_remove_walls = fnptr.caller(FP_REMOVE_WALLS, types.none)


INNER = {"no_cpython_wrapper": True, "no_cfunc_wrapper": True}


@njit(cache=True, **INNER)
def n_chunks(n):
    """Work chunks for n items: about 64 items each, at most NCHUNK (set by the item count
    alone, never by the thread count, so results do not depend on it)."""
    return min(NCHUNK, max(1, (n + 63) // 64))


@njit(cache=True, **INNER)
def threaded(nch, link):
    """Whether a pass over nch chunks runs in a parallel region (else a plain call): never for
    a cycle fused for one thread (it adds pair forces to both particles at once: chunk order
    matters), nor on one thread or for one chunk."""
    return not link[F_DIRECT] and link[F_THREADS] > 1 and nch > 1


# The passes on more than one thread. Parallel regions compile slowly (numba's parfor
# lowering), so these are the only ones, compiled once per machine: their bodies call the
# fused cycle's chunk functions through their addresses. A chunk writes only its own rows
# (and its own partial sums, combined in chunk order), so any thread may take any chunk: each
# prange iteration is GRAB chunks, and the caller runs the loop with numba's parallel chunk
# size set to 1 (SlotSimulation.advance), so the threads take the next GRAB chunks as they
# come free (dynamic scheduling). That keeps them busy where the work per chunk differs (a
# dense floor under a granular gas) or another process takes a core for a while. (Setting
# the chunk size inside jitted code would make these functions uncacheable.)
GRAB = 4


@njit(cache=True, parallel=True, **INNER)
def pair_blocks(nch, P, pairs, idx, tab, f, iv, ev, dt, chunk):
    for b in prange((nch + GRAB - 1) // GRAB):
        c0 = b * GRAB
        _pair_chunks(tab.link, c0, min(c0 + GRAB, nch), nch, P, pairs, idx, tab, f, iv, ev, dt,
                     chunk)


@njit(cache=True, parallel=True, **INNER)
def wall_blocks(nch, P, W, wpairs, tab, f, iv, ev, dt, chunk):
    for b in prange((nch + GRAB - 1) // GRAB):
        c0 = b * GRAB
        _wall_chunks(tab.link, c0, min(c0 + GRAB, nch), nch, P, W, wpairs, tab, f, iv, ev, dt,
                     chunk)


@njit(cache=True, parallel=True, **INNER)
def particle_blocks(nch, P, W, pairs, wpairs, idx, tab, pdc, f, iv, dt, chunk):
    for b in prange((nch + GRAB - 1) // GRAB):
        c0 = b * GRAB
        _particle_chunks(tab.link, c0, min(c0 + GRAB, nch), nch, P, W, pairs, wpairs, idx, tab,
                         pdc, f, iv, dt, chunk)


# One phase of a step each (run_chunk calls them in this order; benchmarks time them apart):
# pass 1 (ball-ball contacts), the wall contacts, pass 2 (gather and integrate).
@njit(cache=True, no_cfunc_wrapper=True)
def pair_phase(P, pairs, idx, tab, f, iv, ev, dt, chunk):
    nch = n_chunks(iv[K.I_NPAIRS])
    if threaded(nch, tab.link):
        pair_blocks(nch, P, pairs, idx, tab, f, iv, ev, dt, chunk)
    else:
        _pair_chunks(tab.link, 0, nch, nch, P, pairs, idx, tab, f, iv, ev, dt, chunk)


@njit(cache=True, no_cfunc_wrapper=True)
def wall_phase(P, W, wpairs, tab, f, iv, ev, dt, chunk):
    nch = n_chunks(iv[K.I_NWPAIRS])
    if threaded(nch, tab.link):
        wall_blocks(nch, P, W, wpairs, tab, f, iv, ev, dt, chunk)
    else:
        _wall_chunks(tab.link, 0, nch, nch, P, W, wpairs, tab, f, iv, ev, dt, chunk)


@njit(cache=True, no_cfunc_wrapper=True)
def particle_phase(P, W, pairs, wpairs, idx, tab, pdc, f, iv, dt, chunk):
    nch = n_chunks(P.pos.shape[0])
    if threaded(nch, tab.link):
        particle_blocks(nch, P, W, pairs, wpairs, idx, tab, pdc, f, iv, dt, chunk)
    else:
        _particle_chunks(tab.link, 0, nch, nch, P, W, pairs, wpairs, idx, tab, pdc, f, iv, dt,
                         chunk)


@njit(cache=True, error_model="numpy", no_cfunc_wrapper=True)
def run_chunk(n_steps, P, W, pairs, spairs, wpairs, swpairs, idx, tab, pdc, S):
    """Advance n_steps; stops early (S.i[I_STATUS] != 0) when a buffer needs attention."""
    f = S.f
    iv = S.i
    link = tab.link
    energy = link[F_ENERGY] != 0
    wall_events = link[F_WALL_EVENTS] != 0
    events = link[F_EVENTS] != 0
    dt = f[K.F_DT]
    skin = f[K.F_SKIN]
    chunk = np.zeros((NCHUNK, N_S))
    iv[K.I_STATUS] = K.STATUS_DONE
    for _step in range(n_steps):
        t = f[K.F_T]
        if wall_events:
            if events and iv[K.I_NEVENTS] + iv[K.I_NWPAIRS] > S.ev.shape[0]:
                iv[K.I_STATUS] = K.STATUS_EVENTS_FULL
                return
            _remove_walls(link, P, W, wpairs, tab, t, iv, S.ev, events)
        if iv[K.I_REBUILD]:
            if iv[K.I_RESORT_AT] > 0 and iv[K.I_NREBUILDS] >= iv[K.I_RESORT_AT]:
                iv[K.I_STATUS] = K.STATUS_RESORT
                return
            if not _rebuild(link, P, W, pairs, spairs, wpairs, swpairs, idx, tab.hist_init, f,
                            iv):
                return
        if events and iv[K.I_NEVENTS] + iv[K.I_NPAIRS] + iv[K.I_NWPAIRS] > S.ev.shape[0]:
            # at most one event per candidate and step: let Python drain (or grow) first
            iv[K.I_STATUS] = K.STATUS_EVENTS_FULL
            return
        fill_2d(chunk, 0.0)
        pair_phase(P, pairs, idx, tab, f, iv, S.ev, dt, chunk)
        wall_phase(P, W, wpairs, tab, f, iv, S.ev, dt, chunk)
        particle_phase(P, W, pairs, wpairs, idx, tab, pdc, f, iv, dt, chunk)
        strain = 0.0
        slip = 0.0
        normal = 0.0
        sdamp = 0.0
        n_c = 0.0
        n_w = 0.0
        dmax2 = 0.0
        for c in range(NCHUNK):
            strain += chunk[c, S_STRAIN]
            slip += chunk[c, S_SLIP]
            normal += chunk[c, S_NORMAL]
            sdamp += chunk[c, S_SLOTDAMP]
            n_c += chunk[c, S_CONTACTS]
            n_w += chunk[c, S_WCONTACTS]
            dmax2 = max(dmax2, chunk[c, S_DMAX2])
        f[K.F_STRAIN] = strain
        iv[K.I_NCONTACTS] = int(n_c)
        iv[K.I_NWCONTACTS] = int(n_w)
        wmax = _move_walls(link, W, wpairs, tab, iv, t, dt)
        if energy:
            _energy_pass(link, P, W, pairs, wpairs, S, dt)
            S.en_acc[K.E_SLIP] += slip
            S.en_acc[K.E_NORMAL] += normal
            S.en_acc[K.E_SLOT_DAMP] += sdamp
        f[K.F_T] = t + dt
        iv[K.I_STEP] += 1
        dmax = math.sqrt(dmax2)
        if 2.0 * dmax > skin or dmax + wmax > skin:
            iv[K.I_REBUILD] = 1


def callees(P, W, pairs, spairs, wpairs, swpairs, idx, tab, pdc, S):
    """(FP_* slot, function, the arguments run_chunk passes) for the combination-independent
    functions called through an address (the fused cycle's are in its own ``callees``)."""
    f, iv = S.f, S.i
    link = tab.link
    out = [(FP_REBUILD, rebuild, (P, W, pairs, spairs, wpairs, swpairs, idx, tab.hist_init, f,
                                  iv))]
    if link[F_ENERGY]:
        out.append((FP_ENERGY, energy_pass, (P, W, pairs, wpairs, S, f[K.F_DT])))
    if link[F_WALL_EVENTS]:
        out.append((FP_REMOVE_WALLS, remove_walls,
                    (P, W, wpairs, tab, f[K.F_T], iv, S.ev, bool(link[F_EVENTS]))))
    return out
