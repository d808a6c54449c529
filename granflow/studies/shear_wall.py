"""Vibrated wall shear tests (thesis Sec. 3.2, 3.4.3, 3.6.2): stick-slip mean, wall yield loci,
wall friction angle and Roberts' failure criterion.

Stresses in kPa, v_peak in mm/s (gamma_w is reported in m/s, as in the thesis), angles in rad.

Roberts' criterion (thesis Eq. 3.18, corrected -- as printed it divides beta_w by tau_w):

    tau_w / tau_w0 = 1 - (beta_w / tau_w0) * (1 - exp(-v_peak / gamma_w))

with tau_w0 the wall shear stress without vibration, beta_w [kPa] the largest possible reduction
(tau_w -> tau_w0 - beta_w for v_peak -> infinity) and gamma_w [m/s] the velocity constant.  It is
fitted per normal load to the ratio tau_w / tau_w0 by least squares: beta_w is linear for fixed
gamma_w (closed form), gamma_w is found by a 1-D search on log(gamma_w); the 95 % confidence
intervals come from the Jacobian at the optimum (cov = s^2 (J^T J)^-1, Student t with n - 2
degrees of freedom).  tau_w0 is the mean of the unvibrated (v_peak = 0) readings.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from granflow.studies.shear_data import ShearDataError, WallLoadData
from granflow.studies.shear_stats import fit_line, minimize_scalar, t_quantile

# v_peak bands [mm/s] for wall yield loci (thesis Figs. 34 and 35 split at 10 mm/s)
VELOCITY_BANDS: tuple[tuple[float, float], ...] = (
    (0.0, 0.0), (0.0, 5.0), (5.0, 10.0), (10.0, 20.0), (20.0, 35.0), (35.0, math.inf),
)
GAMMA_RANGE_M_S = (1e-4, 1.0)


def stick_slip_mean(tau_a: np.ndarray, tau_b: np.ndarray) -> tuple[np.ndarray, int]:
    """Mean of the two stick-slip peak readings and the number of rows where the column
    labelled minimum exceeds the one labelled maximum (swapped labels, thesis Tables A8-A10)."""
    tau_a = np.asarray(tau_a, dtype=float)
    tau_b = np.asarray(tau_b, dtype=float)
    return 0.5 * (tau_a + tau_b), int(np.sum(tau_a > tau_b))


def roberts_ratio(v_mm_s, beta_w: float, gamma_w_m_s: float, tau_w0: float):
    """tau_w/tau_w0 of Roberts' criterion (corrected Eq. 3.18); v in mm/s, gamma_w in m/s."""
    v = np.asarray(v_mm_s, dtype=float) * 1e-3
    return 1.0 - beta_w / tau_w0 * (1.0 - np.exp(-v / gamma_w_m_s))


@dataclass
class RobertsFit:
    """Roberts' criterion fitted to one normal load; ``*_ci``: 95 % confidence intervals."""

    beta_w: float  # kPa
    gamma_w: float  # m/s
    beta_w_se: float
    gamma_w_se: float
    beta_w_ci: tuple[float, float]
    gamma_w_ci: tuple[float, float]
    r_squared: float
    rmse: float
    n: int
    at_bound: bool

    @property
    def identifiable(self) -> bool:
        """False when gamma_w sits on the search bound or a 95 % interval reaches zero."""
        lows = (self.beta_w_ci[0], self.gamma_w_ci[0])
        return (not self.at_bound) and all(math.isfinite(x) and x > 0 for x in lows)


def fit_roberts(v_mm_s: np.ndarray, ratio: np.ndarray, tau_w0: float) -> RobertsFit:
    """Least-squares fit of beta_w [kPa] and gamma_w [m/s] to tau_w/tau_w0 against v_peak."""
    v = np.asarray(v_mm_s, dtype=float) * 1e-3
    y = np.asarray(ratio, dtype=float)
    n = v.size
    if n < 3 or np.unique(v).size < 3:
        raise ArithmeticError("needs at least three distinct vibration velocities")

    def beta_for(gamma: float) -> tuple[float, float]:
        g = 1.0 - np.exp(-v / gamma)
        gg = float(g @ g)
        b = float(g @ (1.0 - y)) / gg if gg > 0 else 0.0  # b = beta_w / tau_w0
        r = y - (1.0 - b * g)
        return b, float(r @ r)

    lo, hi = (math.log(x) for x in GAMMA_RANGE_M_S)
    log_g, at_bound = minimize_scalar(lambda lg: beta_for(math.exp(lg))[1], lo, hi, n_grid=400)
    gamma = math.exp(log_g)
    b, sse = beta_for(gamma)
    beta = b * tau_w0
    e = np.exp(-v / gamma)
    J = np.column_stack([-(1.0 - e) / tau_w0, b * e * v / gamma**2])
    dof = n - 2
    s2 = sse / dof
    try:
        cov = s2 * np.linalg.inv(J.T @ J)
        se_b, se_g = (math.sqrt(c) if c >= 0 else math.nan for c in np.diag(cov))
    except np.linalg.LinAlgError:
        se_b = se_g = math.nan
    t = t_quantile(0.975, dof)
    sst = float(np.sum((y - y.mean()) ** 2))
    return RobertsFit(
        beta_w=beta,
        gamma_w=gamma,
        beta_w_se=se_b,
        gamma_w_se=se_g,
        beta_w_ci=(beta - t * se_b, beta + t * se_b),
        gamma_w_ci=(gamma - t * se_g, gamma + t * se_g),
        r_squared=1.0 - sse / sst if sst > 0 else math.nan,
        rmse=math.sqrt(sse / n),
        n=n,
        at_bound=at_bound,
    )


@dataclass
class WallResult:
    """One normal load: tau_w per reading, tau_w0, phi_w0 and the Roberts fit (or why not)."""

    data: WallLoadData
    tau_w: np.ndarray
    tau_w0: float
    tau_w0_se: float
    phi_w0: float
    swapped_rows: int
    fit: RobertsFit | None
    warnings: list[str] = field(default_factory=list)

    @property
    def sigma_w(self) -> float:
        return self.data.sigma_w

    @property
    def ratio(self) -> np.ndarray:
        return self.tau_w / self.tau_w0


def analyse_wall_load(data: WallLoadData) -> WallResult:
    """Stick-slip mean, tau_w0 and the Roberts fit for one normal load."""
    tau_w, swapped = stick_slip_mean(data.tau_min, data.tau_max)
    static = data.v_peak_mm_s == 0
    if not static.any():
        raise ShearDataError(
            f"{data.label}, rows {int(data.rows[0])}-{int(data.rows[-1])}: no unvibrated reading "
            "(acceleration 0), so tau_w0 for Roberts' criterion is undefined"
        )
    tau_w0 = float(np.mean(tau_w[static]))
    if tau_w0 <= 0:
        raise ShearDataError(f"{data.label}: unvibrated wall shear stress tau_w0 = 0")
    k = int(static.sum())
    tau_w0_se = float(np.std(tau_w[static], ddof=1) / math.sqrt(k)) if k > 1 else math.nan
    warnings = []
    if swapped:
        warnings.append(
            f"{data.source} sigma_w={data.sigma_w:g} kPa: tau_min > tau_max in {swapped} row(s) "
            "(labels swapped); the mean of the two is used"
        )
    fit = None
    try:
        fit = fit_roberts(data.v_peak_mm_s, tau_w / tau_w0, tau_w0)
    except ArithmeticError as exc:
        warnings.append(f"{data.label}: Roberts fit skipped: {exc}")
    if fit is not None and not fit.identifiable:
        why = (f"gamma_w at the search bound {fit.gamma_w:.3g} m/s" if fit.at_bound
               else "a 95 % confidence interval of beta_w or gamma_w reaches zero")
        warnings.append(
            f"{data.source} sigma_w={data.sigma_w:g} kPa: Roberts' criterion not identifiable "
            f"from these readings ({why})"
        )
    return WallResult(data, tau_w, tau_w0, tau_w0_se, math.atan(tau_w0 / data.sigma_w), swapped,
                      fit, warnings)


@dataclass
class WallYieldLocus:
    """Wall yield locus tau_w = tau_a + tan(phi) * sigma_w for one v_peak band [mm/s]."""

    v_lo: float
    v_hi: float
    sigma_w: np.ndarray
    tau_w: np.ndarray
    n_readings: np.ndarray
    tau_a: float
    slope: float

    @property
    def label(self) -> str:
        if self.v_lo == self.v_hi == 0:
            return "v = 0"
        if math.isinf(self.v_hi):
            return f"v > {self.v_lo:g} mm/s"
        return f"{self.v_lo:g} < v <= {self.v_hi:g} mm/s"

    @property
    def phi_w(self) -> np.ndarray:
        """Wall friction angle at each normal stress, tan(phi_w) = tau_w / sigma_w (Eq. 3.6)."""
        return np.arctan(self.tau_w / self.sigma_w)

    @property
    def phi_slope(self) -> float:
        return math.atan(self.slope)


def wall_yield_loci(results: list[WallResult], bands=VELOCITY_BANDS) -> list[WallYieldLocus]:
    """Mean tau_w per normal load within each v_peak band and a straight wall yield locus."""
    out = []
    for lo, hi in bands:
        sig, tau, cnt = [], [], []
        for r in results:
            v = r.data.v_peak_mm_s
            sel = v == 0 if hi == 0 else (v > lo) & (v <= hi)
            if sel.any():
                sig.append(r.sigma_w)
                tau.append(float(np.mean(r.tau_w[sel])))
                cnt.append(int(sel.sum()))
        if len(sig) < 2:
            continue
        order = np.argsort(sig)
        s, t = np.asarray(sig)[order], np.asarray(tau)[order]
        line = fit_line(s, t)
        out.append(WallYieldLocus(lo, hi, s, t, np.asarray(cnt)[order], line.intercept,
                                  line.slope))
    return out
