"""No-op kernels that fill an empty slot (and an unused particle-damping place) of a fused
cycle; numba inlines them away."""
from __future__ import annotations

from numba import njit


@njit
def kernel(g, c, h, out):
    pass


@njit
def particle_damping(f, v, c):
    return 0.0


@njit
def driver(t, c):
    return 0.0, 0.0, 0.0
