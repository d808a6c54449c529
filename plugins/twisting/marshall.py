"""Twisting resistance derived from the tangential slot (Marshall 2009; LAMMPS ``twisting
marshall``).

    k_tw = 0.5 k_t a^2,  gamma_tw = 0.5 eta_t a^2,  mu_tw = 2/3 a mu

k_t, eta_t: the tangential slot's stiffness and dashpot at this step; a the contact radius
(from the normal slot, or sqrt(R_eff delta)); then the spring-dashpot-slider of ``sds``.
docs/physics.md.
"""
from __future__ import annotations

from typing import Literal

from granflow_plugins.rolling.sds import twist_or_roll
from numba import njit

from granflow.abi import (
    ABI_VERSION,
    G_A,
    G_DT,
    G_MU,
    G_WN,
    O_ETA_T,
    O_FN_CRIT,
    O_KT,
    O_MN,
    O_U,
    O_W_DAMP,
    O_W_SLIP,
)
from granflow.plugin_api import HistoryColumn, PluginParams, SubModel


class MarshallParams(PluginParams):
    kind: Literal["marshall"] = "marshall"


@njit
def kernel(g, c, h, out):
    a = g[G_A]
    k = 0.5 * out[O_KT] * a * a
    if k <= 0.0:
        h[0] = 0.0
        return
    theta, m, u, slip, loss = twist_or_roll(h[0], g[G_WN], k, 0.5 * out[O_ETA_T] * a * a,
                                            2.0 / 3.0 * a * g[G_MU] * max(out[O_FN_CRIT], 0.0),
                                            g[G_DT])
    h[0] = theta
    out[O_MN] = m
    out[O_U] += u
    out[O_W_SLIP] += slip
    out[O_W_DAMP] += loss


class Marshall(SubModel):
    """Twisting spring, dashpot and slider from the tangential law (Marshall 2009)."""

    slot = "twisting"
    name = "marshall"
    abi_version = ABI_VERSION
    Params = MarshallParams
    history = (HistoryColumn("theta_n", "relative twist of i about n", "rad"),)
    requires = frozenset({"contact_radius"})
    kernel = kernel
    references = ("Marshall 2009, J. Comput. Phys. 228 1541-1561",)
