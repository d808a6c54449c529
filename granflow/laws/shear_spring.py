"""The incremental linear shear spring with a Coulomb slider (PFC's tangential law).

Delta f_s = -k_s * v_t * dt accumulated in the contact history (stored as the component along
the contact tangent, so it turns with the contact frame in 2D), capped at mu * f_n. With
k_s = 0 the spring, and with it friction and the shear dashpot, never engages (thesis Fig. 48).
"""
from __future__ import annotations

import math

from numba import njit


@njit(cache=True)
def incremental_coulomb(vt, dt, ks, mu, fn_limit, ft_damp, h, col, damp_while_sliding):
    """Update the shear force stored in ``h[col]`` and return it.

    vt: tangential contact velocity (m/s); dt: time step (s); ks: shear stiffness (N/m);
    mu: friction coefficient; fn_limit: normal force the Coulomb limit is taken of (N);
    ft_damp: tangential dashpot force proposed by the damping schemes (N).
    Returns (ft, ft_damp_applied, spring energy (J), slip dissipation in this step (J)).
    """
    if ks <= 0.0:
        h[col] = 0.0
        return 0.0, 0.0, 0.0, 0.0
    fs = h[col] - ks * vt * dt
    fmax = mu * max(fn_limit, 0.0)
    slip = 0.0
    if abs(fs) > fmax:
        capped = math.copysign(fmax, fs)
        slip = fmax * abs(fs - capped) / ks  # force times plastic slip displacement
        fs = capped
        if not damp_while_sliding:
            ft_damp = 0.0
    h[col] = fs
    return fs, ft_damp, 0.5 * fs * fs / ks, slip
