"""The slot engine's cycle: one time step of DEM for 2D disks or 3D spheres, in numba.

This is a real module (lint, editors and coverage see it). ``granflow.engine.fuse`` makes one
copy per plugin combination in which only the *selection block* below differs: it imports the
chosen sub-model kernels under fixed names and sets the compile-time flags; numba then
compiles one specialised kernel per combination, with the slot calls inlined. The defaults
here (Hooke + linear history in 3D) make the module importable on its own.

The step follows PFC (and LAMMPS' velocity Verlet in its leapfrog form): at t_n, forces from
the positions x(n) and the half-step velocities v(n-1/2); then v(n+1/2) = v(n-1/2) + a dt and
x(n+1) = x(n) + v(n+1/2) dt (likewise spins), walls at their velocity at t_n + dt/2.

Contacts are evaluated in the contact frame (granflow.abi): the engine writes the geometry
``g``, calls the slots in the fixed order normal -> damping -> (F_n,crit) -> tangential ->
rolling -> twisting, and assembles forces and torques. One function, ``_evaluate``, serves
ball-ball and ball-wall contacts (the same lifecycle for both).

Layout (bit-identical for any thread count): pass 1 goes through the pair list particle by
particle; particle i's share of its pairs (i, j) is summed in registers and added after them,
j's share goes into frc/trq directly (one thread) or into row idx.jrow[k] of ``pairs.pf`` (j's
rows in pair order; rows of pairs that do not touch are zero), which pass 2 sweeps per
particle before adding i's own sum; pass 2 adds the
wall contacts and integrates. Partial sums are combined in chunk order. Conventions and energy
bookkeeping: docs/physics.md.
"""
import math

import numpy as np
from numba import njit

from granflow import abi
from granflow.engine import constants as K
from granflow.engine import loop as L
from granflow.engine.events import record_slot
from granflow.engine.frame import kinematics as _kinematics
from granflow.engine.frame import slot_torque as _slot_torque
from granflow.engine.frame import tangent_basis as _tangent_basis
from granflow.engine.layout import FB_CONTACTS, FB_FX, FB_FY, FB_FZ
from granflow.engine.loop import (
    N_S,
    NCHUNK,
    S_CONTACTS,
    S_DMAX2,
    S_NORMAL,
    S_SLIP,
    S_SLOTDAMP,
    S_STRAIN,
    S_WCONTACTS,
)
from granflow.engine.mesh_merge import MAX_BLOCK, N_SCRATCH
from granflow.engine.mesh_merge import block_end as _block_end
from granflow.engine.mesh_merge import merge_triangle_contacts as _merge_triangle_contacts
from granflow.engine.rows import fill_2d, fill_row, set_row
from granflow.engine.stack import stack_array
from granflow.engine.walls import image_point as _image_point
from granflow.engine.walls import translate as _translate
from granflow.engine.walls import wall_normal as _wall_normal

# isort: off
# >>> selection: granflow.engine.fuse rewrites the lines between these markers
from granflow.engine.slot_none import kernel as damping_kernel
from granflow.engine.slot_none import kernel as rolling_kernel
from granflow.engine.slot_none import kernel as twisting_kernel
from granflow.engine.slot_none import particle_damping as pdamp_0
from granflow.engine.slot_none import particle_damping as pdamp_1
from granflow.engine.slot_none import driver as driver_0
from granflow.engine.slot_none import driver as driver_1
from granflow.engine.slot_none import driver as driver_2
from granflow.engine.slot_none import driver as driver_3
from granflow_plugins.normal.hooke import kernel as normal_kernel
from granflow_plugins.tangential.linear_history import kernel as tangential_kernel

normal_kernel = njit(inline="always")(normal_kernel.py_func)
damping_kernel = njit(inline="always")(damping_kernel.py_func)
tangential_kernel = njit(inline="always")(tangential_kernel.py_func)
rolling_kernel = njit(inline="always")(rolling_kernel.py_func)
twisting_kernel = njit(inline="always")(twisting_kernel.py_func)

DIM = 3                     # 2: disks in the x-y plane; 3: spheres
NR = 3                      # rotational components: 1 in 2D (about z), 3 in 3D
ENERGY = True               # energy bookkeeping every step
RANGED = False              # a slot acts beyond touch (SubModel.interaction_range, e.g. Luding)
ROLLING = False             # a rolling slot is present
TWISTING = False            # a twisting slot is present (3D)
NEED_A = False              # the engine computes a = sqrt(R_eff delta) for the slots
NORMAL_SETS_FNCRIT = False  # the normal slot writes O_FN_CRIT itself
FNCRIT_TOTAL = True         # F_n,crit = |F_n + F_n,damp| (LAMMPS); False: max(F_n, 0) (PFC)
FNCRIT_POSITIVE = False     # with FNCRIT_TOTAL: max(F_n + F_n,damp, 0) instead of |...|
LEVER_CONTACT_POINT = False  # torque lever R - delta/2 (LAMMPS); False: R (PFC)
SINK = False                # particles below F_SINK (last axis) are removed
WALL_EVENTS = False         # walls are removed at their t_remove
EVENTS = False              # contact creations and deletions are recorded (Scalars.ev; serial)
FORCES = False              # each contact's total force on i is stored (Pairs.cf[:, CF_F:])
N_PDAMP = 0                 # particle-damping schemes (pdamp_0, pdamp_1)
N_DRIVERS = 0               # wall-driver kinds (driver_0 .. driver_3)
FEEDBACK_0 = False          # driver place k reads its walls' forces (e.g. a servo)
FEEDBACK_1 = False
FEEDBACK_2 = False
FEEDBACK_3 = False
ANY_FEEDBACK = False
C_N0, C_N1, C_D0, C_D1, C_T0, C_T1, C_R0, C_R1, C_W0, C_W1 = 0, 1, 1, 1, 1, 4, 4, 4, 4, 4
H_N0, H_N1, H_D0, H_D1, H_T0, H_T1, H_R0, H_R1, H_W0, H_W1 = 0, 0, 0, 0, 0, 2, 2, 2, 2, 2
PARALLEL = True
# <<< selection
# isort: on

# The per-contact code runs without numba's reference counting: it allocates nothing, and
# each array view bound to a variable would otherwise cost an atomic increment and decrement
# (about a dozen per contact once the slot kernels are inlined: 4x the pair pass's cost).
# Functions only the cycle calls get no Python or C entry point: numba would otherwise generate
# and optimise a wrapper that unboxes every bundle (about a fifth of a cold compile).
INNER = {"no_cpython_wrapper": True, "no_cfunc_wrapper": True}
HOT = {"cache": True, "error_model": "numpy", "_nrt": False, **INNER}
N_G = abi.N_G  # the ABI arrays' lengths, as compile-time constants for stack_array
N_O = abi.N_O
# one thread: pass 1 adds each pair's force to both particles at once (no pf rows, no gather).
# The pairs are sorted by (i, j) with i < j, so each particle receives its contributions with
# the association the gather uses (pairs where it is second in order, then its own sum).
DIRECT = not PARALLEL
# pairs.pf columns (parallel cycle only; see pair_force_width): force on i (0:DIM),
# n x F_t (PF_Q:PF_Q+NR), with a rolling or twisting slot the slot torque on i (PF_M:PF_M+NR),
# with the contact-point lever half the overlap (PF_HD)
PF_Q = DIM
PF_M = DIM + NR
PF_HD = DIM + NR * (2 if ROLLING or TWISTING else 1)
NPF = PF_HD + (1 if LEVER_CONTACT_POINT else 0)


@njit(inline="always", **HOT)
def _contact_slots(table, mi, mj, last, hist, k, g, views, out):
    """One contact's slots: its material pair's coefficients into cb (when the pair differs
    from ``last``, the one loaded), its history row into hb, the slots, the history back.
    ``views`` are the chunk's stack rows (_stack_views). Returns the pair now loaded."""
    cb, hb, cn, cd, ct, cr, cw, hn, hd, ht, hr, hw = views
    pair = mi * table.shape[1] + mj
    if pair != last:
        for col in range(C_W1):
            cb[col] = table[mi, mj, col]
    for col in range(H_W1):
        hb[col] = hist[k, col]
    _evaluate(g, cn, cd, ct, cr, cw, hn, hd, ht, hr, hw, out)
    for col in range(H_W1):
        hist[k, col] = hb[col]
    return pair


@njit(inline="always", **HOT)
def _contact_ends(act, hist, cf, k, hist_init):
    """Candidate k is not touching: an active contact ends, its history back to the initial
    row and its stored energy terms cleared (ball-ball and ball-wall alike)."""
    if act[k]:
        act[k] = 0
        set_row(hist, k, hist_init)
        fill_row(cf, k, 0.0)


@njit(inline="always", **HOT)
def _contact_starts(act, t0, k, t):
    """Candidate k is touching: whether the contact is new (then marked active, born at t)."""
    fresh = act[k] == 0
    if fresh:
        act[k] = 1
        t0[k] = t
    return fresh


@njit(inline="always", **HOT)
def _v3(a, i):
    """Row i of an (N, DIM) array as a 3-tuple (z = 0 in 2D)."""
    return (a[i, 0], a[i, 1], a[i, 2] if DIM == 3 else 0.0)


@njit(inline="always", **HOT)
def _w3(w, i):
    """Spin i as a 3-tuple (2D: (0, 0, w_z))."""
    if NR == 1:
        return (0.0, 0.0, w[i, 0])
    return (w[i, 0], w[i, 1], w[i, 2])


@njit(inline="always", **HOT)
def _end_event(ev, iv, kind, i, j, t, cf, k, tf_col, t0, vi, wi, vj, wj, delta):
    """Record the end of contact k (its last normal and force-positive time from cf)."""
    record_slot(ev, iv, 1, kind, i, j, t, (cf[k, K.CF_N], cf[k, K.CF_N + 1], cf[k, K.CF_N + 2]),
                vi, wi, vj, wj, cf[k, tf_col], t0[k], delta)


@njit(inline="always", **HOT)
def _contact_force(table, mi, mj, last, hist, k, g, views, out, delta, r_eff, m_eff, fresh, mu,
                   nx, ny, nz, ax, ay, az, bx, by, bz):
    """One contact's slots given its overlap (m), effective radius (m) and mass (kg), whether
    it is new, its friction and its frame (n, t1 = a, t2 = b): (the material pair now loaded,
    the force on i (N), n x F_t (N)), all scalars."""
    g[abi.G_DELTA] = delta
    g[abi.G_R_EFF] = r_eff
    g[abi.G_M_EFF] = m_eff
    g[abi.G_FRESH] = 1.0 if fresh else 0.0
    g[abi.G_MU] = mu
    last = _contact_slots(table, mi, mj, last, hist, k, g, views, out)
    fnt = out[abi.O_FN] + out[abi.O_FN_DAMP]
    ft1 = out[abi.O_FT1]
    ft2 = out[abi.O_FT2]
    return (last, fnt * nx + ft1 * ax + ft2 * bx, fnt * ny + ft1 * ay + ft2 * by,
            fnt * nz + ft1 * az + ft2 * bz, ft1 * bx - ft2 * ax, ft1 * by - ft2 * ay,
            ft1 * bz - ft2 * az)


@njit(inline="always", **HOT)
def _stack_views():
    """g, out and the coefficient and history rows (whole and per slot) on the stack of the
    chunk function (engine/stack.py: with the slots inlined they live in registers)."""
    g = stack_array(N_G)
    out = stack_array(N_O)
    cb = stack_array(C_W1)
    hb = stack_array(H_W1)
    for k in range(N_G):
        g[k] = 0.0
    return g, out, (cb, hb, cb[C_N0:C_N1], cb[C_D0:C_D1], cb[C_T0:C_T1], cb[C_R0:C_R1],
                    cb[C_W0:C_W1], hb[H_N0:H_N1], hb[H_D0:H_D1], hb[H_T0:H_T1],
                    hb[H_R0:H_R1], hb[H_W0:H_W1])


@njit(inline="always", **HOT)
def _evaluate(g, cn, cd, ct, cr, cw, hn, hd, ht, hr, hw, out):
    """The slots in the engine's order, for one contact: g geometry, c* each slot's packed
    coefficients and h* its history columns (views into the chunk's stack rows, made once per
    chunk), out the accumulators. Inlined into the chunk functions, so that g, out and the
    rows stay in registers (engine/stack.py)."""
    for k in range(abi.N_O):
        out[k] = 0.0
    if NEED_A:
        g[abi.G_A] = math.sqrt(g[abi.G_R_EFF] * max(g[abi.G_DELTA], 0.0))
    normal_kernel(g, cn, hn, out)
    damping_kernel(g, cd, hd, out)
    if not NORMAL_SETS_FNCRIT:
        if FNCRIT_TOTAL and FNCRIT_POSITIVE:
            out[abi.O_FN_CRIT] = max(out[abi.O_FN] + out[abi.O_FN_DAMP], 0.0)
        elif FNCRIT_TOTAL:
            out[abi.O_FN_CRIT] = abs(out[abi.O_FN] + out[abi.O_FN_DAMP])
        else:
            out[abi.O_FN_CRIT] = max(out[abi.O_FN], 0.0)
    tangential_kernel(g, ct, ht, out)
    if ROLLING:
        rolling_kernel(g, cr, hr, out)
    if TWISTING:
        twisting_kernel(g, cw, hw, out)


@njit(inline="always", **HOT)
def _pair_chunk(c, nch, P, pairs, idx, tab, f, iv, ev, dt, chunk):
    """Pass 1 on chunk c: the candidates (i, j) of each particle i of the chunk (its rows
    istart[i]:istart[i+1] of the pair list; chunks hold whole particles and about equal pair
    counts, fixed by the pair list alone). i's share of the forces is summed
    in registers and added to frc/trq after its pairs (one thread) or left there for pass 2;
    j's share goes to frc/trq directly (one thread) or into j's row jrow[k] of pairs.pf."""
    pos = P.pos
    vel = P.vel
    omg = P.omg
    rad = P.rad
    mass = P.mass
    mat = P.mat
    fix = P.fix
    p_j = pairs.j
    p_sh = pairs.sh
    p_act = pairs.act
    p_hist = pairs.hist
    p_t0 = pairs.t0
    p_t1 = pairs.t1
    p_cf = pairs.cf
    p_pf = pairs.pf
    jrow = idx.jrow
    frc = P.frc
    trq = P.trq
    coef = tab.coef
    mu = tab.mu
    rng = tab.rng
    hist_init = tab.hist_init
    istart = idx.istart
    t = f[K.F_T]
    g, out, views = _stack_views()
    last = -1  # material pair whose coefficients are in the coefficient row
    g[abi.G_DT] = dt
    g[abi.G_DIM] = DIM
    s_strain = 0.0
    s_slip = 0.0
    s_normal = 0.0
    s_damp = 0.0
    n_act = 0
    npart = pos.shape[0]
    npairs = iv[K.I_NPAIRS]
    lo = 0 if c == 0 else _first_particle(istart, npart, c * npairs // nch)
    hi = npart if c == nch - 1 else _first_particle(istart, npart, (c + 1) * npairs // nch)
    for i in range(lo, hi):
        afx, afy, afz = 0.0, 0.0, 0.0
        atx, aty, atz = 0.0, 0.0, 0.0
        for k in range(istart[i], istart[i + 1]):
            j = p_j[k]
            dx = pos[i, 0] - pos[j, 0] - p_sh[k, 0]
            dy = pos[i, 1] - pos[j, 1] - p_sh[k, 1]
            dz = pos[i, 2] - pos[j, 2] - p_sh[k, 2] if DIM == 3 else 0.0
            d2 = dx * dx + dy * dy + dz * dz
            mi = mat[i]
            mj = mat[j]
            rsum = rad[i] + rad[j]
            lim = rsum + rng[mi, mj] if RANGED else rsum
            if d2 >= lim * lim or d2 == 0.0 or (SINK and (fix[i] | fix[j]) & K.FIX_REMOVED):
                if not DIRECT and p_act[k]:  # its force row back to zero (rows of pairs that
                    r = jrow[k]              # do not touch are zero: pass 2 reads every row)
                    for col in range(NPF):  # a constant width: plain stores, no memset call
                        p_pf[r, col] = 0.0
                if EVENTS and p_act[k]:
                    _end_event(ev, iv, 0, i, j, t, p_cf, k, K.CF_TF_PAIR, p_t0, _v3(vel, i),
                               _w3(omg, i), _v3(vel, j), _w3(omg, j), rsum - math.sqrt(d2))
                _contact_ends(p_act, p_hist, p_cf, k, hist_init)
                continue
            dist = math.sqrt(d2)
            inv = 1.0 / dist  # one division (the normal is on every contact's critical path)
            nx = dx * inv
            ny = dy * inv
            nz = dz * inv
            fresh = _contact_starts(p_act, p_t0, k, t)
            n_act += 1
            ax, ay, az, bx, by, bz = _tangent_basis(DIM, nx, ny, nz, p_t1, k, fresh)
            delta = rsum - dist
            if EVENTS and fresh:
                p_cf[k, K.CF_TF_PAIR] = t
                record_slot(ev, iv, 0, 0, i, j, t, (nx, ny, nz), _v3(vel, i), _w3(omg, i),
                            _v3(vel, j), _w3(omg, j), t, t, delta)
            li = rad[i] - 0.5 * delta if LEVER_CONTACT_POINT else rad[i]
            lj = rad[j] - 0.5 * delta if LEVER_CONTACT_POINT else rad[j]
            vx = vel[i, 0] - vel[j, 0]
            vy = vel[i, 1] - vel[j, 1]
            vz = vel[i, 2] - vel[j, 2] if DIM == 3 else 0.0
            if NR == 1:
                wi = omg[i, 0]
                wj = omg[j, 0]
                _kinematics(g, nx, ny, nz, ax, ay, az, bx, by, bz, vx, vy, vz,
                            0.0, 0.0, li * wi + lj * wj, 0.0, 0.0, wi - wj)
            else:
                _kinematics(g, nx, ny, nz, ax, ay, az, bx, by, bz, vx, vy, vz,
                            li * omg[i, 0] + lj * omg[j, 0], li * omg[i, 1] + lj * omg[j, 1],
                            li * omg[i, 2] + lj * omg[j, 2], omg[i, 0] - omg[j, 0],
                            omg[i, 1] - omg[j, 1], omg[i, 2] - omg[j, 2])
            last, fx, fy, fz, qx, qy, qz = _contact_force(
                coef, mi, mj, last, p_hist, k, g, views, out, delta, rad[i] * rad[j] / rsum,
                mass[i] * mass[j] / (mass[i] + mass[j]), fresh, mu[mi, mj],
                nx, ny, nz, ax, ay, az, bx, by, bz)
            mx, my, mz = 0.0, 0.0, 0.0
            if ROLLING or TWISTING:
                mx, my, mz = _slot_torque(out, nx, ny, nz, ax, ay, az, bx, by, bz)
            # i's share: summed here (registers), added once after i's pairs; j's share: into
            # frc/trq directly (one thread) or into j's row for pass 2
            afx += fx
            afy += fy
            afz += fz
            if NR == 1:
                atz -= li * qz
                if ROLLING or TWISTING:
                    atz += mz
            else:
                atx -= li * qx
                aty -= li * qy
                atz -= li * qz
                if ROLLING or TWISTING:
                    atx += mx
                    aty += my
                    atz += mz
            if DIRECT:
                _add_j_force(frc, trq, j, lj, fx, fy, fz, qx, qy, qz, mx, my, mz)
            else:  # j's share into its row among j's pairs (pass 2 sweeps j's rows in order)
                r = jrow[k]
                p_pf[r, 0] = fx
                p_pf[r, 1] = fy
                if DIM == 3:
                    p_pf[r, 2] = fz
                if NR == 1:
                    p_pf[r, PF_Q] = qz
                    if ROLLING or TWISTING:
                        p_pf[r, PF_M] = mz
                else:
                    p_pf[r, PF_Q] = qx
                    p_pf[r, PF_Q + 1] = qy
                    p_pf[r, PF_Q + 2] = qz
                    if ROLLING or TWISTING:
                        p_pf[r, PF_M] = mx
                        p_pf[r, PF_M + 1] = my
                        p_pf[r, PF_M + 2] = mz
                if LEVER_CONTACT_POINT:
                    p_pf[r, PF_HD] = 0.5 * delta
            if ENERGY:  # the energy pass alone reads these sums (no work without it)
                s_strain += out[abi.O_U]
                s_slip += out[abi.O_W_SLIP]
                s_normal += out[abi.O_W_NORMAL]
                s_damp += out[abi.O_W_DAMP]
            if ENERGY or EVENTS:
                _store_energy_terms(p_cf, k, out, nx, ny, nz, ax, ay, az, bx, by, bz, li, lj)
            if EVENTS and out[abi.O_FN] + out[abi.O_FN_DAMP] > 0.0:
                p_cf[k, K.CF_TF_PAIR] = t
            if FORCES:
                p_cf[k, K.CF_F] = fx
                p_cf[k, K.CF_F + 1] = fy
                p_cf[k, K.CF_F + 2] = fz
        # i's own sum: after the contributions where i is second (earlier pairs: one thread,
        # or pass 2's gather), the same association for any thread count
        if DIRECT:
            frc[i, 0] += afx
            frc[i, 1] += afy
            if DIM == 3:
                frc[i, 2] += afz
            if NR == 1:
                trq[i, 0] += atz
            else:
                trq[i, 0] += atx
                trq[i, 1] += aty
                trq[i, 2] += atz
        else:
            frc[i, 0] = afx
            frc[i, 1] = afy
            if DIM == 3:
                frc[i, 2] = afz
            if NR == 1:
                trq[i, 0] = atz
            else:
                trq[i, 0] = atx
                trq[i, 1] = aty
                trq[i, 2] = atz
    chunk[c, S_STRAIN] = s_strain
    chunk[c, S_CONTACTS] = n_act
    chunk[c, S_SLIP] = s_slip
    chunk[c, S_NORMAL] = s_normal
    chunk[c, S_SLOTDAMP] = s_damp


@njit(inline="always", **HOT)
def _first_particle(istart, npart, k):
    """The first particle whose pairs start at or after pair k (istart is non-decreasing):
    pass 1's chunks are cut at particle boundaries near equal pair counts."""
    a = 0
    b = npart
    while a < b:
        m = (a + b) // 2
        if istart[m] < k:
            a = m + 1
        else:
            b = m
    return a


@njit(**HOT)
def _add_j_force(frc, trq, j, lj, fx, fy, fz, qx, qy, qz, mx, my, mz):
    """One thread: pair (i, j)'s share on j: -f, the torque -l_j n x F_t and minus the slot
    torque m, in the operation order of pass 2's gather (bit-identical sums)."""
    frc[j, 0] -= fx
    frc[j, 1] -= fy
    if DIM == 3:
        frc[j, 2] -= fz
    if NR == 1:
        trq[j, 0] -= lj * qz
        if ROLLING or TWISTING:
            trq[j, 0] -= mz
    else:
        trq[j, 0] -= lj * qx
        trq[j, 1] -= lj * qy
        trq[j, 2] -= lj * qz
        if ROLLING or TWISTING:
            trq[j, 0] -= mx
            trq[j, 1] -= my
            trq[j, 2] -= mz


@njit(**HOT)
def _body_forces(P, f):
    """One thread, before pass 1: each particle's force is its weight, its torque zero."""
    for i in range(P.pos.shape[0]):
        P.frc[i, 0] = P.mass[i] * f[K.F_GX]
        P.frc[i, 1] = P.mass[i] * f[K.F_GY]
        if DIM == 3:
            P.frc[i, 2] = P.mass[i] * f[K.F_GZ]
        for a in range(NR):
            P.trq[i, a] = 0.0


@njit(**HOT)
def _store_energy_terms(cf, k, out, nx, ny, nz, ax, ay, az, bx, by, bz, li, lj):
    """What the energy pass needs of contact k (row k of cf): the normal, the slots'
    damping force on i (N) and the lever arms (m)."""
    fd = out[abi.O_FN_DAMP]
    f1 = out[abi.O_FT_DAMP1]
    f2 = out[abi.O_FT_DAMP2]
    cf[k, K.CF_N] = nx
    cf[k, K.CF_N + 1] = ny
    cf[k, K.CF_N + 2] = nz
    cf[k, K.CF_FD] = fd * nx + f1 * ax + f2 * bx
    cf[k, K.CF_FD + 1] = fd * ny + f1 * ay + f2 * by
    cf[k, K.CF_FD + 2] = fd * nz + f1 * az + f2 * bz
    cf[k, K.CF_LI] = li
    cf[k, K.CF_LJ] = lj


@njit(**HOT)
def pair_chunks(c0, c1, nch, P, pairs, idx, tab, f, iv, ev, dt, chunk):
    """Pass 1 on chunks c0 <= c < c1 of nch (one thread: all of them, after setting each
    particle's force to its weight)."""
    if DIRECT:
        _body_forces(P, f)
    for c in range(c0, c1):
        _pair_chunk(c, nch, P, pairs, idx, tab, f, iv, ev, dt, chunk)


@njit(inline="always", **HOT)
def _wall_chunk(c, nch, P, W, wpairs, tab, f, iv, ev, dt, chunk):
    """The wall pass on chunk c of the ball-wall candidates: each one's force on its particle
    into wpairs.wf and its torque (lever arm included) into wpairs.wt."""
    pos = P.pos
    vel = P.vel
    omg = P.omg
    rad = P.rad
    mass = P.mass
    mat = P.mat
    fix = P.fix
    wkind = W.kind
    wgeo = W.geo
    wvel = W.vel
    wmat = W.mat
    wact = W.act
    q_i = wpairs.i
    q_w = wpairs.w
    q_act = wpairs.act
    q_hist = wpairs.hist
    q_t0 = wpairs.t0
    q_t1 = wpairs.t1
    q_cf = wpairs.cf
    q_wf = wpairs.wf
    q_wt = wpairs.wt
    wcoef = tab.wcoef
    wmu = tab.wmu
    wrng = tab.wrng
    hist_init = tab.hist_init
    npairs = iv[K.I_NWPAIRS]
    t = f[K.F_T]
    g, out, views = _stack_views()
    last = -1
    g[abi.G_DT] = dt
    g[abi.G_DIM] = DIM
    s_strain = 0.0
    s_slip = 0.0
    s_normal = 0.0
    s_damp = 0.0
    n_act = 0
    # chunks hold whole particles: in 3D a particle's triangle contacts are merged before they
    # are evaluated (engine/mesh_merge.py; 2D polylines are not merged)
    drop = stack_array(MAX_BLOCK)
    slots = stack_array(N_SCRATCH)
    k0 = 0 if c == 0 else _next_particle(q_i, npairs, c * npairs // nch)
    k1 = npairs if c == nch - 1 else _next_particle(q_i, npairs, (c + 1) * npairs // nch)
    b0 = k0
    ndrop = 0
    for k in range(k0, k1):
        for a in range(3):
            q_wf[k, a] = 0.0
            q_wt[k, a] = 0.0
        i = q_i[k]
        w = q_w[k]
        if DIM == 3 and (k == k0 or i != q_i[k - 1]):  # particle i's first wall candidate
            b0 = k
            ndrop = 0
            if k + 1 < npairs and q_i[k + 1] == i:  # several: compare its triangle contacts
                ndrop = _merge_triangle_contacts(b0, _block_end(q_i, npairs, k), i, P, W,
                                                 wpairs, wrng, f, iv, drop, slots)
        if SINK and fix[i] & K.FIX_REMOVED:  # fell into the sink: its wall contacts end
            if EVENTS and q_act[k]:
                _end_event(ev, iv, 1, i, w, t, q_cf, k, K.CF_TF_WALL, q_t0, _v3(vel, i),
                           _w3(omg, i), (wvel[w, 0], wvel[w, 1], wvel[w, 2]),
                           (0.0, 0.0, 0.0), math.nan)
            _contact_ends(q_act, q_hist, q_cf, k, hist_init)
            continue
        mi = mat[i]
        mw = wmat[w]
        ri = rad[i]
        pz = pos[i, 2] if DIM == 3 else 0.0
        if wkind[w] == K.WALL_PLANE:  # the common floor, inline (no call)
            nx, ny, nz = wgeo[w, 3], wgeo[w, 4], wgeo[w, 5]
            dist = ((pos[i, 0] - wgeo[w, 0]) * nx + (pos[i, 1] - wgeo[w, 1]) * ny
                    + (pz - wgeo[w, 2]) * nz)
        else:
            # periodic domain: the wall's nearest copy (a plane has none)
            qx, qy, qz = _image_point(wkind[w], wgeo, w, pos[i, 0], pos[i, 1], pz, f, iv)
            nx, ny, nz, dist = _wall_normal(wkind[w], wgeo, w, qx, qy, qz)
        dropped = DIM == 3 and ndrop > 0 and k - b0 < MAX_BLOCK and drop[k - b0] != 0.0
        if wact[w] == 0 or dist >= (ri + wrng[mi, mw] if RANGED else ri) or dropped:
            if EVENTS and q_act[k]:
                _end_event(ev, iv, 1, i, w, t, q_cf, k, K.CF_TF_WALL, q_t0, _v3(vel, i),
                           _w3(omg, i), (wvel[w, 0], wvel[w, 1], wvel[w, 2]),
                           (0.0, 0.0, 0.0), ri - dist)
            _contact_ends(q_act, q_hist, q_cf, k, hist_init)
            continue
        fresh = _contact_starts(q_act, q_t0, k, t)
        n_act += 1
        ax, ay, az, bx, by, bz = _tangent_basis(DIM, nx, ny, nz, q_t1, k, fresh)
        delta = ri - dist
        if EVENTS and fresh:
            q_cf[k, K.CF_TF_WALL] = t
            record_slot(ev, iv, 0, 1, i, w, t, (nx, ny, nz), _v3(vel, i), _w3(omg, i),
                        (wvel[w, 0], wvel[w, 1], wvel[w, 2]), (0.0, 0.0, 0.0), t, t, delta)
        li = ri - 0.5 * delta if LEVER_CONTACT_POINT else ri
        vx = vel[i, 0] - wvel[w, 0]
        vy = vel[i, 1] - wvel[w, 1]
        vz = vel[i, 2] - wvel[w, 2] if DIM == 3 else 0.0
        if NR == 1:
            wi = omg[i, 0]
            _kinematics(g, nx, ny, nz, ax, ay, az, bx, by, bz, vx, vy, vz,
                        0.0, 0.0, li * wi, 0.0, 0.0, wi)
        else:
            _kinematics(g, nx, ny, nz, ax, ay, az, bx, by, bz, vx, vy, vz,
                        li * omg[i, 0], li * omg[i, 1], li * omg[i, 2],
                        omg[i, 0], omg[i, 1], omg[i, 2])
        last, wfx, wfy, wfz, qx, qy, qz = _contact_force(
            wcoef, mi, mw, last, q_hist, k, g, views, out, delta, ri, mass[i], fresh,
            wmu[mi, mw], nx, ny, nz, ax, ay, az, bx, by, bz)
        q_wf[k, 0] = wfx
        q_wf[k, 1] = wfy
        if DIM == 3:
            q_wf[k, 2] = wfz
        mx, my, mz = 0.0, 0.0, 0.0
        if ROLLING or TWISTING:
            mx, my, mz = _slot_torque(out, nx, ny, nz, ax, ay, az, bx, by, bz)
        if NR == 1:
            q_wt[k, 0] = -li * qz + mz
        else:
            q_wt[k, 0] = -li * qx + mx
            q_wt[k, 1] = -li * qy + my
            q_wt[k, 2] = -li * qz + mz
        if ENERGY:
            s_strain += out[abi.O_U]
            s_slip += out[abi.O_W_SLIP]
            s_normal += out[abi.O_W_NORMAL]
            s_damp += out[abi.O_W_DAMP]
        if ENERGY or EVENTS:
            _store_energy_terms(q_cf, k, out, nx, ny, nz, ax, ay, az, bx, by, bz, li, 0.0)
        if EVENTS and out[abi.O_FN] + out[abi.O_FN_DAMP] > 0.0:
            q_cf[k, K.CF_TF_WALL] = t
        if ENERGY:
            q_cf[k, K.CF_FTOT] = wfx
            q_cf[k, K.CF_FTOT + 1] = wfy
            q_cf[k, K.CF_FTOT + 2] = wfz
    chunk[c, S_STRAIN] += s_strain
    chunk[c, S_SLIP] += s_slip
    chunk[c, S_NORMAL] += s_normal
    chunk[c, S_SLOTDAMP] += s_damp
    chunk[c, S_WCONTACTS] = n_act


@njit(inline="always", **HOT)
def _next_particle(q_i, npairs, k):
    """The first wall candidate at or after k that is its particle's first (the wall pass's
    chunks are cut there, at about equal candidate counts, fixed by the list alone)."""
    return _block_end(q_i, npairs, k - 1) if 0 < k < npairs else k


@njit(**HOT)
def wall_chunks(c0, c1, nch, P, W, wpairs, tab, f, iv, ev, dt, chunk):
    """The wall pass on chunks c0 <= c < c1 of nch."""
    for c in range(c0, c1):
        _wall_chunk(c, nch, P, W, wpairs, tab, f, iv, ev, dt, chunk)


@njit(**HOT)
def particle_damping(fv, v, pdc):
    fd = 0.0
    if N_PDAMP > 0:
        fd += pdamp_0(fv, v, pdc[0])
    if N_PDAMP > 1:
        fd += pdamp_1(fv, v, pdc[1])
    return fd


@njit(inline="always", **HOT)
def _particle_chunk(c, nch, P, W, pairs, wpairs, idx, tab, pdc, f, iv, dt, chunk):
    """Pass 2 on chunk c of the particles: gather the pair and wall forces, integrate."""
    pos = P.pos
    vel = P.vel
    omg = P.omg
    frc = P.frc
    trq = P.trq
    rad = P.rad
    mass = P.mass
    inertia = P.inertia
    fix = P.fix
    pos_ref = P.pos_ref
    vel_old = P.vel_old
    omg_old = P.omg_old
    fdamp = P.fdamp
    q_wf = wpairs.wf
    q_wt = wpairs.wt
    pf = pairs.pf
    jstart = idx.jstart
    wstart = idx.wstart
    npart = pos.shape[0]
    fix_v = (K.FIX_VX, K.FIX_VY, K.FIX_VZ)
    dmax2 = 0.0
    for i in range(c * npart // nch, (c + 1) * npart // nch):
        if SINK and fix[i] & K.FIX_REMOVED:
            fill_row(frc, i, 0.0)
            fill_row(trq, i, 0.0)
            continue
        if DIRECT:  # pass 1 added the weight and the pair forces
            fx = frc[i, 0]
            fy = frc[i, 1]
            fz = frc[i, 2] if DIM == 3 else 0.0
            tx = trq[i, 0] if NR == 3 else 0.0
            ty = trq[i, 1] if NR == 3 else 0.0
            tz = trq[i, 2] if NR == 3 else trq[i, 0]
            ri = rad[i]
        else:
            fx = mass[i] * f[K.F_GX]
            fy = mass[i] * f[K.F_GY]
            fz = mass[i] * f[K.F_GZ] if DIM == 3 else 0.0
            tx = 0.0
            ty = 0.0
            tz = 0.0
            ri = rad[i]
            # contacts where i is the second particle come first, in pair order
            # (rows jstart[i]..jstart[i+1] of pf, one sweep; rows of pairs not touching are
            # zero, and x - 0 is x: the sums are those of the one-thread cycle, bit for bit)
            for s in range(jstart[i], jstart[i + 1]):
                lev = ri - pf[s, PF_HD] if LEVER_CONTACT_POINT else ri
                fx -= pf[s, 0]
                fy -= pf[s, 1]
                if DIM == 3:
                    fz -= pf[s, 2]
                if NR == 1:
                    tz -= lev * pf[s, PF_Q]
                    if ROLLING or TWISTING:
                        tz -= pf[s, PF_M]
                else:
                    tx -= lev * pf[s, PF_Q]
                    ty -= lev * pf[s, PF_Q + 1]
                    tz -= lev * pf[s, PF_Q + 2]
                    if ROLLING or TWISTING:
                        tx -= pf[s, PF_M]
                        ty -= pf[s, PF_M + 1]
                        tz -= pf[s, PF_M + 2]
            # then i's own sum over the pairs where it is first (pass 1 left it in frc, trq)
            fx += frc[i, 0]
            fy += frc[i, 1]
            if DIM == 3:
                fz += frc[i, 2]
            if NR == 1:
                tz += trq[i, 0]
            else:
                tx += trq[i, 0]
                ty += trq[i, 1]
                tz += trq[i, 2]
        # -- ball-wall contacts of particle i (evaluated by the wall pass)
        for k in range(wstart[i], wstart[i + 1]):
            fx += q_wf[k, 0]
            fy += q_wf[k, 1]
            if DIM == 3:
                fz += q_wf[k, 2]
            if NR == 1:
                tz += q_wt[k, 0]
            else:
                tx += q_wt[k, 0]
                ty += q_wt[k, 1]
                tz += q_wt[k, 2]
        frc[i, 0] = fx
        frc[i, 1] = fy
        if DIM == 3:
            frc[i, 2] = fz
        if NR == 1:
            trq[i, 0] = tz
        else:
            trq[i, 0] = tx
            trq[i, 1] = ty
            trq[i, 2] = tz
        # -- law of motion (leapfrog) with particle damping and velocity constraints
        fxi = fix[i]
        if ENERGY:
            for a in range(DIM):
                vel_old[i, a] = vel[i, a]
            for a in range(NR):
                omg_old[i, a] = omg[i, a]
        dt_m = dt / mass[i]  # two divisions per particle, not one per component
        dt_i = dt / inertia[i]
        for a in range(DIM):
            fd = 0.0
            if not (fxi & fix_v[a]):
                fd = particle_damping(frc[i, a], vel[i, a], pdc)
                vel[i, a] += (frc[i, a] + fd) * dt_m
            if ENERGY:
                fdamp[i, a] = fd
        for a in range(NR):
            md = 0.0
            if not (fxi & K.FIX_SPIN):
                md = particle_damping(trq[i, a], omg[i, a], pdc)
                omg[i, a] += (trq[i, a] + md) * dt_i
            if ENERGY:
                fdamp[i, DIM + a] = md
        e2 = 0.0
        for a in range(DIM):
            pos[i, a] += vel[i, a] * dt
            e = pos[i, a] - pos_ref[i, a]
            e2 += e * e
        if SINK and pos[i, DIM - 1] < f[K.F_SINK]:
            fix[i] = K.FIX_ALL  # removed: frozen where it is, out of the lists
            fill_row(vel, i, 0.0)
            fill_row(omg, i, 0.0)
            e2 = math.inf
        dmax2 = max(dmax2, e2)
    chunk[c, S_DMAX2] = dmax2


@njit(**HOT)
def particle_chunks(c0, c1, nch, P, W, pairs, wpairs, idx, tab, pdc, f, iv, dt, chunk):
    """Pass 2 on chunks c0 <= c < c1 of nch."""
    for c in range(c0, c1):
        _particle_chunk(c, nch, P, W, pairs, wpairs, idx, tab, pdc, f, iv, dt, chunk)


@njit(cache=True, error_model="numpy", **INNER)
def _as3(v):
    """A driver's velocity as a 3-vector: (vx, vy) moves in the x-y plane."""
    return v[0], v[1], 0.0 if len(v) == 2 else v[-1]


@njit(cache=True, error_model="numpy", **INNER)
def driver_velocity(kind, c, fb, t):
    """Driver place ``kind``'s velocity (m/s) at time t (s) for its packed parameters c (a
    feedback driver also gets its feedback row fb). The FEEDBACK_k flags are compile-time
    constants: only the call with the driver's own signature is compiled."""
    if N_DRIVERS > 0 and kind == 0:
        return _as3(driver_0(t, c, fb)) if FEEDBACK_0 else _as3(driver_0(t, c))
    if N_DRIVERS > 1 and kind == 1:
        return _as3(driver_1(t, c, fb)) if FEEDBACK_1 else _as3(driver_1(t, c))
    if N_DRIVERS > 2 and kind == 2:
        return _as3(driver_2(t, c, fb)) if FEEDBACK_2 else _as3(driver_2(t, c))
    if N_DRIVERS > 3 and kind == 3:
        return _as3(driver_3(t, c, fb)) if FEEDBACK_3 else _as3(driver_3(t, c))
    return 0.0, 0.0, 0.0


@njit(cache=True, error_model="numpy", **INNER)
def _feedback(W, wpairs, tab, iv):
    """Each driver row's feedback: the total force of the particles on its walls (N) and the
    number of contacts on them; the area and length columns are set once, at the build."""
    fb = tab.drvfb
    for r in range(fb.shape[0]):
        fb[r, FB_FX] = 0.0
        fb[r, FB_FY] = 0.0
        fb[r, FB_FZ] = 0.0
        fb[r, FB_CONTACTS] = 0.0
    for k in range(iv[K.I_NWPAIRS]):
        if wpairs.act[k] and W.drv[wpairs.w[k]] >= 0:
            fb[W.drow[wpairs.w[k]], FB_CONTACTS] += 1.0
    for w in range(W.kind.shape[0]):
        if W.drv[w] >= 0:
            fb[W.drow[w], FB_FX] += W.frc[w, 0]
            fb[W.drow[w], FB_FY] += W.frc[w, 1]
            fb[W.drow[w], FB_FZ] += W.frc[w, 2]


@njit(cache=True, error_model="numpy", **INNER)
def move_walls(W, wpairs, tab, iv, t, dt):
    """Sum the particles' forces on each wall (pair order: deterministic), then move the walls
    with their velocity at t + dt/2 (constant part plus driver); returns the largest wall
    displacement since the last rebuild (m)."""
    nw = W.kind.shape[0]
    fill_2d(W.frc, 0.0)
    for k in range(iv[K.I_NWPAIRS]):
        if wpairs.act[k]:
            w = wpairs.w[k]
            for a in range(3):
                W.frc[w, a] -= wpairs.wf[k, a]
    if ANY_FEEDBACK:
        _feedback(W, wpairs, tab, iv)
    t_half = t + 0.5 * dt
    wmax = 0.0
    for w in range(nw):
        vx, vy, vz = W.base[w, 0], W.base[w, 1], W.base[w, 2]
        if N_DRIVERS > 0 and W.drv[w] >= 0:
            r = W.drow[w]
            ux, uy, uz = driver_velocity(W.drv[w], tab.drvc[r], tab.drvfb[r], t_half)
            vx += ux
            vy += uy
            vz += uz if DIM == 3 else 0.0
        for a in range(3):
            W.vel_old[w, a] = W.vel[w, a]
        W.vel[w, 0] = vx
        W.vel[w, 1] = vy
        W.vel[w, 2] = vz
        moved = vx * vx + vy * vy + vz * vz
        if moved > 0.0:
            _translate(W.kind[w], W.geo[w], vx * dt, vy * dt, vz * dt)
            W.disp[w] += math.sqrt(moved) * dt
        wmax = max(wmax, W.disp[w])
    return wmax


def callees(P, W, pairs, spairs, wpairs, swpairs, idx, tab, pdc, S):
    """(L.FP_* slot, function, the arguments loop.run_chunk passes) for this cycle's functions,
    which the step loop calls through their addresses; keep in step with its call sites
    (fnptr.check compares them on a cold compile)."""
    f, iv, ev = S.f, S.i, S.ev
    dt = f[K.F_DT]
    chunk = np.zeros((NCHUNK, N_S))
    c = np.int64(0)
    return (
        (L.FP_PAIR_CHUNKS, pair_chunks, (c, c, c, P, pairs, idx, tab, f, iv, ev, dt, chunk)),
        (L.FP_WALL_CHUNKS, wall_chunks, (c, c, c, P, W, wpairs, tab, f, iv, ev, dt, chunk)),
        (L.FP_PARTICLE_CHUNKS, particle_chunks,
         (c, c, c, P, W, pairs, wpairs, idx, tab, pdc, f, iv, dt, chunk)),
        (L.FP_MOVE_WALLS, move_walls, (W, wpairs, tab, iv, f[K.F_T], dt)),
    )


def flags():
    """What loop.run_chunk must know of this cycle (Tables.link[L.F_*])."""
    return {L.F_ENERGY: ENERGY, L.F_WALL_EVENTS: WALL_EVENTS, L.F_EVENTS: EVENTS,
            L.F_DIRECT: DIRECT}
