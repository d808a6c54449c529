"""Local damping closed forms, e_n/t_c vs beta_n to 0.999 and the Psi_1-Psi_2 asymptotes."""
from __future__ import annotations

import math

import pytest

from granflow.analysis.analytic import hooke_dashpot_collision, local_damping_collision
from granflow.studies import thesis_ch4 as ch4


def _local(alpha, dt):
    r = ch4.collide(ch4.two_ball_raw(alpha=alpha, dt=dt))
    return r, local_damping_collision(ch4.K_CONTACT, ch4.M_EFF, alpha)


@pytest.mark.parametrize("alpha", [0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9])
def test_local_damping_engine_vs_closed_form(alpha):
    dt = 1e-6
    r, ana = _local(alpha, dt)
    assert abs(r["e_n_first"] - ana["e_n"]) <= 0.002
    # The leapfrog switches the damping sign one step late at the turning point, which shifts
    # the unloading by up to 2 alpha dt / (1 - alpha) (docs/validation/local-damping.md):
    # within 2 % for alpha <= 0.7 at dt = 1e-6, within that bound for all alpha.
    bound = 2 * alpha * dt / (1 - alpha) + 2 * dt
    assert abs(r["t_c"] - ana["t_c"]) <= bound
    if alpha <= 0.7:
        assert r["t_c"] == pytest.approx(ana["t_c"], rel=0.02)


@pytest.mark.parametrize("alpha", [0.4, 0.8, 0.9])
def test_local_damping_converges_with_dt(alpha):
    errs = []
    for dt in (1e-6, 2.5e-7, 6.25e-8):
        r, ana = _local(alpha, dt)
        errs.append((abs(r["e_n_first"] - ana["e_n"]), abs(r["t_c"] / ana["t_c"] - 1)))
    assert errs[-1][0] < 2e-4 and errs[-1][1] < 0.005
    assert errs[-1][1] < max(errs[0][1], 1e-4)


@pytest.mark.parametrize("tension", [True, False])
@pytest.mark.parametrize("beta", [0.95, 0.99, 0.999])
def test_high_damping_up_to_0999_converges(beta, tension):
    devs = []
    for dt in (1e-6, 2.5e-7):
        r = ch4.collide(ch4.two_ball_raw(beta_n=beta, notension=not tension, dt=dt))
        ana = hooke_dashpot_collision(ch4.K_CONTACT, ch4.M_EFF, beta, tension)
        t = r["t_c"] if tension else r["t_force"]
        devs.append((abs(r["e_n_first"] - ana["e_n"]), abs(t / ana["t_c"] - 1)))
    assert devs[1][0] <= devs[0][0] + 1e-6
    assert devs[1][0] < 0.003
    if math.isfinite(devs[0][1]):  # beta -> 1 with tension: may still touch (at rest) at dt 1e-6
        assert devs[1][1] < devs[0][1] or devs[1][1] < 1e-3
    # with tension and beta_n >= 0.99 the overlap returns to zero at ~exp(-22) of the impact
    # speed: the pair ends at rest, touching, and there is no contact end to time
    # speed (the pair may end at rest, touching): the end of contact is ill-conditioned there
    if tension and beta >= 0.99:
        assert math.isnan(devs[1][1]) or devs[1][1] < 0.15
    else:
        assert devs[1][1] < 0.02


SLIDING = {s.table: s for s in ch4.PSI_SERIES}
Y1_FAST = (0.9, 0.95, 0.97, 0.99)


@pytest.mark.parametrize("table", ["A15", "A16", "A18", "A19", "A20"])
def test_psi_sliding_asymptote_within_2_percent(table):
    s = SLIDING[table]
    rows = ch4.psi_study([s], (0.3, *Y1_FAST))
    fit = ch4.sliding_fit(rows, s)
    assert fit["n_fit"] >= 2
    assert abs(fit["slope_dev"]) < 0.02
    assert abs(fit["intercept_dev"]) < 0.02


@pytest.mark.parametrize("table", ["A17", "A21", "A22", "A23"])
def test_no_shear_spring_means_psi2_equals_psi1(table):
    rows = ch4.psi_study([SLIDING[table]], (0.1, 0.5, 0.9, 0.99))
    for r in rows:
        assert r["psi2"] == pytest.approx(r["psi1"], rel=0.02)


def test_sticking_branch_reverses_tangential_velocity():
    rows = ch4.psi_study([SLIDING["A16"]], (0.2, 0.5))
    th = SLIDING["A16"].theory()
    for r in rows:
        assert r["psi2"] == pytest.approx(-th["e_t0"] * r["psi1"], rel=0.01)


def test_frictionless_grazing_on_mean_normal_is_exact_but_separation_normal_gives_e_gt_1():
    (r,) = ch4.psi_study([SLIDING["A14"]], (0.99,))
    assert r["e_n"] == pytest.approx(1.0, abs=1e-3) and r["psi2"] == pytest.approx(r["psi1"], rel=1e-6)
    assert r["e_n_sep"] > 1.05  # the thesis' bookkeeping (docs/physics.md)
    assert not math.isnan(r["turn"])
