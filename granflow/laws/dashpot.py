"""njit helpers shared by the damping slots."""
from __future__ import annotations

from numba import njit


@njit
def no_tension(fn, fd):
    """The dashpot force allowed when the total normal force may not pull (PFC ``notension``,
    LAMMPS ``limit_damping``): fn + fd is clipped at 0, and a cohesive pull (fn < 0) is not
    deepened by the dashpot either. fn: elastic normal force (N), fd: proposed dashpot (N)."""
    floor = min(fn, 0.0)
    if fn + fd < floor:
        return floor - fn
    return fd
