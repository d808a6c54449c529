"""Small Python-diagnostic hooks (``kind: python``) used by the conformance suite and the
docs: they only read the state."""
from __future__ import annotations

import numpy as np


def probe(state, out, **kwargs):
    """Record time, kinetic energy, mean height and the number of contacts."""
    out.record(t=state.time, kinetic_energy=state.kinetic_energy(),
               mean_y=float(np.mean(state.positions[:, 1])), contacts=state.contacts)
