"""Diagnostic checks: observing a run must not change it; the Python-level API works."""
from __future__ import annotations

import math

import numpy as np

from granflow.testing.core import LawBroken, check

K = "diagnostic"


def _state(sim):
    st = sim.state
    return {"positions": st.pos, "velocities": st.vel, "spins": st.omg, "forces": st.frc,
            "wall points": st.wa, "wall velocities": st.W.vel, "time": np.array([sim.time])}


@check(K, "G1_does_not_change_the_run", "a run with and without the diagnostic is "
       "bit-identical", engine=True)
def g1_identical(target):
    from granflow.testing.checks_walls import base_scenario
    from granflow.testing.scenarios import build_sim

    steps = 1500
    ref = build_sim(target, base_scenario(steps))
    ref.run()
    want = {k: np.array(v, copy=True) for k, v in _state(ref).items()}
    notes = []
    for p in target.param_examples():
        raw = base_scenario(steps)
        raw["diagnostics"] = [p.model_dump(mode="json")]
        sim = build_sim(target, raw)
        sim.run()
        for name, a in _state(sim).items():
            if not np.array_equal(a, want[name]):
                diff = np.abs(np.asarray(a, float) - want[name])
                raise LawBroken("diagnostics do not change the simulation",
                                f"after {steps} steps the {name} differ from a run without the "
                                f"diagnostic (largest difference {np.nanmax(diff):.3g}; kernel "
                                f"{sim.selection.describe()} vs {ref.selection.describe()})",
                                {"params": p.model_dump(mode="json")})
        d = sim.diagnostics[0]
        measured = d.measured()
        if not isinstance(measured, dict) or not all(
                isinstance(k, str) and isinstance(v, (int, float)) and not isinstance(v, bool)
                for k, v in measured.items()):
            raise LawBroken("the diagnostic API is respected",
                            f"measured() must return {{name: float}}, got {measured!r}")
        report = d.report()
        if not isinstance(report, list) or not all(isinstance(x, str) for x in report):
            raise LawBroken("the diagnostic API is respected",
                            f"report() must return a list of str, got {report!r}")
        bad = [k for k, v in measured.items() if not math.isfinite(float(v))]
        if bad:
            notes.append(f"non-finite measured values: {bad[:5]}")
        _finish_writes(sim, d, p)
    return notes


def _finish_writes(sim, d, p):
    """finish() with a real output writer must succeed and produce a readable file."""
    import tempfile
    from pathlib import Path

    import h5py

    from granflow.config.loader import dump_yaml
    from granflow.io.hdf5 import RunWriter

    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "out.h5"
        w = RunWriter(path, dump_yaml(sim.cfg), sim.registry.manifest())
        try:
            d.finish(sim, w)
        except Exception as exc:  # noqa: BLE001
            raise LawBroken("the diagnostic API is respected",
                            f"finish() with an output writer raised {type(exc).__name__}: {exc}",
                            {"params": p.model_dump(mode="json")}) from None
        finally:
            w.close()
        with h5py.File(path) as f:
            f.visit(lambda name: None)
