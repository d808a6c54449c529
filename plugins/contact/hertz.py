"""PFC's simplified Hertz-Mindlin contact: nonlinear normal spring, incremental shear spring.

    K_n = 2 <G> sqrt(2 R~) / (3 (1 - <nu>)) * sqrt(delta)        (secant, thesis Eq. 4.13)
    f_n = K_n * delta = A * delta^(3/2),  A = 2 <G> sqrt(2 R~) / (3 (1 - <nu>))
    k_s = 2 (<G>^2 3 (1 - <nu>) R~)^(1/3) / (2 - <nu>) * |f_n|^(1/3)   (tangent, Eq. 4.63)
    Delta f_s = -k_s * v_t * dt,  |f_s| <= mu * f_n

with <G> = (G_1 + G_2)/2, <nu> = (nu_1 + nu_2)/2, R~ = 2 R_1 R_2 / (R_1 + R_2) for ball-ball and
R~ = R_ball for ball-wall (PFC; the wall is rigid, so by default only the ball's G and nu enter:
``wall_properties: ball``). Mapped onto classical Hertz, f_n = 4/3 E* sqrt(R*) delta^(3/2) with
E* = <G>/(1 - <nu>) and R* = R~/2 (identical materials: exact; ball-wall: PFC treats the wall
like a second ball of the same material). The stiffness handed to dashpots is the tangent
dF_n/d(delta) = 3/2 K_n (PFC's damping uses the current tangent stiffness).

Units: G in Pa, nu dimensionless, forces in N. The strain energy of the normal spring is
2/5 A delta^(5/2); the shear spring's f_s^2/(2 k_s) is only approximate while k_s changes (an
incremental Mindlin spring is not a potential; PFC's can even give back more work than it took
in a load-unload cycle, so by default the stored shear force is scaled by k_s,new/k_s,old when
k_s drops, ``shear_force_scaling``, and the loss booked as slip). Sources: thesis sections
4.5.2 and 4.5.5, docs/physics.md, PFC2D 3.1 manual (Hertz-Mindlin model). No tension: f_n = 0 at
delta <= 0.
"""
from __future__ import annotations

import math
from typing import Literal

import numpy as np
from granflow_plugins.normal.hertz_pfc import PfcHertzMaterial, pfc_pair
from numba import njit
from pydantic import Field

from granflow.laws.shear_spring import incremental_coulomb
from granflow.plugin_api import ContactModel, ContactModelParams, HistoryField

G, NU, RFAC, COULOMB_WITH_DASHPOT, DAMP_WHILE_SLIDING, SHEAR_SCALING = range(6)
H_FS, H_KS = range(2)


# the material keys and the pair mixing are those of the slot form (normal.hertz_pfc)
HertzMaterial = PfcHertzMaterial


class HertzParams(ContactModelParams):
    kind: Literal["hertz"] = "hertz"
    wall_properties: Literal["ball", "mean"] = Field(
        "ball", description="ball-wall G and nu: the ball's (PFC: rigid wall) or the mean of "
        "ball and wall material")
    coulomb_with_dashpot: bool = Field(
        False, description="Coulomb limit on spring + dashpot normal force (PFC: spring only)")
    shear_dashpot_while_sliding: bool = Field(
        False, description="keep the shear dashpot active while sliding (PFC: off)")
    shear_force_scaling: bool = Field(
        True, description="when k_s drops (unloading), scale the stored shear force by "
        "k_s,new/k_s,old so the incremental Mindlin spring cannot create energy (the loss is "
        "booked as slip); false: exactly PFC, whose spring can return more work than it took "
        "in load-unload cycles")


@njit
def normal_force(delta, ddelta, r_eff, m_eff, c, h):
    if delta <= 0.0:
        return 0.0, 0.0, 0.0, 0.0, 0.0
    g = c[G]
    nu = c[NU]
    rt = c[RFAC] * r_eff
    a = 2.0 * g * math.sqrt(2.0 * rt) / (3.0 * (1.0 - nu))
    sq = math.sqrt(delta)
    fn = a * delta * sq
    kn = 1.5 * a * sq
    ks = 2.0 * (g * g * 3.0 * (1.0 - nu) * rt) ** (1.0 / 3.0) / (2.0 - nu) * fn ** (1.0 / 3.0)
    return fn, kn, ks, fn, 0.4 * fn * delta


@njit
def tangential_force(vt, dt, ks, mu, fn_friction, fn_damp, ft_damp, c, h):
    fn_limit = fn_friction + fn_damp if c[COULOMB_WITH_DASHPOT] != 0.0 else fn_friction
    loss = 0.0
    ks_old = h[H_KS]
    if c[SHEAR_SCALING] != 0.0 and 0.0 < ks < ks_old:
        fs = h[H_FS]
        scaled = fs * ks / ks_old
        loss = 0.5 * (fs * fs - scaled * scaled) / ks
        h[H_FS] = scaled
    h[H_KS] = ks
    ft, ftd, u, slip = incremental_coulomb(vt, dt, ks, mu, fn_limit, ft_damp, h, H_FS,
                                           c[DAMP_WHILE_SLIDING] != 0.0)
    return ft, ftd, u, slip + loss


class Hertz(ContactModel):
    """PFC's simplified Hertz-Mindlin contact model (no tension, no slip-dependent k_s)."""

    name = "hertz"
    Params = HertzParams
    MaterialParams = HertzMaterial
    history = (HistoryField("fs", "shear spring force along the tangent", "N", kind="tangential"),
               HistoryField("ks", "shear stiffness of the previous step", "N/m"))
    elastic = True
    examples = ({"materials": [{"shear_modulus": 1e8, "poisson_ratio": 0.3}], "params": {}},)
    normal_force = normal_force
    tangential_force = tangential_force

    @classmethod
    def pack(cls, params: HertzParams, mat_i: PfcHertzMaterial, mat_j: PfcHertzMaterial,
             wall: bool):
        return np.concatenate([pfc_pair(params, mat_i, mat_j, wall),
                               [float(params.coulomb_with_dashpot),
                                float(params.shear_dashpot_while_sliding),
                                float(params.shear_force_scaling)]])

    @classmethod
    def analytic_collision(cls, coeff, m_eff, r_eff, speed):
        from granflow.analysis.analytic import hertz_collision

        return hertz_collision(hertz_constants(coeff, r_eff)["A"], m_eff, speed)

    @classmethod
    def particle_stiffness(cls, material: HertzMaterial) -> float:
        """``kn_dt`` if given, else the tangent stiffness 3/2 K_n = G sqrt(2 R~ delta)/(1 - nu)
        of a reference contact with R~ = 1 m at delta = 1e-3 R~: the contract passes no radius,
        and since t_crit ~ sqrt(m/k) scales with R this is conservative (a smaller dt than
        needed) for particles smaller than a metre."""
        if material.kn_dt is not None:
            return float(material.kn_dt)
        return material.shear_modulus * math.sqrt(2e-3) / (1.0 - material.poisson_ratio)


def hertz_constants(coeff, r_eff: float) -> dict[str, float]:
    """Classical-Hertz view of a packed pair: A (N/m^1.5), E* (Pa), R* (m) and R~ (m)."""
    g, nu = float(coeff[G]), float(coeff[NU])
    rt = float(coeff[RFAC]) * r_eff
    a = 2.0 * g * math.sqrt(2.0 * rt) / (3.0 * (1.0 - nu))
    return {"A": a, "E_star": g / (1.0 - nu), "R_star": 0.5 * rt, "R_tilde": rt}
