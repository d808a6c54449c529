"""flow: particles in free fall past an outlet line, bouncing elastically on a floor below it
(so every one of them crosses the line several times), are each counted exactly once, at the
free-fall time; mass and rates agree with the counts; stop_when_empty ends the run."""
from __future__ import annotations

import math

import numpy as np
import pytest

from granflow.config import ConfigError
from tests.conftest import build
from tests.diagnostics import DT, G, R, ball, base, simulate, wall

FLOOR = -0.02
# (x, height of the centre above the line y = 0); each falls, bounces back to about the same
# height (beta_n = 0: elastic) and crosses the line again
DROPS = [(0.0, 0.01), (0.03, 0.02), (0.06, 0.04), (0.09, 0.06), (0.15, 0.005)]


def discharge_config(diagnostics, duration=0.2):
    parts = [ball(x, h) for x, h in DROPS]
    parts.insert(4, ball(0.12, FLOOR + R - 1e-6))             # starts below the line: never counted
    parts.append(ball(0.18, 0.03, fix=["vx", "vy", "spin"]))  # immobile: never counted
    return base(parts, walls=[wall("floor", [(-0.1, FLOOR), (0.3, FLOOR)])],
                diagnostics=diagnostics, duration=duration)


@pytest.fixture(scope="module")
def run():
    return simulate(discharge_config([
        {"kind": "flow", "line_y": 0.0, "every_steps": 1},
        {"kind": "flow", "name": "inner", "line_y": 0.0, "x_range": [0.02, 0.2]},
    ]))


def test_every_particle_counted_once_at_its_free_fall_time(run):
    flow = run.diagnostics[0]
    a = np.array(flow.rows)
    config_index = [0, 1, 2, 3, 5]          # the dropped particles (4 and 6 are not countable)
    assert flow.countable.tolist() == [True, True, True, True, False, True, False]
    assert flow.counted.tolist() == flow.countable.tolist()
    # each particle crossed the line twice or more (down, back up after the bounce, down)
    assert a[:, 1].max() == 1.0 and a[:, 1].sum() == len(DROPS)
    assert a[-1, 2] == len(DROPS)
    assert np.all(np.diff(a[:, 2]) >= 0)
    # free fall from rest: t = sqrt(2 h / g); the leapfrog's discrete trajectory crosses within
    # one step of it and the sample (every step) is at most one step later: tolerance 2 dt
    for k, (_, h) in zip(config_index, DROPS, strict=True):
        assert abs(flow.t_cross[k] - math.sqrt(2 * h / G)) <= 2 * DT, k
    m = run.diagnostics[0].measured()
    assert m["flow.total"] == len(DROPS)
    t = np.sort(flow.t_cross[config_index])
    assert m["flow.t_50"] == t[2]       # 3 of 5 particles make 50 %
    assert m["flow.t_90"] == t[4]
    assert m["flow.t_all"] == t[4]


def test_mass_and_rates_consistent_with_counts(run):
    flow = run.diagnostics[0]
    a = np.array(flow.rows)
    masses = run.in_config_order(run.state.mass)[[0, 1, 2, 3, 5]]
    m = flow.measured()
    assert m["flow.mass_total"] == pytest.approx(masses.sum(), rel=1e-12)
    assert a[:, 4].sum() == pytest.approx(masses.sum(), rel=1e-12)
    assert a[-1, 5] == pytest.approx(masses.sum(), rel=1e-12)
    span = np.diff(a[:, 0])                   # interval lengths (s)
    assert np.allclose(a[1:, 3] * span, a[1:, 1], rtol=1e-9, atol=1e-9)   # rate * dt = count
    assert np.allclose(a[1:, 6] * span, a[1:, 4], rtol=1e-9, atol=1e-15)  # mass rate * dt = mass
    # mean rate over the discharge: from the start of the first counting interval to the end
    # of the last
    hit = np.nonzero(a[:, 1])[0]
    assert m["flow.mean_rate"] == pytest.approx(5 / (a[hit[-1], 0] - a[hit[0] - 1, 0]))


def test_x_range_and_default_interval(run):
    inner = run.diagnostics[1]
    assert inner.interval_steps == round(1e-3 / DT)   # the thesis' 1e-3 s by default
    m = inner.measured()
    assert m["inner.total"] == 4                       # the particle at x = 0 is outside
    assert math.isnan(m["inner.t_all"]) and math.isnan(m["inner.t_90"])
    for k, (_, h) in zip([1, 2, 3, 5], DROPS[1:], strict=True):
        lag = inner.t_cross[k] - math.sqrt(2 * h / G)
        assert -2 * DT <= lag <= 1e-3 + 2 * DT       # resolved to the sampling interval


def test_stop_when_empty_ends_the_run():
    sim = simulate(discharge_config([{"kind": "flow", "line_y": 0.0, "every": 1e-3,
                                      "stop_when_empty": True}], duration=0.3))
    flow = sim.diagnostics[0]
    assert sim.step < sim.n_steps
    assert "have crossed" in sim.stop_reason
    assert sim.time == pytest.approx(flow.measured()["flow.t_all"], abs=1e-12)
    assert sim.time < math.sqrt(2 * 0.06 / G) + 1e-3 + 2 * DT


def test_stop_when_idle_ends_the_run_once_the_flow_stopped():
    # crossings at 0.032, 0.045, 0.063, 0.089 and 0.110 s (gaps < 0.04 s, counting from the
    # start): the run ends 0.04 s after the last one, at the first sample at or after it
    sim = simulate(discharge_config([{"kind": "flow", "line_y": 0.0, "every": 1e-3,
                                      "stop_when_idle": 0.04}], duration=0.3))
    last = sim.diagnostics[0].measured()["flow.t_all"]
    assert sim.step < sim.n_steps and "no particle crossed" in sim.stop_reason
    assert 0.04 <= sim.time - last < 0.04 + 1e-3 + 2 * DT


def test_params_errors_name_the_key():
    raw = discharge_config([{"kind": "flow", "line_y": 0.0, "x_range": [0.2, 0.1]}])
    with pytest.raises(ConfigError, match=r"diagnostics\.0.*x_range"):
        build(raw)
    raw = discharge_config([{"kind": "flow", "line_y": 0.0, "line": 1.0}])
    with pytest.raises(ConfigError, match="line"):
        build(raw)
