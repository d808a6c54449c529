"""Combination rules for particle properties (PFC conventions by default)."""
from __future__ import annotations

import math


def series(a: float, b: float) -> float:
    """Two springs in series, a*b/(a+b) (PFC's linear contact stiffness); 0 if either is 0."""
    return 0.0 if a <= 0.0 or b <= 0.0 else a * b / (a + b)


def combine_friction(rule: str, a: float, b: float) -> float:
    """Contact friction coefficient from two surfaces' coefficients."""
    if rule == "min":
        return min(a, b)
    if rule == "harmonic":
        return 0.0 if a <= 0.0 or b <= 0.0 else 2.0 * a * b / (a + b)
    if rule == "geometric":
        return math.sqrt(a * b)
    raise ValueError(f"unknown friction rule '{rule}' (allowed: min, harmonic, geometric)")
