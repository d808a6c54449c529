"""Parameter checks shared by the built-in wall drivers."""
from __future__ import annotations

import math


def check_direction_and_window(p) -> None:
    """A driver's ``direction`` must not be zero and its ``stop`` must follow its ``start``."""
    if math.hypot(*p.direction) == 0.0:
        raise ValueError("direction must not be the zero vector")
    if p.stop is not None and p.stop <= p.start:
        raise ValueError(f"stop ({p.stop}) must be after start ({p.start})")


def window_jumps(p) -> tuple[float, ...]:
    """The times a driver active on [start, stop) may jump in velocity."""
    return (p.start,) if p.stop is None else (p.start, p.stop)


def unit_direction(p) -> tuple[float, float]:
    """A driver's ``direction``, normalised."""
    norm = math.hypot(*p.direction)
    return p.direction[0] / norm, p.direction[1] / norm
