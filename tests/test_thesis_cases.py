"""Thesis chapter 4 example cases 1, 2 and 4 against their analytical expectations."""
from __future__ import annotations

import pytest

from granflow.analysis.analytic import hooke_dashpot_collision, reduced_mass
from granflow.config import load_config
from granflow.experiment import build_simulation, run_experiment
from tests.conftest import CONFIGS, build, two_balls

QUIET = {"echo": lambda *a: None, "progress": False}


@pytest.mark.parametrize("mu_p, mu_w", [(0.5, 1.0), (1.0, 0.5), (0.0, 1.0), (1.0, 1.0), (0.3, 0.3)])
def test_case1_friction_energy(mu_p, mu_w):
    cfg = load_config(CONFIGS / "thesis" / "case1_friction_energy.yaml",
                      [f"materials.ball.friction={mu_p}", f"materials.wall.friction={mu_w}"])
    r = run_experiment(cfg, **QUIET)
    m = r.sim.state.mass[0]
    expected = min(mu_p, mu_w) * m * 10.0 * 1.0  # mu m g slip, slip = 1 m/s * 1 s
    got = r.measured["energy.slip"]
    assert abs(got - expected) <= 0.01 * expected + 1e-9, (got, expected)
    assert r.passed  # the config's own check says the same


def _collision(beta, tension, dt):
    sim = build_simulation(build(two_balls(beta_n=beta, notension=not tension, dt=dt)))
    sim.run()
    (rec,) = sim.diagnostics[0].records
    fields = dict(zip(sim.diagnostics[0].table().keys(), rec, strict=True))
    ana = hooke_dashpot_collision(5e7, reduced_mass(*sim.state.mass), beta, tension)
    measured_t = fields["t_c"] if tension else fields["t_force"]
    return fields["e_n"] - ana["e_n"], measured_t / ana["t_c"] - 1.0


@pytest.mark.parametrize("tension", [True, False])
@pytest.mark.parametrize("beta", [0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8])
def test_case2_damped_collision_matches_oscillator(beta, tension):
    de, dt_rel = _collision(beta, tension, 1e-6)
    assert abs(de) <= 0.003
    assert abs(dt_rel) <= 0.01


@pytest.mark.parametrize("tension", [True, False])
@pytest.mark.parametrize("beta", [0.9, 0.95])
def test_case2_converges_with_dt_at_high_damping(beta, tension):
    coarse = _collision(beta, tension, 1e-6)
    fine = _collision(beta, tension, 0.25e-6)
    assert abs(fine[0]) < abs(coarse[0]) or abs(fine[0]) < 1e-4
    assert abs(fine[1]) < abs(coarse[1])


def test_case2_configs_pass_their_checks():
    for name in ("case2_head_on_tension.yaml", "case2_head_on_notension.yaml"):
        r = run_experiment(load_config(CONFIGS / "thesis" / name), **QUIET)
        assert r.checks and r.passed, [c.detail for c in r.checks]


@pytest.mark.parametrize("alpha", [0.0, 0.2, 0.5, 0.9])
def test_case4_free_fall_local_damping(alpha):
    cfg = load_config(CONFIGS / "thesis" / "case4_local_damping_free_fall.yaml",
                      [f"damping.0.alpha={alpha}"])
    r = run_experiment(cfg, **QUIET)
    t = r.sim.n_steps * r.sim.dt
    v = r.measured["final.particle.0.vy"]
    assert v == pytest.approx(-(1 - alpha) * 10.0 * t, rel=0.005)
    assert r.passed
