"""Shared builders for test configs (plain dicts, validated by granflow.config.validate)."""
from __future__ import annotations

import copy
import os
from pathlib import Path

import pytest

from granflow.config import validate


def _first_numba_compilation():
    """numba registers some of its types lazily, at its first compilation. Do that now: a
    first compilation inside pytester's in-process runs (which restore sys.modules after each
    run) would register them again later ("duplicate registration for PolynomialType"), and
    the tests that use pytester would depend on which test ran first."""
    from numba import njit

    njit(lambda x: x + 1.0)(1.0)


_first_numba_compilation()

# the tests ask for exact thread counts (e.g. 1 and 2 threads give bit-identical runs): no
# reduction for other busy processes (engine/threads.py); tests/test_threads.py turns it on
os.environ.setdefault("GRANFLOW_ADAPT_THREADS", "0")

ROOT = Path(__file__).resolve().parent.parent
CONFIGS = ROOT / "configs"


def two_balls(beta_n=0.0, notension=False, dt=1e-6, duration=1.5e-3, friction=0.0, ks=1e8,
              y1=0.0, diagnostics=None, spin_fixed=True, extra_damping=(), speed=50.0):
    """Thesis case 2/3 geometry: d = 1 m balls, ball 0 offset by y1, placed 1 mm short of
    touching (instead of 2 m apart: same collision, fewer steps), moving at +-speed."""
    fix = ["spin"] if spin_fixed else []
    x0 = 0.5 * (1.0 - y1 * y1) ** 0.5 + 0.0005
    return {
        "materials": {"ball": {"density": 1.0, "friction": friction, "kn": 1e8, "ks": ks}},
        "particles": [
            {"x": -x0, "y": y1, "radius": 0.5, "material": "ball", "vx": speed, "fix": fix},
            {"x": x0, "y": 0.0, "radius": 0.5, "material": "ball", "vx": -speed, "fix": fix},
        ],
        "contact_model": {"kind": "hooke"},
        "damping": [{"kind": "viscous", "beta_n": beta_n, "notension": notension},
                    *extra_damping],
        "integration": {"dt": dt, "duration": duration},
        "diagnostics": diagnostics if diagnostics is not None else [{"kind": "collisions"}],
    }


def build(raw):
    return validate(copy.deepcopy(raw))


@pytest.fixture
def tmp_h5(tmp_path):
    return tmp_path / "run.h5"
