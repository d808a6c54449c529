"""Wall shear: stick-slip mean, Roberts' criterion fit and its confidence intervals."""
from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from granflow.studies import shear
from granflow.studies.shear_stats import t_quantile


def roberts(v_mm_s, beta, gamma_m_s, tau0):
    """Corrected thesis Eq. 3.18, written out independently of the library."""
    return 1 - beta / tau0 * (1 - np.exp(-np.asarray(v_mm_s) / 1e3 / gamma_m_s))


def test_stick_slip_mean_and_swapped_labels():
    mean, swapped = shear.stick_slip_mean([8.198, 2.224, 1.0], [7.785, 2.224, 1.2])
    assert mean == pytest.approx([(8.198 + 7.785) / 2, 2.224, 1.1])
    assert swapped == 1


@settings(max_examples=30, deadline=None)
@given(beta=st.floats(0.2, 3.0), gamma_mm_s=st.floats(2.0, 20.0), tau0=st.floats(3.1, 6.0))
def test_roberts_fit_recovers_noise_free_parameters(beta, gamma_mm_s, tau0):
    v = np.array([0, 0, 1, 2, 3, 5, 8, 12, 18, 25, 35, 50.0])
    y = roberts(v, beta, gamma_mm_s / 1e3, tau0)
    fit = shear.fit_roberts(v, y, tau0)
    assert fit.beta_w == pytest.approx(beta, rel=1e-5)
    assert fit.gamma_w == pytest.approx(gamma_mm_s / 1e3, rel=1e-5)
    assert fit.r_squared == pytest.approx(1.0)


def test_roberts_ci_covers_truth_with_noise():
    rng = np.random.default_rng(7)
    v = np.tile([0, 0.5, 1, 2, 3, 5, 7, 10, 14, 20, 30, 45.0], 2)
    beta, gamma, tau0 = 1.5, 0.006, 2.0
    fits = []
    for _ in range(60):
        y = roberts(v, beta, gamma, tau0) + rng.normal(0, 0.03, v.size)
        fits.append(shear.fit_roberts(v, y, tau0))
    cover_b = np.mean([f.beta_w_ci[0] <= beta <= f.beta_w_ci[1] for f in fits])
    cover_g = np.mean([f.gamma_w_ci[0] <= gamma <= f.gamma_w_ci[1] for f in fits])
    assert cover_b >= 0.8 and cover_g >= 0.8  # nominal 95 %
    # the reported standard errors match the actual scatter of the estimates
    for est, se in (("beta_w", "beta_w_se"), ("gamma_w", "gamma_w_se")):
        spread = np.std([getattr(f, est) for f in fits], ddof=1)
        mean_se = np.mean([getattr(f, se) for f in fits])
        assert 0.67 < mean_se / spread < 1.5


def test_roberts_needs_three_velocities():
    with pytest.raises(ArithmeticError):
        shear.fit_roberts(np.array([0.0, 0.0, 5.0]), np.array([1.0, 1.0, 0.5]), 2.0)


def test_linear_decay_is_flagged_not_identifiable():
    v = np.array([0, 0, 5, 10, 15, 20, 25, 30.0])
    fit = shear.fit_roberts(v, 1 - 0.01 * v, 8.0)  # no plateau: gamma_w -> infinity
    assert not fit.identifiable


def test_wall_load_analysis():
    data = shear.WallLoadData(
        source="W", sigma_w=4.0, tau_min=np.array([2.8, 2.6, 2.0, 1.5, 1.0]),
        tau_max=np.array([2.6, 2.6, 2.0, 1.5, 1.0]), v_peak_mm_s=np.array([0, 0, 3, 6, 12.0]),
        rows=np.arange(1, 6),
    )
    w = shear.analyse_wall_load(data)
    assert w.tau_w0 == pytest.approx((2.7 + 2.6) / 2)
    assert w.phi_w0 == pytest.approx(math.atan(w.tau_w0 / 4.0))
    assert w.ratio[-1] == pytest.approx(1.0 / w.tau_w0)
    assert w.swapped_rows == 1


def test_wall_yield_loci_per_band():
    def load(sigma_w, tau0, tau5):
        return shear.WallResult(
            data=shear.WallLoadData("W", sigma_w, np.array([tau0, tau5]), np.array([tau0, tau5]),
                                    np.array([0.0, 4.0]), np.array([1, 2])),
            tau_w=np.array([tau0, tau5]), tau_w0=tau0, tau_w0_se=math.nan, phi_w0=0.0,
            swapped_rows=0, fit=None)

    loci = shear.wall_yield_loci([load(2.0, 1.5, 0.5), load(6.0, 3.5, 2.5)])
    static, low = loci[0], loci[1]
    assert static.label == "v = 0" and (static.tau_a, static.slope) == pytest.approx((0.5, 0.5))
    assert (low.tau_a, low.slope) == pytest.approx((-0.5, 0.5))
    assert static.phi_w == pytest.approx(np.arctan([1.5 / 2.0, 3.5 / 6.0]))


# two-sided 95 % Student t quantiles from the printed tables (6 significant digits)
@pytest.mark.parametrize("dof, table", [(3, 3.18245), (5, 2.57058), (10, 2.22814),
                                        (16, 2.11991), (40, 2.02108)])
def test_t_quantile_matches_the_tables(dof, table):
    assert t_quantile(0.975, dof) == pytest.approx(table, rel=5e-6)
    assert np.isnan(t_quantile(0.975, 0))
