"""The per-step work of the slot engine that does not depend on the plugin combination:
energy bookkeeping, wall removal and wall motion (njit, cached once per machine; the fused
cycle calls them). D and R come from the arrays' shapes.
"""
from __future__ import annotations

import numpy as np
from numba import njit

from granflow.engine import constants as K
from granflow.engine.events import record_slot
from granflow.engine.rows import fill_row, set_row


@njit(cache=True, error_model="numpy")
def _mid_contact_velocity(P, i, n, li):
    """Time-centred velocity (3 floats) of particle i's contact point: v_mid - li w_mid x n."""
    vx = 0.5 * (P.vel[i, 0] + P.vel_old[i, 0])
    vy = 0.5 * (P.vel[i, 1] + P.vel_old[i, 1])
    vz = 0.5 * (P.vel[i, 2] + P.vel_old[i, 2]) if P.vel.shape[1] == 3 else 0.0
    if P.omg.shape[1] == 1:
        wx = 0.0
        wy = 0.0
        wz = 0.5 * (P.omg[i, 0] + P.omg_old[i, 0])
    else:
        wx = 0.5 * (P.omg[i, 0] + P.omg_old[i, 0])
        wy = 0.5 * (P.omg[i, 1] + P.omg_old[i, 1])
        wz = 0.5 * (P.omg[i, 2] + P.omg_old[i, 2])
    return (vx - li * (wy * n[2] - wz * n[1]), vy - li * (wz * n[0] - wx * n[2]),
            vz - li * (wx * n[1] - wy * n[0]))


@njit(cache=True, error_model="numpy")
def energy_pass(P, W, pairs, wpairs, S, dt):
    """Energy bookkeeping after a step (PFC ``trace energy``): kinetic energy and works at the
    force time, time-centred from the half-step velocities (docs/physics.md, energy bookkeeping)."""
    f = S.f
    iv = S.i
    kin = 0.0
    p_grav = 0.0
    p_local = 0.0
    p_con = 0.0
    fix_v = (K.FIX_VX, K.FIX_VY, K.FIX_VZ)
    dim = P.vel.shape[1]
    nr = P.omg.shape[1]
    for i in range(P.pos.shape[0]):
        fx = P.fix[i]
        for a in range(dim):
            vm = 0.5 * (P.vel[i, a] + P.vel_old[i, a])
            kin += 0.25 * P.mass[i] * (P.vel[i, a] ** 2 + P.vel_old[i, a] ** 2)
            p_grav += P.mass[i] * f[K.F_GX + a] * vm
            p_local += P.fdamp[i, a] * vm
            if fx & fix_v[a]:
                p_con -= P.frc[i, a] * vm
        for a in range(nr):
            wm = 0.5 * (P.omg[i, a] + P.omg_old[i, a])
            kin += 0.25 * P.inertia[i] * (P.omg[i, a] ** 2 + P.omg_old[i, a] ** 2)
            p_local += P.fdamp[i, dim + a] * wm
            if fx & K.FIX_SPIN:
                p_con -= P.trq[i, a] * wm
    p_dash = 0.0
    nn = np.zeros(3)
    for k in range(iv[K.I_NPAIRS]):
        if not pairs.act[k]:
            continue
        cf = pairs.cf[k]
        for a in range(3):
            nn[a] = cf[K.CF_N + a]
        ix, iy, iz = _mid_contact_velocity(P, pairs.i[k], nn, cf[K.CF_LI])
        jx, jy, jz = _mid_contact_velocity(P, pairs.j[k], nn, -cf[K.CF_LJ])
        p_dash += (cf[K.CF_FD] * (ix - jx) + cf[K.CF_FD + 1] * (iy - jy)
                   + cf[K.CF_FD + 2] * (iz - jz))
    p_wall = 0.0
    for k in range(iv[K.I_NWPAIRS]):
        if not wpairs.act[k]:
            continue
        cf = wpairs.cf[k]
        w = wpairs.w[k]
        for a in range(3):
            nn[a] = cf[K.CF_N + a]
        ci = _mid_contact_velocity(P, wpairs.i[k], nn, cf[K.CF_LI])
        for a in range(3):
            vw = 0.5 * (W.vel[w, a] + W.vel_old[w, a])
            p_dash += cf[K.CF_FD + a] * (ci[a] - vw)
            p_wall += cf[K.CF_FTOT + a] * vw
    _add(S, K.E_GRAVITY, p_grav * dt)
    _add(S, K.E_LOCAL, -p_local * dt)
    _add(S, K.E_CONSTRAINT, p_con * dt)
    _add(S, K.E_DASHPOT, -p_dash * dt)
    _add(S, K.E_WALLS, p_wall * dt)
    S.en_state[K.ES_KINETIC] = kin
    S.en_state[K.ES_STRAIN] = f[K.F_STRAIN]


@njit(cache=True)
def _add(S, k, w):
    S.en_acc[k] += w
    S.en_last[k] = w


@njit(cache=True, error_model="numpy")
def remove_walls(P, W, wpairs, tab, t, iv, ev, events):
    """Walls whose removal time has come leave: their contacts end (recorded in ev, overlap
    nan, when ``events``; the cycle made room for them)."""
    for w in range(W.kind.shape[0]):
        if W.act[w] != 0 and t >= W.t_remove[w]:
            W.act[w] = 0
            for k in range(iv[K.I_NWPAIRS]):
                if wpairs.w[k] == w and wpairs.act[k]:
                    if events:
                        i = wpairs.i[k]
                        cf = wpairs.cf
                        v = P.vel
                        vi = (v[i, 0], v[i, 1], v[i, 2] if v.shape[1] == 3 else 0.0)
                        o = P.omg
                        wi = (0.0, 0.0, o[i, 0]) if o.shape[1] == 1 else (o[i, 0], o[i, 1],
                                                                           o[i, 2])
                        record_slot(ev, iv, 1, 1, i, w, t,
                                    (cf[k, K.CF_N], cf[k, K.CF_N + 1], cf[k, K.CF_N + 2]), vi, wi,
                                    (W.vel[w, 0], W.vel[w, 1], W.vel[w, 2]), (0.0, 0.0, 0.0),
                                    cf[k, K.CF_TF_WALL], wpairs.t0[k], np.nan)
                    wpairs.act[k] = 0
                    set_row(wpairs.hist, k, tab.hist_init)
                    fill_row(wpairs.cf, k, 0.0)
