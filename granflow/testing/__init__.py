"""granflow's plugin conformance suite (public and versioned: ``SUITE_VERSION``).

Three ways to run it on a plugin (details in docs/writing-a-contact-model.md):

* ``granflow check-plugin NAME`` -- a readable report for an installed plugin, entry point or
  distribution;
* pytest: ``pytest --granflow-target=NAME`` (the ``granflow`` pytest plugin, inert otherwise),
  or in your own tests a base class / parametrizer::

      from granflow.testing import ContactModelConformance, parametrize_conformance

      class TestMyLaw(ContactModelConformance):
          plugin = MyLaw                      # or its installed name

      @parametrize_conformance("my-distribution")
      def test_conformance(case):
          case.run()

* from Python: ``run_checks([MyLaw])`` returns one :class:`CheckResult` per check.

Check ids (``C1_contract``, ``C6_equal_and_opposite``, ...) are stable within a suite version;
a failure raises :class:`LawBroken`, whose message names the law and the inputs.
"""
from granflow.testing.core import CHECKS, Check, LawBroken, Skipped
from granflow.testing.runner import CheckResult, checks_for, run_check, run_checks
from granflow.testing.targets import Target, resolve

SUITE_VERSION = "1.0"

__all__ = [
    "CHECKS", "Check", "CheckResult", "LawBroken", "SUITE_VERSION", "Skipped", "Target",
    "checks_for", "resolve", "run_check", "run_checks",
    "ContactModelConformance", "DampingConformance", "WallDriverConformance",
    "DiagnosticConformance", "PluginConformance", "parametrize_conformance",
]


def __getattr__(name):  # the pytest-facing helpers import pytest lazily
    if name in ("ContactModelConformance", "DampingConformance", "WallDriverConformance",
                "DiagnosticConformance", "PluginConformance", "parametrize_conformance",
                "Case", "cases"):
        from granflow.testing import conformance

        return getattr(conformance, name)
    raise AttributeError(name)
