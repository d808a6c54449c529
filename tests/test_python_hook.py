"""The `python` diagnostic: a plain Python function called at an interval, reading the state
(read-only) and writing extra datasets."""
from __future__ import annotations

import h5py
import numpy as np
import pytest

from granflow.experiment import run_experiment
from tests.conftest import build, two_balls

HOOKS = '''
import numpy as np

def start(state, out, scale):
    out.table("initial", {"x": np.array(state.positions[:, 0])})

def gap(state, out, scale):
    d = float(np.hypot(*(state.positions[0] - state.positions[1])))
    out.record(t=state.time, gap=scale * (d - state.radii.sum()), contacts=state.contacts)

def finish(state, out, scale):
    out.timeseries("final", {"vx": np.array(state.velocities[:, 0])})

def vandal(state, out, scale):
    state.positions[0, 0] = 1.0
'''


def _cfg(tmp_path, function="gap", every_steps=50):
    path = tmp_path / "hooks.py"
    path.write_text(HOOKS)
    raw = two_balls(duration=4e-4, diagnostics=[
        {"kind": "python", "function": f"{path}:{function}", "every_steps": every_steps,
         "name": "probe", "on_start": "start", "on_finish": "finish",
         "kwargs": {"scale": 1000.0}}])
    return build(raw)


def test_hook_records_rows_and_datasets(tmp_path):
    out = tmp_path / "run.h5"
    res = run_experiment(_cfg(tmp_path), out, echo=lambda *a: None, progress=False)
    hook = res.sim.diagnostics[0]
    assert hook.calls == res.sim.n_steps // 50
    assert "probe.gap" in res.measured and "probe.contacts" in res.measured
    with h5py.File(out) as f:
        t = f["timeseries/probe/t"][:]
        gap = f["timeseries/probe/gap"][:]
        assert len(t) == hook.calls and np.all(np.diff(t) > 0)
        assert gap.min() < 0 < gap.max()  # the balls overlapped, in mm (kwargs passed)
        assert f["tables/initial/x"].shape == (2,)
        assert f["timeseries/final/vx"].shape == (2,)


def test_state_view_is_read_only(tmp_path):
    from granflow.plugin_api import DiagnosticError

    # the hook's own ValueError, reported as the hook's failure with its name and time
    with pytest.raises(DiagnosticError, match=r"read-only.*at step \d+, t = "):
        run_experiment(_cfg(tmp_path, "vandal"), None, echo=lambda *a: None, progress=False)


def test_module_function_spec_and_errors(tmp_path):
    raw = two_balls(duration=2e-4, diagnostics=[
        {"kind": "python", "function": "granflow.testing.hooks:probe", "every_steps": 10}])
    res = run_experiment(build(raw), None, echo=lambda *a: None, progress=False)
    assert res.measured["python.kinetic_energy"] > 0
    from granflow.config import ConfigError

    with pytest.raises(ConfigError, match="module:function"):
        build(two_balls(diagnostics=[{"kind": "python", "function": "no_colon"}]))
    with pytest.raises(ValueError, match="has no function 'nope'"):
        from granflow.experiment import build_simulation

        build_simulation(build(two_balls(diagnostics=[
            {"kind": "python", "function": "granflow.testing.hooks:nope"}])))
