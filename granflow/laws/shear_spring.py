"""The incremental linear shear spring with a Coulomb slider (PFC's tangential law).

Delta f_s = -k_s * v_t * dt accumulated in the contact history (stored as the component along
the contact tangent, so it turns with the contact frame in 2D), capped at mu * f_n. With
k_s = 0 the spring, and with it friction and the shear dashpot, never engages (thesis Fig. 48).
"""
from __future__ import annotations

import math

from numba import njit


@njit
def incremental_coulomb(vt, dt, ks, mu, fn_limit, ft_damp, h, col, damp_while_sliding):
    """Update the shear force stored in ``h[col]`` and return it.

    vt: tangential contact velocity (m/s); dt: time step (s); ks: shear stiffness (N/m);
    mu: friction coefficient; fn_limit: normal force the Coulomb limit is taken of (N);
    ft_damp: tangential dashpot force proposed by the damping schemes (N).
    Returns (ft, ft_damp_applied, spring energy (J), slip dissipation in this step (J)). The
    dissipation is the plastic displacement times the mean of the old and new shear force, the
    trapezoidal rule that matches the engine's time-centred work accounting.
    """
    if ks <= 0.0:
        h[col] = 0.0
        return 0.0, 0.0, 0.0, 0.0
    fs_old = h[col]
    fs = fs_old - ks * vt * dt
    fmax = mu * max(fn_limit, 0.0)
    slip = 0.0
    if abs(fs) > fmax:
        capped = math.copysign(fmax, fs)
        # plastic slip (capped - trial)/ks times the step's mean shear force: with the elastic
        # energy fs^2/(2 ks) this closes the energy balance to second order in dt
        slip = -(capped - fs) / ks * 0.5 * (fs_old + capped)
        fs = capped
        if not damp_while_sliding:
            ft_damp = 0.0
    h[col] = fs
    return fs, ft_damp, 0.5 * fs * fs / ks, slip
