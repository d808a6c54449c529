"""unbalanced: the force ratio of a settling bed falls by orders of magnitude, stop_below ends
the run early, and the report says whether the criterion was met."""
from __future__ import annotations

import math

import numpy as np
import pytest
from granflow_plugins.diagnostics.unbalanced import ratio_of

from tests.diagnostics import ball, base, simulate, wall


def bed(diagnostics, duration):
    """20 disks (radii 4.5..5.5 mm) dropped a little into a box, in staggered rows."""
    parts = []
    for row in range(4):
        for c in range(5):
            r = 0.0045 + 0.001 * ((row * 5 + c) * 0.37 % 1)
            parts.append(ball(0.007 + c * 0.0115 + (0.004 if row % 2 else 0),
                              0.006 + row * 0.0115, r=r))
    return base(parts, [wall("box", [(0, 0.08), (0, 0), (0.065, 0), (0.065, 0.08)])],
                diagnostics, duration=duration, beta_n=0.5, beta_s=0.3, friction=0.3, kn=1e5)


def test_ratio_falls_as_the_bed_settles_and_the_run_stops():
    sim = simulate(bed([
        {"kind": "unbalanced", "every_steps": 200, "stop_below": 1e-4, "min_time": 0.05},
        {"kind": "unbalanced", "mode": "max", "every_steps": 200},
    ], duration=1.0))
    mean, top = sim.diagnostics
    r = np.array(mean.rows)[:, 0]
    t = np.array(mean.t)
    assert np.isinf(r[0])                               # falling: no contacts yet
    early = r[(t > 0.04) & (t < 0.07)]
    assert np.all(np.isfinite(early)) and early.min() > 1e-2
    assert r[-1] < 1e-4 and r[-1] < 1e-3 * early.min()
    # stopped at the first sample below the limit, long before the end
    assert sim.step < sim.n_steps
    assert np.all(r[(t >= 0.05 - 1e-12)][:-1] >= 1e-4)
    assert "ratio" in sim.stop_reason and "< 0.0001" in sim.stop_reason
    m = mean.measured()
    assert m["unbalanced.met"] == 1.0 and m["unbalanced.ratio"] == r[-1]
    assert m["unbalanced.contacts"] >= 20
    # max |F| / mean |f| >= mean |F| / mean |f|, sampled at the same steps
    rm = np.array(top.rows)[:, 0]
    assert len(rm) == len(r) and np.all(rm[1:] >= r[1:])
    assert "criterion met" in mean.report()[0]


def test_time_limit_reached_without_meeting_the_criterion():
    sim = simulate(bed([{"kind": "unbalanced", "every_steps": 300, "stop_below": 1e-30}],
                       duration=0.03))
    d = sim.diagnostics[0]
    assert sim.step == sim.n_steps and sim.stop_reason is None
    assert d.measured()["unbalanced.met"] == 0.0
    assert "NOT met" in d.report()[0] and "time limit reached" in d.report()[0]


def test_ratio_definition():
    fu = np.array([1.0, 3.0])
    fc = np.array([2.0, 6.0])
    assert ratio_of(fu, fc, "mean") == pytest.approx(0.5)
    assert ratio_of(fu, fc, "max") == pytest.approx(0.75)
    assert ratio_of(fu, np.zeros(0), "mean") == math.inf
    assert math.isnan(ratio_of(np.zeros(0), fc, "mean"))
