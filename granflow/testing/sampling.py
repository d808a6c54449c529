"""Randomized inputs for the checks: hypothesis when it is installed (shrinking a failure to
a minimal example, reproducible: derandomized, no database), else a seeded numpy sampler."""
from __future__ import annotations

import zlib
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class floats:  # noqa: N801 - reads like a hypothesis strategy
    lo: float
    hi: float


@dataclass(frozen=True)
class choice:  # noqa: N801
    options: list


def _has_hypothesis() -> bool:
    try:
        import hypothesis  # noqa: F401
    except ImportError:
        return False
    return True


def run(_fn, n: int = 20, key: str = "", shrink: bool = True, **spaces) -> None:
    """Call ``fn(**sample)`` for ``n`` samples; a failure is re-raised (with hypothesis: for
    the smallest failing inputs found, unless ``shrink`` is False)."""
    if _has_hypothesis():
        _run_hypothesis(_fn, n, spaces, shrink)
    else:
        _run_numpy(_fn, n, key, spaces)


def _run_hypothesis(fn, n, spaces, shrink):
    from hypothesis import HealthCheck, Phase, given, settings
    from hypothesis import strategies as st

    strats = {}
    for k, s in spaces.items():
        if isinstance(s, floats):
            strats[k] = st.floats(s.lo, s.hi, allow_nan=False, allow_infinity=False)
        else:
            strats[k] = st.sampled_from(list(s.options))

    @settings(max_examples=n, derandomize=True, database=None, deadline=None,
              suppress_health_check=list(HealthCheck),
              phases=[Phase.explicit, Phase.generate] + ([Phase.shrink] if shrink else []))
    @given(**strats)
    def wrapped(**kw):
        fn(**kw)

    try:
        wrapped()
    except Exception as exc:
        if type(exc).__name__ not in ("Flaky", "FlakyFailure"):
            raise
        from granflow.testing.core import LawBroken

        subs = getattr(exc, "exceptions", ()) or ()
        first = str(subs[0]) if subs else str(exc)
        raise LawBroken("deterministic (no hidden state)",
                        "the same inputs gave a failure once and not when repeated, so the "
                        "plugin keeps state between calls; first failure:\n      "
                        + first.replace("\n", "\n      ")) from None


def _run_numpy(fn, n, key, spaces):
    rng = np.random.default_rng(zlib.crc32(key.encode()))
    for _ in range(n):
        kw = {}
        for k, s in spaces.items():
            if isinstance(s, floats):
                kw[k] = float(rng.uniform(s.lo, s.hi))
            else:
                kw[k] = s.options[int(rng.integers(len(s.options)))]
        fn(**kw)
