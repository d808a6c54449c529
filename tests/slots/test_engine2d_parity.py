"""The slot engine in 2D reproduces the whole-law engine (to round-off) when given the same
law as slots: Hooke normal, PFC viscous dashpots, PFC shear spring (Coulomb on the spring
force, dashpot off while sliding), full-radius lever arms.

Whole module: an engine-vs-engine comparison, skipped once the whole-law engine is gone
(what it measured: docs/slot-engine.md, "Migration from the whole-law engine"); the same
collisions on the slot engine alone are checked against conservation laws in
tests/models/test_conservation.py (the short form translates to these slots)."""
from __future__ import annotations

import copy

import numpy as np
import pytest

Simulation = pytest.importorskip("granflow.engine.simulation",
                                 reason="the whole-law engine is retired").Simulation

from granflow.config import validate  # noqa: E402
from granflow.engine.slot_simulation import SlotSimulation  # noqa: E402
from tests.conftest import two_balls  # noqa: E402
from tests.slots.forms import as_slots  # noqa: E402

pytestmark = pytest.mark.whole_law


@pytest.mark.parametrize("y1, friction, beta_s", [(0.0, 0.0, 0.0), (0.4, 0.3, 0.0),
                                                   (0.7, 0.05, 0.2)])
def test_oblique_collision_matches_the_whole_law_engine(y1, friction, beta_s):
    raw = two_balls(beta_n=0.2, friction=friction, y1=y1, spin_fixed=False, diagnostics=[])
    raw["damping"][0]["beta_s"] = beta_s
    legacy = Simulation(validate(copy.deepcopy(raw)))
    legacy.run()
    slots = SlotSimulation(validate(as_slots(raw)))
    slots.run()
    assert slots.step == legacy.step
    a, b = legacy.state, slots.state.P
    scale = np.abs(a.vel).max()
    assert np.abs(b.vel - a.vel).max() <= 1e-12 * scale
    assert np.abs(b.omg[:, 0] - a.omg).max() <= 1e-12 * max(np.abs(a.omg).max(), 1.0)
    assert np.abs(b.pos - a.pos).max() <= 1e-12 * np.abs(a.pos).max()
    if friction and y1:
        assert np.abs(a.omg).max() > 0  # the oblique case does test the tangential law
