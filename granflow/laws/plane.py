"""njit helpers for contact-plane vectors given as (t1, t2) components (see granflow.abi)."""
from __future__ import annotations

import math

from numba import njit


@njit
def cap_plane(f1, f2, fmax):
    """Scale the plane vector (f1, f2) down to length ``fmax`` (>= 0) if it is longer.

    Returns (f1, f2, capped). A vector along t1 only (every 2D contact) is capped exactly,
    with copysign, so 2D results do not pick up a rounding step from the rescaling.
    """
    if f2 == 0.0:
        if abs(f1) > fmax:
            return math.copysign(fmax, f1), 0.0, True
        return f1, 0.0, False
    mag2 = f1 * f1 + f2 * f2
    if mag2 > fmax * fmax:  # the square root only when the limit is reached
        s = fmax / math.sqrt(mag2)
        return f1 * s, f2 * s, True
    return f1, f2, False
