"""The whole-law engine (``granflow.engine.simulation``), being retired, for the tests that
compare the slot engine with it (marked ``@pytest.mark.whole_law``).

``Simulation`` is None once that module is gone; ``tests/conftest.py`` then skips every
``whole_law`` test with ``REASON``. What those comparisons measured, and the last commit at
which they ran, is in docs/slot-engine.md ("Migration from the whole-law engine")."""
from __future__ import annotations

try:
    from granflow.engine.simulation import Simulation
except ImportError:  # retired: the comparisons cannot run
    Simulation = None

AVAILABLE = Simulation is not None
REASON = ("compares the slot engine with the whole-law engine (granflow.engine.simulation), "
          "which is retired; docs/slot-engine.md, 'Migration from the whole-law engine', "
          "gives what it measured")
