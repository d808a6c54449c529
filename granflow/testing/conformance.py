"""pytest-facing helpers: base classes to subclass (pandas style) and a parametrizer
(scikit-learn style), both yielding one test per (plugin, check) with ids such as
``contact_model.hooke-C6_equal_and_opposite`` (so ``pytest -k C6`` works)."""
from __future__ import annotations

from dataclasses import dataclass

import pytest

from granflow.testing.runner import checks_for, run_check
from granflow.testing.targets import Target, resolve


@dataclass(eq=False)
class Case:
    """One check on one plugin; ``run()`` turns the outcome into a pytest outcome."""

    target: Target
    check: object

    @property
    def id(self) -> str:
        return f"{self.target.label}-{self.check.id}"

    def run(self):
        r = run_check(self.target, self.check)
        if r.status == "skipped":
            pytest.skip(r.message)
        if r.status == "xfailed":
            pytest.xfail(r.message)
        if r.status in ("failed", "error", "xpassed"):
            pytest.fail(f"{self.id}\n  {r.message}", pytrace=False)
        return r


def cases(targets=None, select=None, engine: bool = True) -> list[Case]:
    """Cases for targets: plugin classes, Target objects or names (plugin / entry point /
    distribution, see :func:`granflow.testing.resolve`); None: every installed plugin."""
    if targets is None or isinstance(targets, str) or (
            isinstance(targets, (list, tuple)) and all(isinstance(t, str) for t in targets)):
        names = [targets] if isinstance(targets, str) else targets
        res = resolve(list(names) if names else None)
        if res.problems and names:
            raise pytest.UsageError("granflow conformance: " + "; ".join(res.problems))
        tlist = res.targets
    else:
        tlist = [t if isinstance(t, Target) else Target.from_class(t) for t in targets]
    return [Case(t, c) for t in tlist for c in checks_for(t.kind, select, engine)]


def parametrize_conformance(targets=None, select=None, engine: bool = True):
    """Decorator: parametrize a test taking ``case`` over every (plugin, check) pair::

        @parametrize_conformance("my-distribution")
        def test_conformance(case):
            case.run()
    """
    cs = cases(targets, select, engine)
    return pytest.mark.parametrize("case", cs, ids=[c.id for c in cs])


class PluginConformance:
    """Subclass, set ``plugin`` (a class or an installed plugin name) and optionally
    ``examples`` (replacing the plugin's own), ``expected_failures`` ({check id: reason}),
    ``select`` (check ids to run) and ``engine`` (False: skip the checks that run the engine).
    pytest then runs one ``test_law[<check id>]`` per check."""

    plugin: type | str | None = None
    kind: str | None = None
    examples: tuple = ()
    expected_failures: dict = {}
    select: list[str] | None = None
    engine: bool = True
    _targets: dict = {}

    @classmethod
    def _target(cls) -> Target:
        if cls not in PluginConformance._targets:
            plugin = cls.plugin
            if isinstance(plugin, str):
                from granflow.plugin_api.registry import get_registry

                reg = get_registry()
                kinds = [cls.kind] if cls.kind else list(reg.plugins)
                found = [reg.plugins[k][plugin] for k in kinds if plugin in reg.plugins[k]]
                if not found:
                    raise pytest.UsageError(f"{cls.__name__}: no installed plugin '{plugin}'")
                plugin = found[0]
            PluginConformance._targets[cls] = Target.from_class(
                plugin, kind=cls.kind, examples=cls.examples, xfail=cls.expected_failures)
        return PluginConformance._targets[cls]

    def pytest_generate_tests(self, metafunc):
        if "granflow_law" in metafunc.fixturenames and type(self).plugin is not None:
            t = type(self)._target()
            chks = checks_for(t.kind, type(self).select, type(self).engine)
            cs = [Case(t, c) for c in chks]
            metafunc.parametrize("granflow_law", cs, ids=[c.id for c in cs])

    def test_law(self, granflow_law):
        granflow_law.run()


class ContactModelConformance(PluginConformance):
    kind = "contact_model"


class DampingConformance(PluginConformance):
    kind = "damping"


class WallDriverConformance(PluginConformance):
    kind = "wall_driver"


class DiagnosticConformance(PluginConformance):
    kind = "diagnostic"
