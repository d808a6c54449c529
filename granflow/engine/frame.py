"""The contact frame and the contact-level kinematics of the slot engine (njit, cached once
per machine): the tangent basis (granflow.abi), the relative velocities written into the
geometry array, and the assembly of the slots' outputs into a force and torques.
"""
from __future__ import annotations

import math

from numba import njit

from granflow import abi


@njit(cache=True, error_model="numpy")
def contact_frame(dim, n, t1s, k, fresh, t1, t2):
    """The contact's tangent basis (t1, t2 = n x t1; written into t1 and t2) for the unit
    normal n. 2D: t1 = (-n_y, n_x), t2 = z. 3D: the stored t1 (row k of t1s) projected onto the new
    tangent plane and renormalised (a fresh contact takes the axis least aligned with n),
    then stored again."""
    if dim == 2:
        t1[0] = -n[1]
        t1[1] = n[0]
        t1[2] = 0.0
        t2[0] = 0.0
        t2[1] = 0.0
        t2[2] = 1.0
        return
    if fresh or (t1s[k, 0] == 0.0 and t1s[k, 1] == 0.0 and t1s[k, 2] == 0.0):
        if abs(n[0]) < 0.9:
            t1[0], t1[1], t1[2] = 1.0, 0.0, 0.0
        else:
            t1[0], t1[1], t1[2] = 0.0, 1.0, 0.0
    else:
        t1[0], t1[1], t1[2] = t1s[k, 0], t1s[k, 1], t1s[k, 2]
    p = t1[0] * n[0] + t1[1] * n[1] + t1[2] * n[2]
    t1[0] -= p * n[0]
    t1[1] -= p * n[1]
    t1[2] -= p * n[2]
    m = math.sqrt(t1[0] * t1[0] + t1[1] * t1[1] + t1[2] * t1[2])
    t1[0] /= m
    t1[1] /= m
    t1[2] /= m
    t1s[k, 0], t1s[k, 1], t1s[k, 2] = t1[0], t1[1], t1[2]
    t2[0] = n[1] * t1[2] - n[2] * t1[1]
    t2[1] = n[2] * t1[0] - n[0] * t1[2]
    t2[2] = n[0] * t1[1] - n[1] * t1[0]


@njit(cache=True, error_model="numpy")
def kinematics(g, n, t1, t2, dv, wi, wj, li, lj):
    """Write the relative velocities into g: dv = v_i - v_j (3), wi, wj the spins (3; 2D: z
    only), li, lj the lever arms (m). The contact-point velocity of i relative to j is
    dv - (li w_i + lj w_j) x n."""
    sx = li * wi[0] + lj * wj[0]
    sy = li * wi[1] + lj * wj[1]
    sz = li * wi[2] + lj * wj[2]
    cx = dv[0] - (sy * n[2] - sz * n[1])
    cy = dv[1] - (sz * n[0] - sx * n[2])
    cz = dv[2] - (sx * n[1] - sy * n[0])
    vn = dv[0] * n[0] + dv[1] * n[1] + dv[2] * n[2]
    g[abi.G_VN] = -vn
    g[abi.G_VT1] = cx * t1[0] + cy * t1[1] + cz * t1[2]
    g[abi.G_VT2] = cx * t2[0] + cy * t2[1] + cz * t2[2]
    rx = wi[0] - wj[0]
    ry = wi[1] - wj[1]
    rz = wi[2] - wj[2]
    g[abi.G_WR1] = rx * t1[0] + ry * t1[1] + rz * t1[2]
    g[abi.G_WR2] = rx * t2[0] + ry * t2[1] + rz * t2[2]
    g[abi.G_WN] = rx * n[0] + ry * n[1] + rz * n[2]


@njit(cache=True, error_model="numpy")
def assemble(out, n, t1, t2, f, q, m):
    """Force on i (f, 3), n x F_t (q, 3) and the slot torque on i (m, 3) from the slots'
    outputs; returns the total normal force."""
    fnt = out[abi.O_FN] + out[abi.O_FN_DAMP]
    ft1 = out[abi.O_FT1]
    ft2 = out[abi.O_FT2]
    for a in range(3):
        f[a] = fnt * n[a] + ft1 * t1[a] + ft2 * t2[a]
        q[a] = ft1 * t2[a] - ft2 * t1[a]
        m[a] = out[abi.O_MR1] * t1[a] + out[abi.O_MR2] * t2[a] + out[abi.O_MN] * n[a]
    return fnt


