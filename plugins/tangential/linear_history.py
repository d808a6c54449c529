"""Linear shear spring with history and a Coulomb limit (LAMMPS ``linear_history``, PFC).

    f_s <- f_s - k_t v_t dt              (the spring force, a contact-plane vector in history)
    f_t = f_s - eta_t v_t,  |f_t| <= mu F_n,crit

k_t = k_i k_j / (k_i + k_j) from the particles' ``kt``; eta_t = the damping slot's proposal
(eta_t + 2 beta_t sqrt(m_eff k_t)) + ``x_gamma_t`` eta_n. ``cap: total`` (LAMMPS) limits spring
plus dashpot and keeps the spring at the limit minus the dashpot; ``cap: spring`` (PFC) limits
the spring alone and switches the dashpot off while sliding; ``cap: spring_keep_dashpot`` limits
the spring alone and keeps the dashpot on top while sliding (PFC's and the whole-law laws'
``shear_dashpot_while_sliding: true``). The plastic part of each step's
motion times the step's mean spring force is booked as slip (second-order exact).
Units: N/m, N. docs/physics.md.
"""
from __future__ import annotations

import math
from typing import Literal

import numpy as np
from numba import njit
from pydantic import BaseModel, ConfigDict, Field

from granflow.abi import (
    ABI_VERSION,
    G_DT,
    G_M_EFF,
    G_MU,
    G_VT1,
    G_VT2,
    O_BETA_T,
    O_ETA_N,
    O_ETA_T,
    O_FN_CRIT,
    O_FT1,
    O_FT2,
    O_FT_DAMP1,
    O_FT_DAMP2,
    O_KT,
    O_U,
    O_W_SLIP,
)
from granflow.laws.mixing import series
from granflow.laws.plane import cap_plane
from granflow.plugin_api import FiniteFloat, PluginParams, SubModel, plane_vector

KT, CAP, X_GAMMA_T, INV_KT = range(4)
# what the Coulomb limit acts on, as packed in the coefficients (``cap_code``)
CAPS = {"spring": 0.0, "total": 1.0, "spring_keep_dashpot": 2.0}
CapKind = Literal["total", "spring", "spring_keep_dashpot"]
CAP_DESCRIPTION = ("what the Coulomb limit acts on: total (spring + dashpot, LAMMPS), spring "
                   "(PFC: dashpot off while sliding) or spring_keep_dashpot (the spring alone, "
                   "the dashpot kept on top while sliding)")


def cap_code(cap: str) -> float:
    """The packed coefficient of a ``cap`` option (``CAPS``)."""
    return CAPS[cap]


class LinearTangentialMaterial(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)
    kt: FiniteFloat = Field(ge=0, allow_inf_nan=False, description="particle tangential stiffness "
                      "(0: no shear spring, no friction)", json_schema_extra={"unit": "N/m"})


class LinearHistoryParams(PluginParams):
    kind: Literal["linear_history"] = "linear_history"
    cap: CapKind = Field("total", description=CAP_DESCRIPTION)
    x_gamma_t: FiniteFloat = Field(0.0, ge=0, allow_inf_nan=False,
                             description="tangential dashpot as a multiple of the normal one "
                             "(LAMMPS x_gamma_t)", json_schema_extra={"unit": "1"})


@njit
def coulomb_spring(g, out, h, kt, cap, x_gamma_t, inv_kt):
    """Shared by spring laws whose force history is h[0:2]: update, limit, book, output
    (cap: the packed ``cap`` option, ``CAPS``; inv_kt = 1/kt: multiplications instead of
    divisions on the hot path)."""
    dt = g[G_DT]
    v1 = g[G_VT1]
    v2 = g[G_VT2]
    out[O_KT] = kt
    if kt <= 0.0:
        h[0] = 0.0
        h[1] = 0.0
        return
    o1 = h[0]
    o2 = h[1]
    s1 = o1 - kt * v1 * dt
    s2 = o2 - kt * v2 * dt
    eta = out[O_ETA_T] + x_gamma_t * out[O_ETA_N]
    if out[O_BETA_T] != 0.0:
        eta += 2.0 * out[O_BETA_T] * math.sqrt(g[G_M_EFF] * kt)
    d1 = -eta * v1
    d2 = -eta * v2
    fmax = g[G_MU] * max(out[O_FN_CRIT], 0.0)
    if cap == 1.0:  # total
        t1, t2, capped = cap_plane(s1 + d1, s2 + d2, fmax)
        n1 = t1 - d1 if capped else s1
        n2 = t2 - d2 if capped else s2
    else:
        n1, n2, capped = cap_plane(s1, s2, fmax)
        if capped and cap == 0.0:  # spring: the dashpot off while sliding
            d1 = 0.0
            d2 = 0.0
    if capped:
        out[O_W_SLIP] += 0.5 * ((s1 - n1) * (o1 + n1) + (s2 - n2) * (o2 + n2)) * inv_kt
    h[0] = n1
    h[1] = n2
    out[O_FT1] = n1 + d1
    out[O_FT2] = n2 + d2
    out[O_FT_DAMP1] = d1
    out[O_FT_DAMP2] = d2
    out[O_ETA_T] = eta
    out[O_U] += 0.5 * (n1 * n1 + n2 * n2) * inv_kt


@njit
def kernel(g, c, h, out):
    coulomb_spring(g, out, h, c[KT], c[CAP], c[X_GAMMA_T], c[INV_KT])


class LinearHistory(SubModel):
    """Incremental linear shear spring, Coulomb-limited (LAMMPS linear_history, PFC)."""

    slot = "tangential"
    name = "linear_history"
    abi_version = ABI_VERSION
    Params = LinearHistoryParams
    MaterialParams = LinearTangentialMaterial
    history = plane_vector("fs", "shear spring force on i", "N")
    kernel = kernel
    references = ("Cundall & Strack 1979, Geotechnique 29(1) 47-65",)

    @classmethod
    def pack(cls, params, mat_i, mat_j, wall):
        kt = series(mat_i.kt, mat_j.kt)
        return np.array([kt, cap_code(params.cap), params.x_gamma_t,
                         1.0 / kt if kt > 0 else 0.0])

    @classmethod
    def timestep_hint(cls, coeff, m_eff, r_eff):
        return 0.05 * math.pi * math.sqrt(m_eff / coeff[KT]) if coeff[KT] > 0 else None
