"""Every built-in plugin (everything the 'builtin' entry point publishes, so new models are
covered automatically) passes the conformance suite."""
from __future__ import annotations

from granflow.testing import parametrize_conformance


@parametrize_conformance("builtin")
def test_builtin_plugin_conforms(case):
    case.run()
