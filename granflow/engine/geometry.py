"""Contact geometry helpers (njit): point-segment distance for ball-wall contacts."""
from __future__ import annotations

from numba import njit


@njit(inline="always")
def closest_on_segment(px, py, ax, ay, bx, by):
    """Closest point (m) of segment a-b to point p: returns (cx, cy)."""
    ex = bx - ax
    ey = by - ay
    s = ((px - ax) * ex + (py - ay) * ey) / (ex * ex + ey * ey)
    if s < 0.0:
        s = 0.0
    elif s > 1.0:
        s = 1.0
    return ax + s * ex, ay + s * ey
