"""Energy bookkeeping for normal laws that dissipate without a dashpot (hysteretic, plastic).

The engine's energy balance (granflow/engine/step.py, energy_pass) knows the strain energy a contact model
reports and the dissipation of slip, dashpots and local damping. A hysteretic normal law loses
energy on its loading branch, and the plugin contract has no channel for that loss. The models
built on this helper therefore book it themselves, per step, as

    D_n = 1/2 (f_{n-1} + f_n) (delta_n - delta_{n-1}) - (U_n - U_{n-1})

(trapezoidal work of the normal force minus the change of the reported strain energy U), and
hand it to the engine through the ``slip`` return value of their tangential law (see
``take``). The trapezoid matches the engine's time-centred work accounting, so the balance
closes to second order in dt on every smooth branch, exactly as for a Hooke spring. A fresh
contact (previous overlap 0, the history's initial value) starts from the force ``f_entry``
the law has at delta = 0+.

U is the energy the contact gives back when it is unloaded along its current elastic path to
separation at delta = 0 (so U = 0 at separation; U may be negative where the path pulls).
"""
from __future__ import annotations

from numba import njit

from granflow.laws.shear_spring import incremental_coulomb
from granflow.plugin_api.kinds import HistoryField

# history columns of the models built on this helper (the first six, in this order)
H_FS, H_DMAX, H_DPREV, H_FPREV, H_UPREV, H_DISS = range(6)


def history_fields(delta_max_description: str) -> tuple[HistoryField, ...]:
    """The history layout shared by these models: shear force, largest overlap, and the
    previous step's overlap, force and strain energy plus this step's loss (bookkeeping)."""
    return (
        HistoryField("fs", "shear spring force along the tangent", "N", kind="tangential"),
        HistoryField("delta_max", delta_max_description, "m"),
        HistoryField("delta_prev", "overlap at the previous step (energy bookkeeping)", "m"),
        HistoryField("f_prev", "normal force at the previous step (energy bookkeeping)", "N"),
        HistoryField("u_prev", "strain energy at the previous step (energy bookkeeping)", "J"),
        HistoryField("dissipated", "normal-law dissipation of this step, consumed by the "
                     "tangential law", "J"),
    )


@njit
def coulomb_with_losses(vt, dt, ks, mu, fn_friction, fn_damp, ft_damp, h, with_dashpot,
                        damp_while_sliding):
    """The incremental Coulomb shear spring (column H_FS), its slip plus the normal law's loss
    booked in column H_DISS returned as the step's dissipation."""
    fn_limit = fn_friction + fn_damp if with_dashpot else fn_friction
    ft, ftd, u, slip = incremental_coulomb(vt, dt, ks, mu, fn_limit, ft_damp, h, H_FS,
                                           damp_while_sliding)
    return ft, ftd, u, slip + take(h, H_DISS)


@njit
def book(delta, f, u, f_entry, h, col_prev_delta, col_prev_f, col_prev_u, col_diss):
    """Store this step's dissipation (J) in ``h[col_diss]`` and remember (delta, f, u)."""
    d_prev = h[col_prev_delta]
    if d_prev == 0.0:
        f_prev = f_entry
        u_prev = 0.0
    else:
        f_prev = h[col_prev_f]
        u_prev = h[col_prev_u]
    h[col_diss] = 0.5 * (f_prev + f) * (delta - d_prev) - (u - u_prev)
    h[col_prev_delta] = delta
    h[col_prev_f] = f
    h[col_prev_u] = u


@njit
def take(h, col_diss):
    """The dissipation booked by ``book`` in this step (J); clears it."""
    d = h[col_diss]
    h[col_diss] = 0.0
    return d
