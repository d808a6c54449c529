"""PFC's simplified Hertz normal law (the normal half of PFC's Hertz-Mindlin model, thesis
Eq. 4.13), for configs that reproduce PFC or the thesis; ``hertz`` is the classical law with E*.

    f_n = A delta^(3/2),  A = 2 <G> sqrt(2 R~) / (3 (1 - <nu>))     (no tension)
    k_n = d f_n / d delta = 3/2 A sqrt(delta)    (the tangent: what dashpots are scaled with)

<G>, <nu>: the means of the two materials' ``shear_modulus`` and ``poisson_ratio``; a wall
pairs with the ball's own (``wall_properties: ball``, PFC: the rigid wall acts as a second
ball of the same material) or with the mean of ball and wall material (``mean``). R~ = 2 R_i
R_j / (R_i + R_j) (ball-wall: R_ball). Stored energy 2/5 f_n delta. The shear half is the
tangential slot ``hertz_pfc`` (plugins/tangential/hertz_pfc.py), which reads the same
materials. Units: Pa, m, N. docs/physics.md.
"""
from __future__ import annotations

import math
from typing import Literal

import numpy as np
from numba import njit
from pydantic import BaseModel, ConfigDict, Field

from granflow.abi import ABI_VERSION, G_DELTA, G_R_EFF, O_FN, O_KN, O_U
from granflow.plugin_api import FiniteFloat, PluginParams, SubModel

G, NU, RFAC = range(3)


class PfcHertzMaterial(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)
    shear_modulus: FiniteFloat = Field(gt=0, description="shear modulus G",
                                       json_schema_extra={"unit": "Pa"})
    poisson_ratio: FiniteFloat = Field(ge=0, lt=0.5, description="Poisson's ratio nu",
                                       json_schema_extra={"unit": "1"})
    kn_dt: FiniteFloat | None = Field(
        None, gt=0, description="particle stiffness for PFC's automatic t_crit = sqrt(m/k) only "
        "(Hertz has no fixed stiffness: give the tangent stiffness 3/2 K_n at the largest "
        "expected overlap); default: that of R~ = 1 m at delta = 1e-3 R~, conservative for "
        "smaller particles; the slot engine's dt: auto uses the time-step hints instead",
        json_schema_extra={"unit": "N/m"})


class PfcHertzNormalParams(PluginParams):
    kind: Literal["hertz_pfc"] = "hertz_pfc"
    wall_properties: Literal["ball", "mean"] = Field(
        "ball", description="ball-wall G and nu: the ball's (PFC: rigid wall) or the mean of "
        "ball and wall material")


def pfc_pair(params, mat_i, mat_j, wall: bool) -> np.ndarray:
    """(<G>, <nu>, R~ / r_eff) of a material pair (shared with the tangential half)."""
    if wall and params.wall_properties == "ball":
        g, nu = mat_i.shear_modulus, mat_i.poisson_ratio
    else:
        g = 0.5 * (mat_i.shear_modulus + mat_j.shear_modulus)
        nu = 0.5 * (mat_i.poisson_ratio + mat_j.poisson_ratio)
    # the engine's r_eff is R_i R_j / (R_i + R_j) (ball-wall: R_ball): R~ = 2 r_eff (1 r_eff)
    return np.array([g, nu, 1.0 if wall else 2.0])


@njit
def kernel(g, c, h, out):
    d = g[G_DELTA]
    if d <= 0.0:
        return
    rt = c[RFAC] * g[G_R_EFF]
    a = 2.0 * c[G] * math.sqrt(2.0 * rt) / (3.0 * (1.0 - c[NU]))
    sq = math.sqrt(d)
    fn = a * d * sq
    out[O_FN] = fn
    out[O_KN] = 1.5 * a * sq
    out[O_U] += 0.4 * fn * d


class PfcHertzNormal(SubModel):
    """PFC's simplified Hertz normal spring (mean G and nu of the two materials)."""

    slot = "normal"
    name = "hertz_pfc"
    abi_version = ABI_VERSION
    Params = PfcHertzNormalParams
    MaterialParams = PfcHertzMaterial
    kernel = kernel
    flags = frozenset({"elastic"})
    references = ("ITASCA PFC2D 3.1 manual, Hertz-Mindlin contact model",
                  "Mindlin & Deresiewicz 1953, J. Appl. Mech. 20 327-344")
    examples = ({"materials": [{"shear_modulus": 1e8, "poisson_ratio": 0.3}], "params": {}},)

    @classmethod
    def pack(cls, params, mat_i, mat_j, wall):
        return pfc_pair(params, mat_i, mat_j, wall)

    @classmethod
    def timestep_hint(cls, coeff, m_eff, r_eff):
        # t_c / 20 at an impact speed of 10 m/s, as the classical hertz slot
        return cls.analytic_collision(coeff, m_eff, r_eff, 10.0)["t_c"] / 20.0

    @classmethod
    def analytic_collision(cls, coeff, m_eff, r_eff, speed):
        rt = coeff[RFAC] * r_eff
        a = 2.0 * coeff[G] * math.sqrt(2.0 * rt) / (3.0 * (1.0 - coeff[NU]))
        d_max = (1.25 * m_eff * speed * speed / a) ** 0.4
        shape = 0.8 * math.gamma(0.4) * math.gamma(0.5) / math.gamma(0.9)
        return {"e_n": 1.0, "t_c": shape * d_max / speed, "delta_max": d_max, "rtol": 0.005}
