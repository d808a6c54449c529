"""The runner of the conformance suite: :func:`run_checks` runs the registered checks on
targets and returns :class:`CheckResult` rows; the pytest plugin and ``granflow check-plugin``
are thin layers over it (no pytest needed here)."""
from __future__ import annotations

import time
import traceback
from collections.abc import Callable
from dataclasses import dataclass, field

from granflow.testing.core import CHECKS, Check, LawBroken, Skipped
from granflow.testing.targets import Target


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
        # importing a check module registers its checks; the contract checks first: the
        # others are skipped when they fail
        from granflow.testing import checks_contract  # noqa: F401, I001
        from granflow.testing import (  # noqa: F401
            checks_contact,
            checks_damping,
            checks_diagnostic,
            checks_submodel,
            checks_walls,
        )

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
    out = []
    for t in targets:
        t = t if isinstance(t, Target) else Target.from_class(t)
        for chk in checks_for(t.kind, select, engine):
            r = run_check(t, chk)
            out.append(r)
            if on_result:
                on_result(r)
    return out
