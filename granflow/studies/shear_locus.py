"""Yield loci and Mohr circles of a Jenike shear test (thesis Sec. 3.1.2-3.1.3).

Stresses in kPa, angles in radians.  A yield locus tau(sigma) is fitted to the shear points of
one pre-shear state; then

* the Mohr circle through the origin tangent to the locus gives the unconfined yield strength
  sigma_c (its diameter);
* the Mohr circle through the pre-shear point (sigma_pre, tau_pre) tangent to the locus gives the
  major and minor consolidation stresses sigma_1, sigma_2 with centre sigma_M = (sigma_1 +
  sigma_2)/2 and radius sigma_R = (sigma_1 - sigma_2)/2 (Eqs. 3.1-3.2).  Of the two such circles
  the one touching the locus at or left of the pre-shear point is taken -- the yield locus ends at
  the pre-shear point (ASTM D6128, Schulze);
* phi_e from sin phi_e = (sigma_1 - sigma_2)/(sigma_1 + sigma_2) (Eq. 3.4), ff_c = sigma_1/sigma_c
  (Eq. 3.5) with the flowability classes of thesis Table 1, tau_c = tau(0), phi_i the locus slope
  angle (for a curved locus: at the point where the consolidation circle touches it).

Fitting methods (``METHODS``):

``linear`` (default)
    ordinary least squares of tau on sigma over all shear points (repeats as separate points).
``linear-preshear``
    the same, with the mean pre-shear point added as one more point (the locus forced towards its
    end point).
``warren-spring``
    the curved Warren Spring locus (tau/C)^n = sigma/T + 1 with cohesion C, tensile strength T
    and shape index 1 <= n <= 3, least squares in tau; n = 1 is the straight line.

Standard uncertainties (1 sigma) follow by linear error propagation from the fit covariance
(residual scatter of the shear points) and the standard error of the mean pre-shear point (scatter
of the repeated pre-shear readings).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from granflow.studies.shear_data import ShearDataError, YieldLocusData
from granflow.studies.shear_stats import bisect, fit_line, minimize_scalar

METHODS = ("linear", "linear-preshear", "warren-spring")

# Thesis Table 1 (flow index ff_c, lower bound inclusive).  The table's top class is printed as
# 10-100; values above 100 (and the cohesionless limit ff_c -> infinity) are free flowing too.
FLOW_CLASSES: tuple[tuple[float, float, str], ...] = (
    (-math.inf, 1.0, "non-flowing"),
    (1.0, 2.0, "very cohesive"),
    (2.0, 4.0, "cohesive"),
    (4.0, 10.0, "easy flowing"),
    (10.0, math.inf, "free flowing"),
)


def flow_class(ff_c: float) -> str:
    """Flowability class of thesis Table 1 for a flow index ff_c = sigma_1/sigma_c."""
    if math.isnan(ff_c):
        return "undefined"
    for lo, hi, name in FLOW_CLASSES:
        if lo <= ff_c < hi:
            return name
    return "free flowing"  # ff_c = +inf (cohesionless)


# --------------------------------------------------------------------------- locus models


@dataclass(frozen=True)
class LinearLocus:
    """Straight yield locus tau = tau_c + slope * sigma (Mohr-Coulomb)."""

    tau_c: float
    slope: float
    cov: np.ndarray = field(default_factory=lambda: np.full((2, 2), np.nan))
    method: str = "linear"

    @property
    def params(self) -> np.ndarray:
        return np.array([self.tau_c, self.slope])

    def with_params(self, p: np.ndarray) -> LinearLocus:
        return LinearLocus(float(p[0]), float(p[1]), self.cov, self.method)

    @property
    def sigma_t(self) -> float:
        """Normal stress where the extrapolated locus meets tau = 0 (tensile side)."""
        return -self.tau_c / self.slope

    def tau(self, sigma):
        return self.tau_c + self.slope * np.asarray(sigma, dtype=float)

    def dtau(self, sigma):
        return np.full_like(np.asarray(sigma, dtype=float), self.slope)

    def describe(self) -> dict:
        return {"model": "tau = tau_c + tan(phi_i) * sigma", "tau_c": self.tau_c,
                "slope": self.slope}


@dataclass(frozen=True)
class WarrenSpringLocus:
    """Curved Warren Spring yield locus (tau/C)^n = sigma/T + 1."""

    C: float
    T: float
    n: float
    cov: np.ndarray = field(default_factory=lambda: np.full((3, 3), np.nan))
    method: str = "warren-spring"

    @property
    def params(self) -> np.ndarray:
        return np.array([self.C, self.T, self.n])

    def with_params(self, p: np.ndarray) -> WarrenSpringLocus:
        return WarrenSpringLocus(float(p[0]), float(p[1]), float(p[2]), self.cov, self.method)

    @property
    def tau_c(self) -> float:
        return self.C

    @property
    def sigma_t(self) -> float:
        return -self.T

    def tau(self, sigma):
        x = 1.0 + np.asarray(sigma, dtype=float) / self.T
        return self.C * np.clip(x, 0.0, None) ** (1.0 / self.n)

    def dtau(self, sigma):
        x = np.clip(1.0 + np.asarray(sigma, dtype=float) / self.T, 1e-300, None)
        return self.C / (self.n * self.T) * x ** (1.0 / self.n - 1.0)

    def describe(self) -> dict:
        return {"model": "(tau/C)^n = sigma/T + 1", "C": self.C, "T": self.T, "n": self.n}


Locus = LinearLocus | WarrenSpringLocus


def _fit_warren_spring(sigma: np.ndarray, tau: np.ndarray) -> WarrenSpringLocus:
    """Least squares in tau; profile over n (linear fit of tau^n on sigma), then Gauss-Newton."""
    if np.any(tau <= 0):
        raise ArithmeticError("Warren Spring fit needs tau > 0 at every shear point")

    def inner(n: float) -> tuple[float, float]:
        line = fit_line(sigma, tau**n)
        if line.intercept <= 0 or line.slope <= 0:
            return math.nan, math.nan
        return line.intercept ** (1 / n), line.intercept / line.slope

    def sse(p: np.ndarray) -> float:
        C, T, n = p
        if C <= 0 or T <= 0 or not 1.0 <= n <= 3.0:
            return math.inf
        x = 1 + sigma / T
        if np.any(x <= 0):
            return math.inf
        r = tau - C * x ** (1 / n)
        return float(r @ r)

    def profile(n: float) -> float:
        C, T = inner(n)
        return sse(np.array([C, T, n])) if math.isfinite(C) else math.inf

    n0, _ = minimize_scalar(profile, 1.0, 3.0, n_grid=81)
    C0, T0 = inner(n0)
    p = np.array([C0, T0, n0])
    if not math.isfinite(sse(p)):
        raise ArithmeticError("no admissible Warren Spring locus")

    def model(q: np.ndarray) -> np.ndarray:
        return q[0] * (1 + sigma / q[1]) ** (1 / q[2])

    def jac(q: np.ndarray) -> np.ndarray:
        J = np.empty((sigma.size, 3))
        for i in range(3):
            h = 1e-7 * max(abs(q[i]), 1e-3)
            qp, qm = q.copy(), q.copy()
            qp[i] += h
            qm[i] -= h
            J[:, i] = (model(qp) - model(qm)) / (2 * h)
        return J

    lam = 1e-3
    best = sse(p)
    for _ in range(200):  # Levenberg-Marquardt
        J = jac(p)
        r = tau - model(p)
        A = J.T @ J
        step = np.linalg.solve(A + lam * np.diag(np.diag(A)), J.T @ r)
        trial = p + step
        trial[2] = min(max(trial[2], 1.0), 3.0)
        s = sse(trial)
        if s < best:
            converged = best - s < 1e-14 * (1 + best)
            p, best, lam = trial, s, lam / 3
            if converged:
                break
        else:
            lam *= 5
            if lam > 1e8:
                break
    dof = sigma.size - 3
    J = jac(p)
    cov = best / dof * np.linalg.pinv(J.T @ J) if dof > 0 else np.full((3, 3), np.nan)
    return WarrenSpringLocus(float(p[0]), float(p[1]), float(p[2]), cov)


def _snap(intercept: float, tau: np.ndarray) -> float:
    """A fitted cohesion within the fit's round-off (64 ulp of the largest shear stress) is
    zero: a cohesionless locus must give sigma_c = 0 and ff_c = inf, not 1e-16 kPa and 1e17."""
    scale = float(np.max(np.abs(tau))) if len(tau) else 0.0
    return 0.0 if abs(intercept) <= 64 * np.finfo(float).eps * scale else intercept


def fit_yield_locus(
    sigma: np.ndarray,
    tau: np.ndarray,
    method: str = "linear",
    preshear: tuple[float, float] | None = None,
) -> Locus:
    """Fit a yield locus to shear points (kPa) with one of ``METHODS``."""
    sigma = np.asarray(sigma, dtype=float)
    tau = np.asarray(tau, dtype=float)
    if method == "linear":
        line = fit_line(sigma, tau)
        return LinearLocus(_snap(line.intercept, tau), line.slope, line.cov, method)
    if method == "linear-preshear":
        if preshear is None:
            raise ValueError("method 'linear-preshear' needs the pre-shear point")
        line = fit_line(np.append(sigma, preshear[0]), np.append(tau, preshear[1]))
        return LinearLocus(_snap(line.intercept, tau), line.slope, line.cov, method)
    if method == "warren-spring":
        return _fit_warren_spring(sigma, tau)
    raise ValueError(f"unknown yield-locus method {method!r} (choose from {', '.join(METHODS)})")


# --------------------------------------------------------------------------- Mohr circles


def unconfined_yield_strength(locus: Locus) -> tuple[float, float]:
    """sigma_c: diameter of the Mohr circle through the origin tangent to the locus [kPa].

    Returns (sigma_c, sigma at the tangent point).  A locus through or below the origin
    (tau_c <= 0, cohesionless) gives sigma_c = 0.
    """
    if locus.tau_c <= 0:
        return 0.0, 0.0
    if isinstance(locus, LinearLocus):
        sec = math.sqrt(1 + locus.slope**2)  # 1/cos(phi)
        sin = locus.slope / sec
        return 2 * locus.tau_c * (1 + sin) * sec, locus.tau_c / sec

    def h(s: float) -> float:  # tangency of a circle through the origin touching at s
        f = float(locus.tau(s))
        return f * f - s * s - 2 * s * f * float(locus.dtau(s))

    hi = max(1.0, locus.tau_c)
    while h(hi) > 0:
        hi *= 2
        if hi > 1e9:
            raise ArithmeticError("no Mohr circle through the origin tangent to the locus")
    s_t = bisect(h, 0.0, hi)
    f = float(locus.tau(s_t))
    centre = s_t + f * float(locus.dtau(s_t))
    return 2 * centre, s_t


def consolidation_circle(
    locus: Locus, sigma_pre: float, tau_pre: float
) -> tuple[float, float, float]:
    """Mohr circle through the pre-shear point tangent to the locus: (sigma_M, sigma_R, s_t).

    s_t is the normal stress of the tangent point (<= sigma_pre).  Raises ArithmeticError when
    the pre-shear point lies above the locus (no such circle exists).
    """
    f_p = float(locus.tau(sigma_pre))
    if tau_pre > f_p * (1 + 1e-12):
        raise ArithmeticError("pre-shear point above the yield locus")
    if isinstance(locus, LinearLocus):
        m = locus.slope
        cos2 = 1 / (1 + m * m)
        s2 = m * m * cos2
        s0 = locus.tau_c / m  # distance from the locus' sigma-intercept to the origin
        # = s2 (sigma_pre + s0)^2 - cos2 tau_pre^2, factored to avoid cancellation
        disc = cos2 * (f_p - tau_pre) * (f_p + tau_pre)
        centre = ((sigma_pre + s2 * s0) - math.sqrt(max(disc, 0.0))) / cos2
        radius = math.sqrt(s2) * (centre + s0)
        return centre, radius, centre - radius * math.sqrt(s2)

    def k(s: float) -> float:
        f = float(locus.tau(s))
        d = float(locus.dtau(s))
        return (sigma_pre - s - f * d) ** 2 + tau_pre**2 - f * f * (1 + d * d)

    lo = locus.sigma_t * (1 - 1e-9) + 1e-12 if locus.sigma_t < 0 else locus.sigma_t + 1e-12
    if k(sigma_pre) >= -1e-12 * f_p * f_p:  # on the locus: the circle touches it there
        s_t = sigma_pre
    else:
        s_t = bisect(k, lo, sigma_pre)
    f = float(locus.tau(s_t))
    d = float(locus.dtau(s_t))
    return s_t + f * d, f * math.sqrt(1 + d * d), s_t


# --------------------------------------------------------------------------- one locus

QUANTITIES = ("sigma_M", "sigma_R", "sigma_c", "sigma_1", "sigma_2", "tau_c", "ff_c", "phi_e",
              "phi_i")


def derived_quantities(locus: Locus, sigma_pre: float, tau_pre: float) -> dict[str, float]:
    """sigma_M, sigma_R, sigma_c, sigma_1, sigma_2, tau_c [kPa], ff_c, phi_e, phi_i [rad]."""
    sigma_c, s_c = unconfined_yield_strength(locus)
    centre, radius, s_t = consolidation_circle(locus, sigma_pre, tau_pre)
    sigma_1, sigma_2 = centre + radius, centre - radius
    return {
        "sigma_M": centre,
        "sigma_R": radius,
        "sigma_c": sigma_c,
        "sigma_1": sigma_1,
        "sigma_2": sigma_2,
        "tau_c": locus.tau_c,
        "ff_c": sigma_1 / sigma_c if sigma_c > 0 else math.inf,
        "phi_e": math.asin(radius / centre) if 0 <= radius <= centre else math.nan,
        "phi_i": math.atan(float(locus.dtau(s_t))),
        "sigma_tangent_c": s_c,
        "sigma_tangent_1": s_t,
    }


@dataclass
class LocusResult:
    """Analysis of one yield locus; stresses kPa, angles rad, ``uncertainty``: 1-sigma values."""

    data: YieldLocusData
    locus: Locus
    sigma_pre: float
    tau_pre: float
    sigma_pre_se: float
    tau_pre_se: float
    values: dict[str, float]
    uncertainty: dict[str, float]
    v_peak_mm_s: float | None
    v_peak_measured_mm_s: float | None
    warnings: list[str] = field(default_factory=list)

    @property
    def flow_class(self) -> str:
        return flow_class(self.values["ff_c"])


def analyse_locus(
    data: YieldLocusData, method: str = "linear", frequency_hz: float = 50.0
) -> LocusResult:
    """Fit the yield locus of ``data`` and derive the Mohr-circle quantities with uncertainties."""
    warnings: list[str] = []
    n_pre = data.sigma_pre.size
    sp, tp = float(np.mean(data.sigma_pre)), float(np.mean(data.tau_pre))
    if n_pre > 1:
        sp_se = float(np.std(data.sigma_pre, ddof=1) / math.sqrt(n_pre))
        tp_se = float(np.std(data.tau_pre, ddof=1) / math.sqrt(n_pre))
    else:
        sp_se = tp_se = 0.0
        warnings.append(f"{data.source}: a single pre-shear reading; its scatter is unknown")
    rows = _rows_text(data.pre_rows)
    try:
        locus = fit_yield_locus(data.sigma, data.tau, method, (sp, tp))
    except ArithmeticError as exc:
        raise ShearDataError(f"{data.label}, rows {_rows_text(data.rows)}: {exc}") from None
    if not locus.dtau(float(np.mean(data.sigma))) > 0:
        raise ShearDataError(
            f"{data.label}, rows {_rows_text(data.rows)}: the fitted yield locus does not rise "
            f"with the normal stress (slope {float(locus.dtau(float(np.mean(data.sigma)))):g}); "
            "check the shear points"
        )
    tau_line = float(locus.tau(sp))
    if tp > tau_line * (1 + 1e-12):
        raise ShearDataError(
            f"{data.label}, pre-shear point (mean of row(s) {rows}) sigma_pre={sp:.4g} kPa, "
            f"tau_pre={tp:.4g} kPa lies above the fitted yield locus (tau={tau_line:.4g} kPa at "
            "sigma_pre): no Mohr circle through it is tangent to the locus"
        )
    if locus.tau_c <= 0:
        warnings.append(
            f"{data.source}: tau_c = {locus.tau_c:.4g} kPa <= 0 (cohesionless): sigma_c = 0"
        )
    values = derived_quantities(locus, sp, tp)
    if values["sigma_2"] < 0:
        raise ShearDataError(
            f"{data.label}, pre-shear point (mean of row(s) {rows}) sigma_pre={sp:.4g} kPa, "
            f"tau_pre={tp:.4g} kPa lies so far below the fitted yield locus (tau={tau_line:.4g} "
            f"kPa at sigma_pre) that the consolidation circle reaches sigma_2 = "
            f"{values['sigma_2']:.4g} kPa < 0"
        )
    if values["sigma_tangent_1"] < float(np.min(data.sigma)):
        warnings.append(
            f"{data.source}: the consolidation circle touches the locus at sigma = "
            f"{values['sigma_tangent_1']:.3g} kPa, left of the measured shear points"
        )

    k = locus.params.size
    theta = np.concatenate([locus.params, [sp, tp]])
    cov = np.zeros((k + 2, k + 2))
    cov[:k, :k] = locus.cov
    cov[k, k], cov[k + 1, k + 1] = sp_se**2, tp_se**2
    uncertainty = _propagate_all(locus, theta, cov)
    v_meas = data.v_peak_measured_mm_s(frequency_hz)
    v_nom = data.v_peak_mm_s if data.v_peak_mm_s is not None else v_meas
    if v_nom is None:
        warnings.append(f"{data.source}: no v_peak given and no accelerations recorded")
    return LocusResult(data, locus, sp, tp, sp_se, tp_se, values, uncertainty, v_nom, v_meas,
                       warnings)


def _propagate_all(locus: Locus, theta: np.ndarray, cov: np.ndarray) -> dict[str, float]:
    k = locus.params.size

    def evaluate(t: np.ndarray) -> dict[str, float]:
        return derived_quantities(locus.with_params(t[:k]), float(t[k]), float(t[k + 1]))

    if not np.all(np.isfinite(cov)):
        return {q: math.nan for q in QUANTITIES}
    base = evaluate(theta)
    grads = {q: np.zeros(theta.size) for q in QUANTITIES}
    for i in range(theta.size):
        if cov[i, i] == 0:  # exactly known parameter: does not contribute
            continue
        h = 1e-6 * max(abs(theta[i]), 1e-3)
        step = np.zeros(theta.size)
        step[i] = h
        # central difference; one-sided where a step leaves the admissible region (e.g. a
        # pre-shear point right on the locus)
        for lo_, hi_, width in ((-1, 1, 2 * h), (0, 1, h), (-1, 0, h)):
            try:
                up = evaluate(theta + hi_ * step) if hi_ else base
                dn = evaluate(theta + lo_ * step) if lo_ else base
            except (ArithmeticError, ValueError):
                continue
            for q in QUANTITIES:
                grads[q][i] = (up[q] - dn[q]) / width
            break
        else:
            for q in QUANTITIES:
                grads[q][i] = math.nan
    out = {}
    for q in QUANTITIES:
        g = grads[q]
        var = float(g @ cov @ g) if np.all(np.isfinite(g)) else math.nan
        out[q] = math.sqrt(var) if var >= 0 else math.nan
    return out


def _rows_text(rows: np.ndarray) -> str:
    rows = [int(r) for r in rows]
    if not rows:
        return "-"
    if rows == list(range(rows[0], rows[-1] + 1)) and len(rows) > 2:
        return f"{rows[0]}-{rows[-1]}"
    return ", ".join(str(r) for r in rows)
