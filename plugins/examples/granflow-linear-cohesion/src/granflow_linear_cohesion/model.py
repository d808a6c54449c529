"""Linear spring with linear-decay cohesion (a simple conservative adhesive contact), as a
normal-slot sub-model written once against granflow's ABI (``granflow.abi``): it runs
unchanged in 2D and in 3D with any damping, tangential, rolling or twisting sub-model beside
it (the examples use ``linear_history``, PFC's shear spring with a Coulomb slider).

Normal force (delta: overlap, m; f_n > 0 pushes apart), pull-off force f0 (N), cohesion range
d_c (m):

    delta >= 0:          f_n = k_n delta - f0
    -d_c < delta < 0:    f_n = -f0 (1 + delta / d_c)      (attraction fading to 0 at -d_c)
    delta <= -d_c:       f_n = 0

The Coulomb limits of the later slots use k_n delta while touching and nothing across the gap
(this slot sets F_n,crit itself: ``provides = {"fn_crit"}``). Stored energy: the potential
U(delta) = integral of f_n from -d_c, zero at -d_c: -f0 (delta + d_c)^2 / (2 d_c) in the
cohesive gap, k_n delta^2 / 2 - f0 delta - f0 d_c / 2 in contact. So the law is elastic: a
frictionless head-on collision has restitution 1 (velocities taken outside the range). In
it the pair is pulled across the gap (relative coordinate s = delta + d_c grows as
sinh(kappa t)), reaches touching at v1, then oscillates about delta_eq = f0 / k_n, and leaves
the same way (``head_on``): the contact, from entering the range to leaving it, lasts

    t_c = 2 asinh(kappa d_c / v0) / kappa + (pi + 2 phi) / w,
    kappa = sqrt(f0 / (m d_c)),  w = sqrt(k_n / m),  v1 = sqrt(v0^2 + f0 d_c / m),
    phi = atan2(f0 / k_n, v1 / w)

(m the reduced mass, v0 the approach speed; the second term is the time in overlap).
Mixing: k_n in series, f0 and d_c averaged
(ball-wall: with the wall's material). Units: N/m, N, m.
"""
from __future__ import annotations

import math
from typing import Literal

import numpy as np
from numba import njit
from pydantic import BaseModel, ConfigDict, Field

from granflow import abi
from granflow.laws.mixing import series
from granflow.plugin_api import FiniteFloat, PluginParams, SubModel

KN, F0, DC = range(3)


class CohesionMaterial(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)
    kn: FiniteFloat = Field(gt=0, description="particle normal stiffness", json_schema_extra={"unit": "N/m"})
    cohesion: FiniteFloat = Field(ge=0, description="pull-off force f0", json_schema_extra={"unit": "N"})
    range: FiniteFloat = Field(gt=0, description="cohesion range d_c beyond touching",
                         json_schema_extra={"unit": "m"})


class LinearCohesionParams(PluginParams):
    kind: Literal["linear_cohesion"] = "linear_cohesion"


@njit
def kernel(g, c, h, out):
    d = g[abi.G_DELTA]
    kn, f0, dc = c[KN], c[F0], c[DC]
    out[abi.O_KN] = kn
    if d >= 0.0:
        out[abi.O_FN] = kn * d - f0
        out[abi.O_FN_CRIT] = kn * d
        out[abi.O_U] += 0.5 * kn * d * d - f0 * d - 0.5 * f0 * dc
    elif d > -dc:
        s = d + dc
        out[abi.O_FN] = -f0 * s / dc
        out[abi.O_U] += -0.5 * f0 * s * s / dc


def head_on(kn: float, f0: float, dc: float, m: float, v0: float) -> dict[str, float]:
    """The frictionless head-on collision in closed form (reduced mass m, kg; approach speed
    v0, m/s, outside the range): restitution e_n, contact duration in the range t_c (s), the
    time in overlap t_overlap (s) and the largest overlap delta_max (m)."""
    w = math.sqrt(kn / m)
    v1 = math.sqrt(v0 * v0 + f0 * dc / m)
    x_eq = f0 / kn
    t_overlap = (math.pi + 2.0 * math.atan2(x_eq, v1 / w)) / w
    kappa = math.sqrt(f0 / (m * dc))
    t_gap = math.asinh(kappa * dc / v0) / kappa if kappa > 0.0 else dc / v0
    return {"e_n": 1.0, "t_c": 2.0 * t_gap + t_overlap, "t_overlap": t_overlap,
            "delta_max": x_eq + math.hypot(x_eq, v1 / w)}


class LinearCohesion(SubModel):
    """Linear spring with linear-decay cohesion (normal slot; conservative, adhesive)."""

    slot = "normal"
    name = "linear_cohesion"
    abi_version = 1  # the granflow.abi.ABI_VERSION this kernel was written against
    Params = LinearCohesionParams
    MaterialParams = CohesionMaterial
    kernel = kernel
    provides = frozenset({"fn_crit"})
    flags = frozenset({"cohesive", "elastic"})
    examples = ({"materials": [{"kn": 1e6, "cohesion": 2.0, "range": 1e-4},
                               {"kn": 1.5e6, "cohesion": 3.0, "range": 1.5e-4}]},)

    @classmethod
    def pack(cls, params, mat_i, mat_j, wall):
        return np.array([series(mat_i.kn, mat_j.kn), 0.5 * (mat_i.cohesion + mat_j.cohesion),
                         0.5 * (mat_i.range + mat_j.range)])

    @classmethod
    def interaction_range(cls, coeff):
        return float(coeff[DC])

    @classmethod
    def timestep_hint(cls, coeff, m_eff, r_eff):
        return 0.1 * math.pi * math.sqrt(m_eff / coeff[KN])
