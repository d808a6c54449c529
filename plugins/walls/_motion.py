"""Parameter checks shared by the built-in wall drivers."""
from __future__ import annotations

import math


def check_direction_and_window(p) -> None:
    """A driver's ``direction`` must not be zero and its ``stop`` must follow its ``start``."""
    if math.hypot(*p.direction) == 0.0 or not all(map(math.isfinite, p.direction)):
        raise ValueError("direction must not be the zero vector")
    if p.stop is not None and p.stop <= p.start:
        raise ValueError(f"stop ({p.stop}) must be after start ({p.start})")


def window_jumps(p) -> tuple[float, ...]:
    """The times a driver active on [start, stop) may jump in velocity."""
    return (p.start,) if p.stop is None else (p.start, p.stop)


def unit_direction(p) -> tuple[float, float, float]:
    """A driver's ``direction`` (2 or 3 components; a 2-vector lies in the x-y plane),
    normalised, as a 3-vector."""
    d = tuple(p.direction) + (0.0,) * (3 - len(p.direction))
    norm = math.hypot(*d)
    return d[0] / norm, d[1] / norm, d[2] / norm
