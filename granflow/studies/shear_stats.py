"""Small statistics helpers for the shear-test analysis.

Least squares with parameter covariance, Student-t quantiles (scipy.stats, a runtime
dependency: the confidence intervals do not depend on what else is installed), a bracketing
scalar minimiser and bisection.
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
    """Quantile of Student's t distribution (two-sided 95 % CI: p = 0.975), from scipy.stats;
    nan for dof <= 0."""
    if dof <= 0:
        return math.nan
    from scipy import stats  # imported here: scipy.stats takes a while to import

    return float(stats.t.ppf(p, dof))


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
