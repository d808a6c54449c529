"""Every built-in plugin (everything the 'builtin' entry point publishes, so new models are
covered automatically) passes the conformance suite.

The sub-models' engine checks compile one slot-engine combination per sub-model and
dimension (about 20 s each on 2 cores); they are marked slow (``pytest -m slow`` or
``granflow check-plugin --all`` runs them). The default run still puts the slot engine
through the same engine checks in 2D and 3D on the example third-party sub-model (its own
test suite, run by .ci/run) and in tests/slots."""
from __future__ import annotations

import pytest

from granflow.testing.conformance import cases


def _params():
    out = []
    for c in cases("builtin"):
        slow = c.target.kind == "submodel" and c.check.engine
        out.append(pytest.param(c, id=c.id, marks=[pytest.mark.slow] if slow else []))
    return out


@pytest.mark.parametrize("case", _params())
def test_builtin_plugin_conforms(case):
    case.run()
