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

Parallel layout (bit-identical for any thread count): pass 1 writes each pair's force into
its own row of ``pairs.pf``; pass 2, per particle, gathers them in pair order, adds its wall
contacts and integrates it. Partial sums are combined in chunk order. Conventions and energy
bookkeeping: docs/physics.md.
"""
import math

import numpy as np
from numba import njit, prange

from granflow import abi
from granflow.engine import constants as K
from granflow.engine.frame import assemble as _assemble
from granflow.engine.frame import contact_frame
from granflow.engine.frame import kinematics as _kinematics
from granflow.engine.rows import fill_2d, fill_row, set_row
from granflow.engine.step import energy_pass, move_walls, remove_walls
from granflow.engine.verlet import rebuild as _rebuild
from granflow.engine.walls import wall_normal as _wall_normal

# isort: off
# >>> selection: granflow.engine.fuse rewrites the lines between these markers
from granflow.engine.slot_none import kernel as damping_kernel
from granflow.engine.slot_none import kernel as rolling_kernel
from granflow.engine.slot_none import kernel as twisting_kernel
from granflow.engine.slot_none import particle_damping as pdamp_0
from granflow.engine.slot_none import particle_damping as pdamp_1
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
ROLLING = False             # a rolling slot is present
TWISTING = False            # a twisting slot is present (3D)
NEED_A = False              # the engine computes a = sqrt(R_eff delta) for the slots
NORMAL_SETS_FNCRIT = False  # the normal slot writes O_FN_CRIT itself
FNCRIT_TOTAL = True         # else F_n,crit = |F_n + F_n,damp| (LAMMPS); False: max(F_n, 0) (PFC)
LEVER_CONTACT_POINT = False  # torque lever R - delta/2 (LAMMPS); False: R (PFC)
SINK = False                # particles below F_SINK (last axis) are removed
WALL_EVENTS = False         # walls are removed at their t_remove
N_PDAMP = 0                 # particle-damping schemes (pdamp_0, pdamp_1)
C_N0, C_N1, C_D0, C_D1, C_T0, C_T1, C_R0, C_R1, C_W0, C_W1 = 0, 1, 1, 1, 1, 4, 4, 4, 4, 4
H_N0, H_N1, H_D0, H_D1, H_T0, H_T1, H_R0, H_R1, H_W0, H_W1 = 0, 0, 0, 0, 0, 2, 2, 2, 2, 2
PARALLEL = True
# <<< selection
# isort: on

NCHUNK = 256
PF_Q = DIM                 # pairs.pf columns: force on i (0:DIM), n x F_t (PF_Q:PF_Q+NR),
PF_M = DIM + NR            # slot torque on i (PF_M:PF_M+NR), half the overlap (PF_HD)
PF_HD = DIM + 2 * NR
NPF = DIM + 2 * NR + 1
# chunk partial sums
S_STRAIN, S_CONTACTS, S_DMAX2, S_SLIP, S_WCONTACTS, S_NORMAL, S_SLOTDAMP = range(7)
N_S = 7
SCR_V = abi.N_G + abi.N_O  # scratch row: g, out, 13 3-vectors, coefficients, history
SCR_C = SCR_V + 13 * 3
SCR_H = SCR_C + C_W1
N_SCR = SCR_H + H_W1


@njit(cache=True)
def n_chunks(n):
    """Work chunks for n items: about 64 items each, at most NCHUNK (set by the item count
    alone, never by the thread count)."""
    return min(NCHUNK, max(1, (n + 63) // 64))


@njit(cache=True, error_model="numpy", inline="always")
def _contact_slots(table, mi, mj, last, hist, k, g, cb, hb, out):
    """One contact's slots: its material pair's coefficients into cb (when the pair differs
    from ``last``, the one loaded), its history row into hb, the slots, the history back.
    Returns the pair now loaded."""
    pair = mi * table.shape[1] + mj
    if pair != last:
        for col in range(C_W1):
            cb[col] = table[mi, mj, col]
    for col in range(H_W1):
        hb[col] = hist[k, col]
    _evaluate(g, cb[C_N0:C_N1], cb[C_D0:C_D1], cb[C_T0:C_T1], cb[C_R0:C_R1], cb[C_W0:C_W1],
              hb[H_N0:H_N1], hb[H_D0:H_D1], hb[H_T0:H_T1], hb[H_R0:H_R1], hb[H_W0:H_W1], out)
    for col in range(H_W1):
        hist[k, col] = hb[col]
    return pair


@njit(cache=True)
def _slot_views(scr, c):
    """The coefficient and history views into chunk c's scratch row."""
    return scr[c, SCR_C:SCR_H], scr[c, SCR_H:N_SCR]


@njit(cache=True)
def _vec(scr, c, k):
    """The k-th 3-vector of chunk c's scratch row (a view: no allocation)."""
    return scr[c, SCR_V + 3 * k:SCR_V + 3 * k + 3]


@njit(cache=True, error_model="numpy")
def _evaluate(g, cn, cd, ct, cr, cw, hn, hd, ht, hr, hw, out):
    """The slots in the engine's order, for one contact: g geometry, c* each slot's packed
    coefficients and h* its history columns (views into the chunk's scratch row, made once
    per chunk: a view per contact would cost two atomic reference-count updates each), out
    the accumulators."""
    for k in range(abi.N_O):
        out[k] = 0.0
    if NEED_A:
        g[abi.G_A] = math.sqrt(g[abi.G_R_EFF] * max(g[abi.G_DELTA], 0.0))
    normal_kernel(g, cn, hn, out)
    damping_kernel(g, cd, hd, out)
    if not NORMAL_SETS_FNCRIT:
        if FNCRIT_TOTAL:
            out[abi.O_FN_CRIT] = abs(out[abi.O_FN] + out[abi.O_FN_DAMP])
        else:
            out[abi.O_FN_CRIT] = max(out[abi.O_FN], 0.0)
    tangential_kernel(g, ct, ht, out)
    if ROLLING:
        rolling_kernel(g, cr, hr, out)
    if TWISTING:
        twisting_kernel(g, cw, hw, out)


@njit(cache=True, error_model="numpy")
def _spin(omg, i, w):
    """Particle i's angular velocity as a 3-vector into w (2D: about z)."""
    if NR == 1:
        w[0] = 0.0
        w[1] = 0.0
        w[2] = omg[i, 0]
    else:
        w[0] = omg[i, 0]
        w[1] = omg[i, 1]
        w[2] = omg[i, 2]


@njit(cache=True, error_model="numpy")
def _rot(a, v):
    """Component a of the rotational part (0..NR-1) of a 3-vector v."""
    return v[2] if NR == 1 else v[a]


@njit(cache=True, error_model="numpy")
def _pair_chunk(c, nch, P, pairs, tab, f, iv, dt, chunk, scr):
    """Pass 1 on chunk c of the pair list: each candidate's force on i into pairs.pf."""
    pos = P.pos
    vel = P.vel
    omg = P.omg
    rad = P.rad
    mass = P.mass
    mat = P.mat
    fix = P.fix
    p_i = pairs.i
    p_j = pairs.j
    p_sh = pairs.sh
    p_act = pairs.act
    p_hist = pairs.hist
    p_t0 = pairs.t0
    p_t1 = pairs.t1
    p_cf = pairs.cf
    p_pf = pairs.pf
    coef = tab.coef
    mu = tab.mu
    rng = tab.rng
    hist_init = tab.hist_init
    npairs = iv[K.I_NPAIRS]
    t = f[K.F_T]
    g = scr[c, :abi.N_G]
    out = scr[c, abi.N_G:SCR_V]
    n = _vec(scr, c, 0)
    dv = _vec(scr, c, 1)
    wi = _vec(scr, c, 2)
    wj = _vec(scr, c, 3)
    fo = _vec(scr, c, 4)
    q = _vec(scr, c, 5)
    m = _vec(scr, c, 6)
    t1 = _vec(scr, c, 7)
    t2 = _vec(scr, c, 8)
    cb, hb = _slot_views(scr, c)
    last = -1  # material pair whose coefficients are in cb
    g[abi.G_DT] = dt
    g[abi.G_DIM] = DIM
    s_strain = 0.0
    s_slip = 0.0
    s_normal = 0.0
    s_damp = 0.0
    n_act = 0
    for k in range(c * npairs // nch, (c + 1) * npairs // nch):
        i = p_i[k]
        j = p_j[k]
        d2 = 0.0
        for a in range(DIM):
            d = pos[i, a] - pos[j, a] - p_sh[k, a]
            n[a] = d
            d2 += d * d
        mi = mat[i]
        mj = mat[j]
        rsum = rad[i] + rad[j]
        lim = rsum + rng[mi, mj]
        if d2 >= lim * lim or d2 == 0.0 or (SINK and (fix[i] | fix[j]) & K.FIX_REMOVED):
            fill_row(p_pf, k, 0.0)
            if p_act[k]:
                p_act[k] = 0
                set_row(p_hist, k, hist_init)
                fill_row(p_cf, k, 0.0)
            continue
        dist = math.sqrt(d2)
        for a in range(DIM):
            n[a] /= dist
        fresh = p_act[k] == 0
        if fresh:
            p_act[k] = 1
            p_t0[k] = t
        n_act += 1
        contact_frame(DIM, n, p_t1, k, fresh, t1, t2)
        delta = rsum - dist
        li = rad[i] - 0.5 * delta if LEVER_CONTACT_POINT else rad[i]
        lj = rad[j] - 0.5 * delta if LEVER_CONTACT_POINT else rad[j]
        for a in range(DIM):
            dv[a] = vel[i, a] - vel[j, a]
        _spin(omg, i, wi)
        _spin(omg, j, wj)
        _kinematics(g, n, t1, t2, dv, wi, wj, li, lj)
        g[abi.G_DELTA] = delta
        g[abi.G_R_EFF] = rad[i] * rad[j] / rsum
        g[abi.G_M_EFF] = mass[i] * mass[j] / (mass[i] + mass[j])
        g[abi.G_FRESH] = 1.0 if fresh else 0.0
        g[abi.G_MU] = mu[mi, mj]
        last = _contact_slots(coef, mi, mj, last, p_hist, k, g, cb, hb, out)
        _assemble(out, n, t1, t2, fo, q, m)
        for a in range(DIM):
            p_pf[k, a] = fo[a]
        for a in range(NR):
            p_pf[k, PF_Q + a] = _rot(a, q)
            p_pf[k, PF_M + a] = _rot(a, m)
        p_pf[k, PF_HD] = 0.5 * delta
        s_strain += out[abi.O_U]
        s_slip += out[abi.O_W_SLIP]
        s_normal += out[abi.O_W_NORMAL]
        s_damp += out[abi.O_W_DAMP]
        if ENERGY:
            cf = p_cf[k]
            for a in range(3):
                cf[K.CF_N + a] = n[a]
                cf[K.CF_FD + a] = (out[abi.O_FN_DAMP] * n[a] + out[abi.O_FT_DAMP1] * t1[a]
                                   + out[abi.O_FT_DAMP2] * t2[a])
            cf[K.CF_LI] = li
            cf[K.CF_LJ] = lj
    chunk[c, S_STRAIN] = s_strain
    chunk[c, S_CONTACTS] = n_act
    chunk[c, S_SLIP] = s_slip
    chunk[c, S_NORMAL] = s_normal
    chunk[c, S_SLOTDAMP] = s_damp



@njit(cache=True, parallel=PARALLEL)
def pair_pass(P, pairs, tab, f, iv, dt, chunk, scr):
    """Pass 1: every ball-ball candidate's force on i (chunks fixed by the pair count, so
    the result is the same for any thread count)."""
    nch = n_chunks(iv[K.I_NPAIRS])
    for c in prange(nch):
        _pair_chunk(c, nch, P, pairs, tab, f, iv, dt, chunk, scr)

@njit(cache=True, error_model="numpy")
def particle_damping(fv, v, pdc):
    fd = 0.0
    if N_PDAMP > 0:
        fd += pdamp_0(fv, v, pdc[0])
    if N_PDAMP > 1:
        fd += pdamp_1(fv, v, pdc[1])
    return fd


@njit(cache=True, error_model="numpy")
def _particle_chunk(c, nch, P, W, pairs, wpairs, idx, tab, pdc, f, iv, dt, chunk, scr):
    """Pass 2 on chunk c of the particles: gather the pair forces, evaluate the wall
    contacts, integrate."""
    pos = P.pos
    vel = P.vel
    omg = P.omg
    frc = P.frc
    trq = P.trq
    rad = P.rad
    mass = P.mass
    inertia = P.inertia
    mat = P.mat
    fix = P.fix
    pos_ref = P.pos_ref
    vel_old = P.vel_old
    omg_old = P.omg_old
    fdamp = P.fdamp
    wkind = W.kind
    wgeo = W.geo
    wvel = W.vel
    wmat = W.mat
    wact = W.act
    q_w = wpairs.w
    q_act = wpairs.act
    q_hist = wpairs.hist
    q_t0 = wpairs.t0
    q_t1 = wpairs.t1
    q_cf = wpairs.cf
    q_wf = wpairs.wf
    pf = pairs.pf
    istart = idx.istart
    jstart = idx.jstart
    jlist = idx.jlist
    wstart = idx.wstart
    wcoef = tab.wcoef
    wmu = tab.wmu
    wrng = tab.wrng
    hist_init = tab.hist_init
    npart = pos.shape[0]
    t = f[K.F_T]
    fix_v = (K.FIX_VX, K.FIX_VY, K.FIX_VZ)
    g = scr[c, :abi.N_G]
    out = scr[c, abi.N_G:SCR_V]
    n = _vec(scr, c, 0)
    dv = _vec(scr, c, 1)
    wi = _vec(scr, c, 2)
    w0 = _vec(scr, c, 3)
    fo = _vec(scr, c, 4)
    q = _vec(scr, c, 5)
    m = _vec(scr, c, 6)
    fi = _vec(scr, c, 7)
    ti = _vec(scr, c, 8)
    t1 = _vec(scr, c, 9)
    t2 = _vec(scr, c, 10)
    cb, hb = _slot_views(scr, c)
    last = -1
    g[abi.G_DT] = dt
    g[abi.G_DIM] = DIM
    s_strain = 0.0
    s_slip = 0.0
    s_normal = 0.0
    s_damp = 0.0
    n_act = 0
    dmax2 = 0.0
    for i in range(c * npart // nch, (c + 1) * npart // nch):
        if SINK and fix[i] & K.FIX_REMOVED:
            fill_row(frc, i, 0.0)
            fill_row(trq, i, 0.0)
            continue
        for a in range(DIM):
            fi[a] = mass[i] * f[K.F_GX + a]
        ti[0] = 0.0
        ti[1] = 0.0
        ti[2] = 0.0
        ri = rad[i]
        # contacts where i is the second particle come first, in pair order
        for s in range(jstart[i], jstart[i + 1]):
            k = jlist[s]
            lev = ri - pf[k, PF_HD] if LEVER_CONTACT_POINT else ri
            for a in range(DIM):
                fi[a] -= pf[k, a]
            for a in range(NR):
                ti[a] -= lev * pf[k, PF_Q + a]
                if ROLLING or TWISTING:
                    ti[a] -= pf[k, PF_M + a]
        for k in range(istart[i], istart[i + 1]):
            lev = ri - pf[k, PF_HD] if LEVER_CONTACT_POINT else ri
            for a in range(DIM):
                fi[a] += pf[k, a]
            for a in range(NR):
                ti[a] -= lev * pf[k, PF_Q + a]
                if ROLLING or TWISTING:
                    ti[a] += pf[k, PF_M + a]
        # -- ball-wall contacts of particle i
        mi = mat[i]
        pz = pos[i, 2] if DIM == 3 else 0.0
        for k in range(wstart[i], wstart[i + 1]):
            w = q_w[k]
            mw = wmat[w]
            nx, ny, nz, dist = _wall_normal(wkind[w], wgeo, w, pos[i, 0], pos[i, 1], pz)
            if wact[w] == 0 or dist >= ri + wrng[mi, mw]:
                fill_row(q_wf, k, 0.0)
                if q_act[k]:
                    q_act[k] = 0
                    set_row(q_hist, k, hist_init)
                    fill_row(q_cf, k, 0.0)
                continue
            n[0], n[1], n[2] = nx, ny, nz
            fresh = q_act[k] == 0
            if fresh:
                q_act[k] = 1
                q_t0[k] = t
            n_act += 1
            contact_frame(DIM, n, q_t1, k, fresh, t1, t2)
            delta = ri - dist
            li = ri - 0.5 * delta if LEVER_CONTACT_POINT else ri
            for a in range(DIM):
                dv[a] = vel[i, a] - wvel[w, a]
            _spin(omg, i, wi)
            _kinematics(g, n, t1, t2, dv, wi, w0, li, 0.0)
            g[abi.G_DELTA] = delta
            g[abi.G_R_EFF] = ri
            g[abi.G_M_EFF] = mass[i]
            g[abi.G_FRESH] = 1.0 if fresh else 0.0
            g[abi.G_MU] = wmu[mi, mw]
            last = _contact_slots(wcoef, mi, mw, last, q_hist, k, g, cb, hb, out)
            _assemble(out, n, t1, t2, fo, q, m)
            for a in range(DIM):
                q_wf[k, a] = fo[a]
                fi[a] += fo[a]
            for a in range(NR):
                ti[a] += -li * _rot(a, q) + _rot(a, m)
            s_strain += out[abi.O_U]
            s_slip += out[abi.O_W_SLIP]
            s_normal += out[abi.O_W_NORMAL]
            s_damp += out[abi.O_W_DAMP]
            if ENERGY:
                cf = q_cf[k]
                for a in range(3):
                    cf[K.CF_N + a] = n[a]
                    cf[K.CF_FD + a] = (out[abi.O_FN_DAMP] * n[a] + out[abi.O_FT_DAMP1] * t1[a]
                                       + out[abi.O_FT_DAMP2] * t2[a])
                    cf[K.CF_FTOT + a] = fo[a]
                cf[K.CF_LI] = li
        for a in range(DIM):
            frc[i, a] = fi[a]
        for a in range(NR):
            trq[i, a] = ti[a]
        # -- law of motion (leapfrog) with particle damping and velocity constraints
        fx = fix[i]
        if ENERGY:
            for a in range(DIM):
                vel_old[i, a] = vel[i, a]
            for a in range(NR):
                omg_old[i, a] = omg[i, a]
        for a in range(DIM):
            fd = 0.0
            if not (fx & fix_v[a]):
                fd = particle_damping(fi[a], vel[i, a], pdc)
                vel[i, a] += (fi[a] + fd) / mass[i] * dt
            if ENERGY:
                fdamp[i, a] = fd
        for a in range(NR):
            md = 0.0
            if not (fx & K.FIX_SPIN):
                md = particle_damping(ti[a], omg[i, a], pdc)
                omg[i, a] += (ti[a] + md) / inertia[i] * dt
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
    chunk[c, S_STRAIN] += s_strain
    chunk[c, S_SLIP] += s_slip
    chunk[c, S_NORMAL] += s_normal
    chunk[c, S_SLOTDAMP] += s_damp
    chunk[c, S_WCONTACTS] = n_act
    chunk[c, S_DMAX2] = dmax2



@njit(cache=True, parallel=PARALLEL)
def particle_pass(P, W, pairs, wpairs, idx, tab, pdc, f, iv, dt, chunk, scr):
    """Pass 2, per particle (chunks fixed by the particle count)."""
    nch = n_chunks(P.pos.shape[0])
    for c in prange(nch):
        _particle_chunk(c, nch, P, W, pairs, wpairs, idx, tab, pdc, f, iv, dt, chunk, scr)

@njit(cache=True, error_model="numpy")
def run_chunk(n_steps, P, W, pairs, spairs, wpairs, swpairs, idx, tab, pdc, S):
    """Advance n_steps; stops early (S.i[I_STATUS] != 0) when a buffer needs attention."""
    f = S.f
    iv = S.i
    dt = f[K.F_DT]
    skin = f[K.F_SKIN]
    chunk = np.zeros((NCHUNK, N_S))
    scr = np.zeros((NCHUNK, N_SCR))  # per-chunk scratch vectors (no allocation per step)
    iv[K.I_STATUS] = K.STATUS_DONE
    for _step in range(n_steps):
        t = f[K.F_T]
        if WALL_EVENTS:
            remove_walls(W, wpairs, tab, t, iv)
        if iv[K.I_REBUILD]:
            if iv[K.I_RESORT_AT] > 0 and iv[K.I_NREBUILDS] >= iv[K.I_RESORT_AT]:
                iv[K.I_STATUS] = K.STATUS_RESORT
                return
            if not _rebuild(P, W, pairs, spairs, wpairs, swpairs, idx, tab.hist_init, f, iv):
                return
        fill_2d(chunk, 0.0)
        pair_pass(P, pairs, tab, f, iv, dt, chunk, scr)
        particle_pass(P, W, pairs, wpairs, idx, tab, pdc, f, iv, dt, chunk, scr)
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
        wmax = move_walls(W, wpairs, iv, dt)
        if ENERGY:
            energy_pass(P, W, pairs, wpairs, S, dt)
            S.en_acc[K.E_SLIP] += slip
            S.en_acc[K.E_NORMAL] += normal
            S.en_acc[K.E_SLOT_DAMP] += sdamp
        f[K.F_T] = t + dt
        iv[K.I_STEP] += 1
        dmax = math.sqrt(dmax2)
        if 2.0 * dmax > skin or dmax + wmax > skin:
            iv[K.I_REBUILD] = 1
