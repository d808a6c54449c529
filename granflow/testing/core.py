"""The checks of the conformance suite and their outcomes (no pytest needed here).

A *check* is a function ``check(target) -> list[str] | None`` registered with :func:`check`
for one plugin kind. It raises :class:`LawBroken` (the law, the inputs and what was seen) when
the plugin breaks the law, :class:`Skipped` when the check does not apply, and may return notes.
This module imports nothing from the rest of the suite: the check modules and
:mod:`granflow.testing.targets` build on it, and :mod:`granflow.testing.runner` runs the checks.
"""
from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

KINDS = ("contact_model", "damping", "wall_driver", "diagnostic", "submodel")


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
