"""Closed-form results the engine is checked against (PHYSICS.md).

All functions are plain Python on floats, SI units.
"""
from __future__ import annotations

import math


def series(a: float, b: float) -> float:
    """Springs in series (N/m)."""
    return a * b / (a + b)


def reduced_mass(m1: float, m2: float) -> float:
    """m1 m2 / (m1 + m2) (kg)."""
    return m1 * m2 / (m1 + m2)


def sphere_mass(radius: float, density: float) -> float:
    """4/3 pi R^3 rho (kg): PFC2D's default mass of a disk."""
    return 4.0 / 3.0 * math.pi * radius**3 * density


def _oscillator(k: float, m: float, beta: float) -> tuple[float, float]:
    omega0 = math.sqrt(k / m)
    eta = beta * omega0  # gamma / (2 m) with gamma = 2 beta sqrt(m k)
    if beta >= 1.0:
        raise ValueError(f"damping ratio {beta} >= 1: the contact is overdamped, no closed form")
    return eta, math.sqrt(omega0**2 - eta**2)


def hooke_dashpot_collision(k: float, m: float, beta: float, tension: bool) -> dict[str, float]:
    """Central collision of a linear spring k (N/m) with a normal dashpot of critical ratio beta,
    reduced mass m (kg). Returns e_n and t_c (s): with tension the overlap lasts pi/omega;
    without tension the force ends when k*delta + gamma*ddelta = 0 (PHYSICS.md), at t_f."""
    eta, omega = _oscillator(k, m, beta)
    if tension:
        return {"e_n": math.exp(-math.pi * eta / omega), "t_c": math.pi / omega}
    t_f = (math.pi - math.atan2(2.0 * eta * omega, omega**2 - eta**2)) / omega
    # delta(t) = v0/omega e^{-eta t} sin(omega t); e_n = -ddelta(t_f)/v0
    e_n = -math.exp(-eta * t_f) * (math.cos(omega * t_f) - eta / omega * math.sin(omega * t_f))
    return {"e_n": e_n, "t_c": t_f}


def hooke_contact_time(k: float, m: float) -> float:
    """Undamped linear contact duration pi sqrt(m/k) (s)."""
    return math.pi * math.sqrt(m / k)


def critical_timestep(m_min: float, k_particle: float) -> float:
    """PFC's t_crit = sqrt(m_min / k) with the particle (not the contact) stiffness (s)."""
    return math.sqrt(m_min / k_particle)
