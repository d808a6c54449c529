"""Every contact model: no energy created, equal and opposite forces, frame invariance.

Randomised (hypothesis) over impact parameter, speed, radii, mass ratio, friction and spin;
example counts are small so the suite stays fast (one kernel per model, cached)."""
from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, Phase, given, settings
from hypothesis import strategies as st

from granflow.experiment import build_simulation
from tests.models.builders import build, pair

MODELS = ["hooke", "hertz", "hysteretic", "luding"]
CASE = st.fixed_dictionaries({
    "impact": st.floats(0.0, 0.9),
    "speed": st.floats(2.0, 50.0),
    "r2": st.floats(0.25, 0.75),
    "density2": st.floats(0.3, 3.0),
    "friction": st.sampled_from([0.0, 0.3, 1.0]),
    "spin_fixed": st.booleans(),
    "angle": st.floats(0.0, 2 * math.pi),
    "shift": st.tuples(st.floats(-50.0, 50.0), st.floats(-50.0, 50.0)),
})


def _run(model, case, angle=0.0, centre=(0.0, 0.0)):
    raw = pair(model, impact=case["impact"], speed=case["speed"], r2=case["r2"],
               density2=case["density2"], friction=case["friction"],
               spin_fixed=case["spin_fixed"], angle=angle, centre=centre, dt=5e-7)
    sim = build_simulation(build(raw))
    st_ = sim.state
    ke0 = sim.kinetic_energy()
    p0 = (st_.mass[:, None] * st_.vel).sum(axis=0)
    sim.run()
    p1 = (st_.mass[:, None] * st_.vel).sum(axis=0)
    rec = sim.diagnostics[0].table()
    return sim, ke0, p0, p1, rec


@pytest.mark.parametrize("model", MODELS)
@settings(max_examples=4, deadline=None, derandomize=True, database=None,
          phases=(Phase.explicit, Phase.generate),  # no shrinking: each example runs the engine
          suppress_health_check=[HealthCheck.too_slow])
@given(case=CASE)
def test_no_energy_created_momentum_conserved_frame_invariant(model, case):
    sim, ke0, p0, p1, rec = _run(model, case)
    assert len(rec["e_n"]) == 1, "one collision expected"
    ke1 = sim.kinetic_energy()
    # the leapfrog's own second-order error allows a little (~1e-5 at 100 steps per contact)
    assert ke1 <= ke0 * (1 + 1e-4), f"energy created: {ke0} -> {ke1}"
    scale = float(np.abs(sim.state.mass[:, None] * sim.state.vel).sum())
    assert np.all(np.abs(p1 - p0) <= 1e-12 * scale)  # forces equal and opposite
    # the same collision rotated and translated (the setup is rebuilt, so its coordinates
    # differ by round-off, which stick-slip transitions amplify a little)
    _, _, _, _, rec2 = _run(model, case, angle=case["angle"], centre=case["shift"])
    for k in ("e_n", "psi1", "psi2", "t_c"):
        a, b = float(rec[k][0]), float(rec2[k][0])
        assert b == pytest.approx(a, rel=1e-4, abs=1e-6), k
