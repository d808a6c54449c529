"""Several contact dashpots summed, in order (the whole-law ``damping:`` list as one slot).

Each term is a ``viscous`` dashpot (critical ratios, PFC) or a ``mass_viscous`` one (rates per
unit mass, LAMMPS):

    viscous:       eta_n,k = 2 beta_n sqrt(m_eff k_n),  its shear ratio beta_t added to the
                   tangential slot's 2 beta_t sqrt(m_eff k_t)
    mass_viscous:  eta_n,k = m_eff gamma_n,             eta_t,k = m_eff gamma_t
    f_n,damp = sum_k f_k,  f_k = eta_n,k v_n, clipped by term k's ``notension`` against the
               elastic force plus the terms before it (as the whole-law engine sums its list)

k_n is the normal slot's current stiffness, v_n the approach speed. The short form's preset
(``granflow.config.presets``) gives a config with two contact-scope dampings this slot; one
dashpot is better written as ``viscous`` or ``mass_viscous``. Units: N, N s/m, 1/s.
docs/physics.md.
"""
from __future__ import annotations

import math
from typing import Literal

import numpy as np
from numba import njit
from pydantic import Field

from granflow.abi import (
    ABI_VERSION,
    G_M_EFF,
    G_VN,
    O_BETA_T,
    O_ETA_N,
    O_ETA_T,
    O_FN,
    O_FN_DAMP,
    O_KN,
)
from granflow.laws.dashpot import no_tension
from granflow.plugin_api import FiniteFloat, PluginParams, SubModel

# term kinds as packed; each term packs (kind, normal rate, tangential rate, notension)
TERM_KINDS = {"viscous": 0.0, "mass_viscous": 1.0}
TERM_WIDTH = 4


class DashpotTerm(PluginParams):
    kind: Literal["viscous", "mass_viscous"] = Field(
        description="viscous: critical damping ratios (PFC); mass_viscous: rates per unit mass "
        "(LAMMPS)")
    normal: FiniteFloat = Field(0.0, ge=0, allow_inf_nan=False,
                                description="beta_n (viscous, 1) or gamma_n (mass_viscous, 1/s)",
                                json_schema_extra={"unit": "1 or 1/s"})
    tangential: FiniteFloat = Field(0.0, ge=0, allow_inf_nan=False,
                                    description="beta_t (viscous, 1) or gamma_t (mass_viscous, "
                                    "1/s)", json_schema_extra={"unit": "1 or 1/s"})
    notension: bool = Field(False, description="clip this term so that the normal force so far "
                            "(elastic plus the terms before it) does not pull")


class DashpotsParams(PluginParams):
    kind: Literal["dashpots"] = "dashpots"
    terms: list[DashpotTerm] = Field(min_length=1, max_length=4,
                                     description="the dashpots, summed in this order")


@njit
def kernel(g, c, h, out):
    m = g[G_M_EFF]
    vn = g[G_VN]
    fn = out[O_FN]
    fd = 0.0
    eta_n = 0.0
    eta_t = 0.0
    beta_t = 0.0
    for k in range(int(c[0])):
        o = 1 + k * TERM_WIDTH
        if c[o] == 0.0:  # viscous
            eta = 2.0 * c[o + 1] * math.sqrt(m * out[O_KN])
            beta_t += c[o + 2]
        else:
            eta = m * c[o + 1]
            eta_t += m * c[o + 2]
        f = eta * vn
        if c[o + 3] != 0.0:
            f = no_tension(fn + fd, f)
        fd += f
        eta_n += eta
    out[O_FN_DAMP] = fd
    out[O_ETA_N] = eta_n
    out[O_ETA_T] = eta_t
    out[O_BETA_T] = beta_t


class Dashpots(SubModel):
    """Contact dashpots summed in order (the short form's several contact-scope dampings)."""

    slot = "damping"
    name = "dashpots"
    abi_version = ABI_VERSION
    Params = DashpotsParams
    kernel = kernel
    references = ("Itasca PFC2D 3.1 manual, contact damping",
                  "LAMMPS pair_style gran/hooke/history documentation")
    examples = ({"params": {"terms": [{"kind": "viscous", "normal": 0.2, "tangential": 0.1},
                                      {"kind": "mass_viscous", "normal": 50.0,
                                       "tangential": 20.0, "notension": True}]}},)

    @classmethod
    def pack(cls, params, mat_i, mat_j, wall):
        terms = [[TERM_KINDS[t.kind], t.normal, t.tangential, float(t.notension)]
                 for t in params.terms]
        return np.array([float(len(terms))] + [x for t in terms for x in t])
