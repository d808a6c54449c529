"""Small numpy-only statistics helpers for the shear-test analysis.

Least squares with parameter covariance, Student-t quantiles (scipy when installed, otherwise a
Cornish-Fisher expansion), a bracketing scalar minimiser and bisection.
"""
from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class LineFit:
    """y = intercept + slope * x by ordinary least squares, with parameter covariance."""

    intercept: float
    slope: float
    cov: np.ndarray  # 2x2 covariance of (intercept, slope); NaN when n <= 2
    n: int
    sse: float

    @property
    def dof(self) -> int:
        return self.n - 2


def fit_line(x: np.ndarray, y: np.ndarray) -> LineFit:
    """Ordinary least-squares line; covariance s^2 (X^T X)^-1 with s^2 = SSE / (n - 2)."""
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    X = np.column_stack([np.ones_like(x), x])
    coef, *_ = np.linalg.lstsq(X, y, rcond=None)
    resid = y - X @ coef
    sse = float(resid @ resid)
    n = x.size
    if n > 2:
        cov = sse / (n - 2) * np.linalg.inv(X.T @ X)
    else:
        cov = np.full((2, 2), np.nan)
    return LineFit(float(coef[0]), float(coef[1]), cov, n, sse)


def t_quantile(p: float, dof: int) -> float:
    """Quantile of Student's t distribution (two-sided 95 % CI: p = 0.975).

    Uses scipy.stats when available; otherwise the Cornish-Fisher expansion about the normal
    quantile (error below 1e-3 for dof >= 5, about 1 % at dof = 3).
    """
    if dof <= 0:
        return math.nan
    try:
        from scipy import stats
    except ImportError:
        return _t_quantile_expansion(p, dof)
    return float(stats.t.ppf(p, dof))


def _normal_quantile(p: float) -> float:
    """Inverse standard normal CDF (Acklam's rational approximation, |error| < 1.2e-9)."""
    a = (-3.969683028665376e01, 2.209460984245205e02, -2.759285104469687e02,
         1.383577518672690e02, -3.066479806614716e01, 2.506628277459239e00)
    b = (-5.447609879822406e01, 1.615858368580409e02, -1.556989798598866e02,
         6.680131188771972e01, -1.328068155288572e01)
    c = (-7.784894002430293e-03, -3.223964580411365e-01, -2.400758277161838e00,
         -2.549732539343734e00, 4.374664141464968e00, 2.938163982698783e00)
    d = (7.784695709041462e-03, 3.224671290700398e-01, 2.445134137142996e00,
         3.754408661907416e00)
    if not 0.0 < p < 1.0:
        raise ValueError("p must be in (0, 1)")
    lo = 0.02425
    if p < lo:
        q = math.sqrt(-2 * math.log(p))
        return (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) / (
            (((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1)
    if p > 1 - lo:
        return -_normal_quantile(1 - p)
    q = p - 0.5
    r = q * q
    return (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * q / (
        ((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1)


def _t_quantile_expansion(p: float, dof: int) -> float:
    z = _normal_quantile(p)
    v = float(dof)
    return (
        z
        + (z**3 + z) / (4 * v)
        + (5 * z**5 + 16 * z**3 + 3 * z) / (96 * v**2)
        + (3 * z**7 + 19 * z**5 + 17 * z**3 - 15 * z) / (384 * v**3)
        + (79 * z**9 + 776 * z**7 + 1482 * z**5 - 1920 * z**3 - 945 * z) / (92160 * v**4)
    )


def minimize_scalar(
    f: Callable[[float], float], lo: float, hi: float, n_grid: int = 200, tol: float = 1e-10
) -> tuple[float, bool]:
    """Minimise f on [lo, hi]: grid search, then golden-section refinement around the best node.

    Returns (x_min, at_bound) where at_bound says the minimum sits on the interval's edge.
    """
    xs = np.linspace(lo, hi, n_grid)
    fs = np.array([f(x) for x in xs])
    fs = np.where(np.isfinite(fs), fs, np.inf)
    k = int(np.argmin(fs))
    a = xs[max(k - 1, 0)]
    b = xs[min(k + 1, n_grid - 1)]
    invphi = (math.sqrt(5) - 1) / 2
    c = b - invphi * (b - a)
    d = a + invphi * (b - a)
    fc, fd = f(c), f(d)
    while abs(b - a) > tol * (1 + abs(a) + abs(b)):
        if fc < fd:
            b, d, fd = d, c, fc
            c = b - invphi * (b - a)
            fc = f(c)
        else:
            a, c, fc = c, d, fd
            d = a + invphi * (b - a)
            fd = f(d)
    x = (a + b) / 2
    step = (hi - lo) / (n_grid - 1)
    at_bound = x - lo < 0.5 * step or hi - x < 0.5 * step
    return float(x), bool(at_bound)


def bisect(f: Callable[[float], float], lo: float, hi: float, tol: float = 1e-13) -> float:
    """Root of f in [lo, hi] (f(lo) and f(hi) of opposite sign) by bisection."""
    flo = f(lo)
    fhi = f(hi)
    if flo == 0:
        return lo
    if fhi == 0:
        return hi
    if np.sign(flo) == np.sign(fhi):
        raise ArithmeticError("root not bracketed")
    for _ in range(300):
        mid = 0.5 * (lo + hi)
        fm = f(mid)
        if fm == 0 or (hi - lo) < tol * (1 + abs(mid)):
            return mid
        if np.sign(fm) == np.sign(flo):
            lo, flo = mid, fm
        else:
            hi = mid
    return 0.5 * (lo + hi)
