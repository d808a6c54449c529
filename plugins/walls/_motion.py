"""Parameter checks shared by the built-in wall drivers."""
from __future__ import annotations

import math


def check_direction_and_window(p) -> None:
    """A driver's ``direction`` must not be zero and its ``stop`` must follow its ``start``."""
    if math.hypot(*p.direction) == 0.0:
        raise ValueError("direction must not be the zero vector")
    if p.stop is not None and p.stop <= p.start:
        raise ValueError(f"stop ({p.stop}) must be after start ({p.start})")
