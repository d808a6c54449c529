"""Checks, results and the runner of the conformance suite (no pytest needed here).

A *check* is a function ``check(target) -> list[str] | None`` registered with :func:`check`
for one plugin kind. It raises :class:`LawBroken` (the law, the inputs and what was seen) when
the plugin breaks the law, :class:`Skipped` when the check does not apply, and may return notes.
:func:`run_checks` runs them and returns :class:`CheckResult` rows; the pytest plugin and
``granflow check-plugin`` are thin layers over it.
"""
from __future__ import annotations

import time
import traceback
from collections.abc import Callable
from dataclasses import dataclass, field

KINDS = ("contact_model", "damping", "wall_driver", "diagnostic")


class LawBroken(AssertionError):
    """A plugin broke a conformance law. The message states the law, the inputs and the
    observation, e.g. ``law 'equal and opposite forces' broken: ... inputs: ... got: ...``."""

    def __init__(self, law: str, detail: str, inputs: dict | str | None = None):
        self.law = law
        self.detail = detail
        self.inputs = inputs
        text = f"law '{law}' broken: {detail}"
        if inputs:
            if isinstance(inputs, dict):
                inputs = ", ".join(f"{k}={_fmt(v)}" for k, v in inputs.items())
            text += f"\n    inputs: {inputs}"
        super().__init__(text)


class Skipped(Exception):  # noqa: N818 - reads as an outcome
    """The check does not apply to this plugin (the message says why)."""


def _fmt(v) -> str:
    if isinstance(v, float):
        return f"{v:.6g}"
    if isinstance(v, (list, tuple)) and v and all(isinstance(x, float) for x in v):
        return "[" + ", ".join(f"{x:.6g}" for x in v) + "]"
    return repr(v) if isinstance(v, str) else str(v)


@dataclass(frozen=True)
class Check:
    id: str  # e.g. "C6_equal_and_opposite"; stable, used in -k filters and conformance_xfail
    kind: str  # plugin kind it applies to
    law: str  # the law, in words
    func: Callable
    engine: bool = False  # runs simulations through the engine (compiles a fused kernel)

    def __call__(self, target):
        return self.func(target)


CHECKS: dict[str, list[Check]] = {k: [] for k in KINDS}


def check(kind: str, id: str, law: str, engine: bool = False):  # noqa: A002 - the check id
    """Register a check function for a plugin kind."""

    def deco(func):
        CHECKS[kind].append(Check(id, kind, law, func, engine))
        return func

    return deco


def checks_for(kind: str, select: list[str] | None = None, engine: bool = True) -> list[Check]:
    """The checks of a kind, optionally only those whose id contains one of ``select``."""
    _load_checks()
    out = [c for c in CHECKS[kind] if engine or not c.engine]
    if select:
        out = [c for c in out if any(s in c.id for s in select)]
    return out


_LOADED = False


def _load_checks() -> None:
    global _LOADED
    if not _LOADED:
        import importlib

        # the contract checks first: the others are skipped when they fail
        for mod in ("checks_contract", "checks_contact", "checks_damping", "checks_walls",
                    "checks_diagnostic"):
            importlib.import_module(f"granflow.testing.{mod}")

        _LOADED = True


@dataclass
class CheckResult:
    plugin: str  # "contact_model.hooke"
    check: str  # check id
    law: str
    status: str  # "passed", "failed", "error", "skipped", "xfailed", "xpassed"
    message: str = ""
    notes: list[str] = field(default_factory=list)
    seconds: float = 0.0

    @property
    def ok(self) -> bool:
        return self.status in ("passed", "skipped", "xfailed")


def run_check(target, chk: Check) -> CheckResult:
    """Run one check on one target, catching everything into a result row."""
    t0 = time.perf_counter()
    xfail = target.xfail.get(chk.id)
    res = CheckResult(target.label, chk.id, chk.law, "passed")
    try:
        dep = target.blocked(chk)
        if dep:
            raise Skipped(dep)
        notes = chk(target) or []
        res.notes = list(notes)
        if xfail:
            res.status = "xpassed"
            res.message = f"declared as an expected failure ({xfail}) but it passed"
    except Skipped as exc:
        res.status, res.message = "skipped", str(exc)
    except LawBroken as exc:
        res.status = "xfailed" if xfail else "failed"
        res.message = str(exc) + (f"\n    (declared expected failure: {xfail})" if xfail else "")
        target.failed.add(chk.id)
    except Exception as exc:  # noqa: BLE001 - a crash inside the plugin is a result too
        res.status = "xfailed" if xfail else "error"
        tb = traceback.format_exception(type(exc), exc, exc.__traceback__)
        res.message = (f"the check could not run: {type(exc).__name__}: {exc}\n"
                       + "".join(tb[-3:]).rstrip())
        target.failed.add(chk.id)
    res.seconds = time.perf_counter() - t0
    return res


def run_checks(targets, select: list[str] | None = None, engine: bool = True,
               on_result: Callable[[CheckResult], None] | None = None) -> list[CheckResult]:
    """Run every applicable check on each target (a :class:`~granflow.testing.targets.Target`
    or a plugin class)."""
    from granflow.testing.targets import Target

    out = []
    for t in targets:
        t = t if isinstance(t, Target) else Target.from_class(t)
        for chk in checks_for(t.kind, select, engine):
            r = run_check(t, chk)
            out.append(r)
            if on_result:
                on_result(r)
    return out
