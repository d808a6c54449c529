"""Mixing rules of elastic constants for Hertz-Mindlin contacts (LAMMPS hertz/material)."""
from __future__ import annotations


def effective_youngs(e1: float, nu1: float, e2: float, nu2: float) -> float:
    """E* with 1/E* = (1 - nu1^2)/E1 + (1 - nu2^2)/E2 (Pa)."""
    return 1.0 / ((1.0 - nu1 * nu1) / e1 + (1.0 - nu2 * nu2) / e2)


def effective_shear(e1: float, nu1: float, e2: float, nu2: float) -> float:
    """G* with 1/G* = 2 (2 - nu1)(1 + nu1)/E1 + 2 (2 - nu2)(1 + nu2)/E2 (Pa)."""
    return 1.0 / (2.0 * (2.0 - nu1) * (1.0 + nu1) / e1 + 2.0 * (2.0 - nu2) * (1.0 + nu2) / e2)
