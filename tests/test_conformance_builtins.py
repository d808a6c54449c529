"""Every built-in plugin (everything the 'builtin' entry point publishes, so new models are
covered automatically) passes the conformance suite.

The sub-models' engine checks compile one slot-engine combination per sub-model and
dimension; two representatives (a normal and a tangential slot) run by default, the others
are marked slow (``pytest -m slow`` or ``granflow check-plugin --all`` runs them)."""
from __future__ import annotations

import pytest

from granflow.testing.conformance import cases

REPRESENTATIVE = {"submodel.normal.hertz", "submodel.tangential.linear_history"}


def _params():
    out = []
    for c in cases("builtin"):
        slow = (c.target.kind == "submodel" and c.check.engine
                and c.target.label not in REPRESENTATIVE)
        out.append(pytest.param(c, id=c.id, marks=[pytest.mark.slow] if slow else []))
    return out


@pytest.mark.parametrize("case", _params())
def test_builtin_plugin_conforms(case):
    case.run()
