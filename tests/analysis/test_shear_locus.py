"""Yield loci and Mohr circles against closed-form answers (thesis Sec. 3.1.2-3.1.3)."""
from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from granflow.studies import shear


def straight_locus_data(tau_c, slope, sigma, sigma_pre, tau_pre, source="S1"):
    """Shear points exactly on tau = tau_c + slope * sigma, one pre-shear row per point."""
    sigma = np.asarray(sigma, dtype=float)
    cols = {
        "sigma_pre_kPa": np.full(sigma.size, sigma_pre),
        "tau_pre_kPa": np.full(sigma.size, tau_pre),
        "sigma_kPa": sigma,
        "tau_kPa": tau_c + slope * sigma,
    }
    return shear.yield_locus_from_columns(cols, source, yield_locus=1, v_peak=0.0)


def expected_straight(tau_c, slope, sigma_pre):
    """Closed form for a pre-shear point on the straight locus (circle tangent at that point)."""
    phi = math.atan(slope)
    tau_pre = tau_c + slope * sigma_pre
    centre = sigma_pre + tau_pre * math.tan(phi)  # normal to the locus through the point
    radius = tau_pre / math.cos(phi)
    return {
        "sigma_c": 2 * tau_c * (1 + math.sin(phi)) / math.cos(phi),
        "sigma_1": centre + radius,
        "sigma_2": centre - radius,
        "phi_e": math.asin(radius / centre),
        "phi_i": phi,
        "tau_c": tau_c,
    }


@pytest.mark.parametrize(
    ("tau_c", "phi_deg", "sigma_pre"), [(1.0, 30.0, 5.0), (0.5, 40.0, 10.0), (2.0, 20.0, 4.0)]
)
def test_straight_locus_closed_form(tau_c, phi_deg, sigma_pre):
    slope = math.tan(math.radians(phi_deg))
    tau_pre = tau_c + slope * sigma_pre
    data = straight_locus_data(tau_c, slope, [1.0, 2.0, 3.0, 3.5], sigma_pre, tau_pre)
    res = shear.analyse_locus(data)
    exp = expected_straight(tau_c, slope, sigma_pre)
    for key, value in exp.items():
        # with the pre-shear point on the locus the circle centre moves with the square root of
        # the point's depth below the fitted line, so rounding of ~1e-16 in the fit shows as
        # ~1e-8 relative: compare to 1e-7
        assert res.values[key] == pytest.approx(value, rel=1e-7, abs=1e-12), key
    assert res.values["ff_c"] == pytest.approx(exp["sigma_1"] / exp["sigma_c"], rel=1e-7)
    assert res.values["sigma_M"] == pytest.approx((exp["sigma_1"] + exp["sigma_2"]) / 2)
    assert res.values["sigma_R"] == pytest.approx((exp["sigma_1"] - exp["sigma_2"]) / 2)
    # noise-free points: the fit is exact, so the fit uncertainty vanishes
    assert res.uncertainty["sigma_c"] == pytest.approx(0.0, abs=1e-9)


def test_textbook_numbers():
    # tau_c = 1 kPa, phi_i = 30 deg: sigma_c = 2 cos(30)/(1 - sin 30) = 2 sqrt(3) = 3.4641 kPa
    data = straight_locus_data(1.0, math.tan(math.pi / 6), [1, 2, 3], 6.0,
                               1.0 + 6.0 * math.tan(math.pi / 6))
    res = shear.analyse_locus(data)
    assert res.values["sigma_c"] == pytest.approx(2 * math.sqrt(3), rel=1e-12)
    assert res.values["phi_i"] == pytest.approx(math.pi / 6, rel=1e-12)


def test_effective_angle_relation_eq_3_3():
    data = straight_locus_data(0.8, 0.7, [1, 2, 3, 4], 5.0, 3.6)
    v = shear.analyse_locus(data).values
    s = math.sin(v["phi_e"])
    assert v["sigma_1"] / v["sigma_2"] == pytest.approx((1 + s) / (1 - s), rel=1e-12)


@settings(max_examples=60, deadline=None)
@given(
    tau_c=st.floats(0.05, 5.0),
    phi_deg=st.floats(10.0, 50.0),
    sigma_pre=st.floats(2.0, 30.0),
    depth=st.floats(0.0, 0.9),
)
def test_consolidation_circle_geometry(tau_c, phi_deg, sigma_pre, depth):
    """Pre-shear point below a straight locus: the circle passes through it, touches the locus
    (centre-to-line distance = radius) and the touching point is not right of the point."""
    m = math.tan(math.radians(phi_deg))
    tau_line = tau_c + m * sigma_pre
    tau_pre = tau_line * (1 - depth)
    locus = shear.LinearLocus(tau_c, m)
    centre, radius, s_t = shear.consolidation_circle(locus, sigma_pre, tau_pre)
    # a double root when the point is on the locus: accuracy ~ sqrt(machine epsilon)
    assert math.hypot(sigma_pre - centre, tau_pre) == pytest.approx(radius, rel=1e-7)
    dist = (tau_c + m * centre) / math.sqrt(1 + m * m)
    assert dist == pytest.approx(radius, rel=1e-7)
    assert s_t <= sigma_pre * (1 + 1e-9)


@settings(max_examples=40, deadline=None)
@given(tau_c=st.floats(0.1, 3.0), phi_deg=st.floats(15.0, 45.0), depth=st.floats(0.0, 0.5))
def test_curved_solver_matches_straight_closed_form(tau_c, phi_deg, depth):
    """A Warren Spring locus with n = 1 is the straight line tau = C (1 + sigma/T): the generic
    (numerical) tangency solver must reproduce the closed-form straight-line circles."""
    m = math.tan(math.radians(phi_deg))
    line = shear.LinearLocus(tau_c, m)
    curved = shear.WarrenSpringLocus(C=tau_c, T=tau_c / m, n=1.0)
    sigma_pre = 5.0
    tau_pre = (tau_c + m * sigma_pre) * (1 - depth)
    a = shear.derived_quantities(line, sigma_pre, tau_pre)
    b = shear.derived_quantities(curved, sigma_pre, tau_pre)
    for q in shear.QUANTITIES:
        if math.isnan(a[q]):  # circle reaching sigma_2 < 0: phi_e undefined in both
            assert math.isnan(b[q]), q
        else:
            assert b[q] == pytest.approx(a[q], rel=1e-6), q


def test_warren_spring_fit_recovers_parameters():
    C, T, n = 0.9, 1.8, 1.6
    sigma = np.linspace(0.5, 4.0, 9)
    tau = C * (1 + sigma / T) ** (1 / n)
    locus = shear.fit_yield_locus(sigma, tau, "warren-spring")
    assert (locus.C, locus.T, locus.n) == pytest.approx((C, T, n), rel=1e-5)


def test_linear_preshear_method_includes_the_point():
    sigma = np.array([1.0, 2.0, 3.0])
    tau = np.array([1.5, 2.0, 2.5])
    plain = shear.fit_yield_locus(sigma, tau, "linear")
    with_pre = shear.fit_yield_locus(sigma, tau, "linear-preshear", (5.0, 3.0))
    expected = np.polyfit(np.append(sigma, 5.0), np.append(tau, 3.0), 1)
    assert (plain.slope, plain.tau_c) == pytest.approx((0.5, 1.0))
    assert (with_pre.slope, with_pre.tau_c) == pytest.approx(tuple(expected))


def test_cohesionless_locus_gives_zero_sigma_c():
    data = straight_locus_data(0.0, 0.6, [1, 2, 3], 5.0, 2.9)
    res = shear.analyse_locus(data)
    assert res.values["sigma_c"] == 0.0
    assert math.isinf(res.values["ff_c"])
    assert res.flow_class == "free flowing"


@pytest.mark.parametrize(
    ("ff", "name"),
    [(0.5, "non-flowing"), (0.999, "non-flowing"), (1.0, "very cohesive"), (1.99, "very cohesive"),
     (2.0, "cohesive"), (3.9, "cohesive"), (4.0, "easy flowing"), (9.99, "easy flowing"),
     (10.0, "free flowing"), (150.0, "free flowing"), (math.inf, "free flowing")],
)
def test_flow_classes_table_1(ff, name):
    assert shear.flow_class(ff) == name


def test_uncertainty_grows_with_scatter():
    rng = np.random.default_rng(1)
    sigma = np.repeat([1.0, 1.5, 2.0, 2.5], 2)
    base = 1.0 + 0.6 * sigma

    def u(noise):
        cols = {"sigma_pre_kPa": np.full(8, 3.0), "tau_pre_kPa": 2.5 + noise * rng.normal(size=8),
                "sigma_kPa": sigma, "tau_kPa": base + noise * rng.normal(size=8)}
        d = shear.yield_locus_from_columns(cols, "U")
        return shear.analyse_locus(d).uncertainty["sigma_c"]

    assert 0 < u(0.01) < u(0.05)
