"""Energy bookkeeping (PFC ``trace energy``), evaluated after each step when enabled.

Leapfrog keeps velocities at half steps. The kinetic energy at the force time t_n is the mean
of the half-step values, and the work of each force F(t_n) over the step is F . v_mid dt with
v_mid = (v(n-1/2) + v(n+1/2))/2, which changes the half-step kinetic energy exactly. Works are
reported time-centred (sum through step n-1 plus half of step n), matching the kinetic
energy; the elastic energy is the state of the contact springs at t_n. Then

    kinetic + strain + slip + dashpot + local - gravity - walls - constraint = const

holds to the integrator's own (second-order) error. Units: J. The terms are defined in
docs/physics.md (energy bookkeeping).
"""
from __future__ import annotations

from numba import njit

from granflow.engine.layout import (
    CF_FN,
    CF_FN_DAMP,
    CF_FT,
    CF_FT_DAMP,
    E_CONSTRAINT,
    E_DASHPOT,
    E_GRAVITY,
    E_LOCAL,
    E_WALLS,
    ES_KINETIC,
    ES_STRAIN,
    F_DT,
    F_GX,
    F_GY,
    F_STRAIN,
    FIX_SPIN,
    FIX_VX,
    FIX_VY,
    I_NPAIRS,
    I_NWPAIRS,
)


@njit(cache=True)
def energy_pass(vel, omg, vel_old, omg_old, frc, trq, fdamp, rad, mass, inertia, fix,
                p_i, p_j, p_act, p_cf, p_nrm, q_i, q_w, q_act, q_cf, q_nrm, wvel, wvel_old,
                sim_f, sim_i, en_acc, en_last, en_state):
    dt = sim_f[F_DT]
    gx = sim_f[F_GX]
    gy = sim_f[F_GY]
    kin = 0.0
    p_grav = 0.0
    p_local = 0.0
    p_con = 0.0
    for i in range(vel.shape[0]):
        vx = 0.5 * (vel[i, 0] + vel_old[i, 0])
        vy = 0.5 * (vel[i, 1] + vel_old[i, 1])
        w = 0.5 * (omg[i] + omg_old[i])
        m = mass[i]
        kin += 0.25 * m * (vel[i, 0] ** 2 + vel[i, 1] ** 2 + vel_old[i, 0] ** 2
                           + vel_old[i, 1] ** 2)
        kin += 0.25 * inertia[i] * (omg[i] ** 2 + omg_old[i] ** 2)
        p_grav += m * (gx * vx + gy * vy)
        p_local += fdamp[i, 0] * vx + fdamp[i, 1] * vy + fdamp[i, 2] * w
        f = fix[i]
        if f & FIX_VX:
            p_con -= frc[i, 0] * vx
        if f & FIX_VY:
            p_con -= frc[i, 1] * vy
        if f & FIX_SPIN:
            p_con -= trq[i] * w
    p_dash = 0.0
    for k in range(sim_i[I_NPAIRS]):
        if not p_act[k]:
            continue
        i = p_i[k]
        j = p_j[k]
        nx = p_nrm[k, 0]
        ny = p_nrm[k, 1]
        dvx = 0.5 * (vel[i, 0] + vel_old[i, 0] - vel[j, 0] - vel_old[j, 0])
        dvy = 0.5 * (vel[i, 1] + vel_old[i, 1] - vel[j, 1] - vel_old[j, 1])
        rw = 0.5 * (rad[i] * (omg[i] + omg_old[i]) + rad[j] * (omg[j] + omg_old[j]))
        vn = dvx * nx + dvy * ny
        vt = -dvx * ny + dvy * nx - rw
        p_dash += p_cf[k, CF_FN_DAMP] * vn + p_cf[k, CF_FT_DAMP] * vt
    p_wall = 0.0
    for k in range(sim_i[I_NWPAIRS]):
        if not q_act[k]:
            continue
        i = q_i[k]
        w = q_w[k]
        nx = q_nrm[k, 0]
        ny = q_nrm[k, 1]
        wx = 0.5 * (wvel[w, 0] + wvel_old[w, 0])
        wy = 0.5 * (wvel[w, 1] + wvel_old[w, 1])
        dvx = 0.5 * (vel[i, 0] + vel_old[i, 0]) - wx
        dvy = 0.5 * (vel[i, 1] + vel_old[i, 1]) - wy
        rw = 0.5 * rad[i] * (omg[i] + omg_old[i])
        vn = dvx * nx + dvy * ny
        vt = -dvx * ny + dvy * nx - rw
        p_dash += q_cf[k, CF_FN_DAMP] * vn + q_cf[k, CF_FT_DAMP] * vt
        fn = q_cf[k, CF_FN] + q_cf[k, CF_FN_DAMP]
        ft = q_cf[k, CF_FT] + q_cf[k, CF_FT_DAMP]
        p_wall += (fn * nx - ft * ny) * wx + (fn * ny + ft * nx) * wy
    _add(en_acc, en_last, E_GRAVITY, p_grav * dt)
    _add(en_acc, en_last, E_LOCAL, -p_local * dt)
    _add(en_acc, en_last, E_CONSTRAINT, p_con * dt)
    _add(en_acc, en_last, E_DASHPOT, -p_dash * dt)
    _add(en_acc, en_last, E_WALLS, p_wall * dt)
    en_state[ES_KINETIC] = kin
    en_state[ES_STRAIN] = sim_f[F_STRAIN]


@njit(inline="always")
def _add(acc, last, k, w):
    acc[k] += w
    last[k] = w
