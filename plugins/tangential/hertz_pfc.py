"""PFC's Hertz-Mindlin shear spring (the tangential half of PFC's Hertz-Mindlin model, thesis
Eq. 4.63): an incremental spring whose stiffness follows the normal force,

    k_s = 2 (<G>^2 3 (1 - <nu>) R~)^(1/3) / (2 - <nu>) * f_n^(1/3)
    f_s <- f_s - k_s v_t dt,  |f_s| <= mu F_n,crit    (cap as linear_history's cap: spring)

with f_n the elastic normal force of the normal slot (``hertz_pfc``) and <G>, <nu>, R~ as
there (the same material keys). ``shear_force_scaling`` (default, as the whole-law ``hertz``):
when k_s drops (unloading) the stored force is scaled by k_s,new / k_s,old first, so the
incremental spring cannot give back more work than it took; the loss is booked as slip.
PFC itself does not scale (``false``). Dashpots: the damping slot's proposal, as
linear_history. Units: N/m, N. docs/physics.md.
"""
from __future__ import annotations

from typing import Literal

import numpy as np
from granflow_plugins.normal.hertz_pfc import NU, RFAC, PfcHertzMaterial, pfc_pair
from granflow_plugins.normal.hertz_pfc import G as G_MOD
from granflow_plugins.tangential.linear_history import (
    CAP_DESCRIPTION,
    CapKind,
    cap_code,
    coulomb_spring,
)
from numba import njit
from pydantic import Field

from granflow.abi import ABI_VERSION, G_R_EFF, O_FN, O_W_SLIP
from granflow.plugin_api import HistoryColumn, PluginParams, SubModel, plane_vector

SCALING = 3
CAP = 4
H_KS = 2  # the last step's k_s, after the force vector (columns 0, 1)


class PfcHertzTangentialParams(PluginParams):
    kind: Literal["hertz_pfc"] = "hertz_pfc"
    wall_properties: Literal["ball", "mean"] = Field(
        "ball", description="ball-wall G and nu: the ball's (PFC: rigid wall) or the mean of "
        "ball and wall material")
    shear_force_scaling: bool = Field(
        True, description="when k_s drops, scale the stored shear force by k_s,new/k_s,old "
        "(the loss booked as slip); false: exactly PFC")
    cap: CapKind = Field("spring", description=CAP_DESCRIPTION)


@njit
def kernel(g, c, h, out):
    fn = out[O_FN]
    ks = 0.0
    if fn > 0.0:
        rt = c[RFAC] * g[G_R_EFF]
        nu = c[NU]
        ks = (2.0 * (c[G_MOD] * c[G_MOD] * 3.0 * (1.0 - nu) * rt) ** (1.0 / 3.0) / (2.0 - nu)
              * fn ** (1.0 / 3.0))
    ks_old = h[H_KS]
    if c[SCALING] != 0.0 and 0.0 < ks < ks_old:
        f1 = h[0]
        f2 = h[1]
        r = ks / ks_old
        s1 = f1 * r
        s2 = f2 * r
        out[O_W_SLIP] += 0.5 * (f1 * f1 + f2 * f2 - s1 * s1 - s2 * s2) / ks
        h[0] = s1
        h[1] = s2
    h[H_KS] = ks
    coulomb_spring(g, out, h, ks, c[CAP], 0.0, 1.0 / ks if ks > 0.0 else 0.0)


class PfcHertzTangential(SubModel):
    """PFC's incremental Hertz-Mindlin shear spring, k_s following f_n^(1/3)."""

    slot = "tangential"
    name = "hertz_pfc"
    abi_version = ABI_VERSION
    Params = PfcHertzTangentialParams
    MaterialParams = PfcHertzMaterial
    history = plane_vector("fs", "shear spring force on i", "N") + (
        HistoryColumn("ks", "shear stiffness of the previous step", "N/m"),)
    kernel = kernel
    references = ("ITASCA PFC2D 3.1 manual, Hertz-Mindlin contact model",
                  "Mindlin & Deresiewicz 1953, J. Appl. Mech. 20 327-344")
    examples = ({"materials": [{"shear_modulus": 1e8, "poisson_ratio": 0.3}], "params": {}},)

    @classmethod
    def pack(cls, params, mat_i, mat_j, wall):
        return np.concatenate([pfc_pair(params, mat_i, mat_j, wall),
                               [float(params.shear_force_scaling), cap_code(params.cap)]])
