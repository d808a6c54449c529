"""Runs that blow up (issue #14, class 3), through the real command line: a fixed dt above the
stability limit is refused before compiling; forced, the run stops with exit code 3 and a
report naming the step, the time, the particles and the likely cause, and its output stays
readable; a third-party plugin returning NaN is caught and named; an energy balance that
grows or drifts is flagged (granflow.engine.health, docs/reliability.md)."""
from __future__ import annotations

import copy
import re
import textwrap

import h5py
import numpy as np
import pytest

from granflow.config import validate
from granflow.engine import health
from granflow.engine.slot_simulation import SlotSimulation
from granflow.experiment import build_simulation
from granflow.io.snapshots import snapshot_count
from tests.conftest import two_balls
from tests.reliability._cli import assert_ended, granflow, write_config
from tests.slots.forms import as_slots
from tests.slots.test_engine3d import bed_raw


def _raw(**integration) -> dict:
    """48 spheres dropped on a floor (tests.slots.test_engine3d's bed: its kernel is shared),
    with a time series and snapshots, into an output."""
    raw = bed_raw(steps=400)
    raw["integration"] = {"dt": 2e-6, "steps": 400, **integration}
    raw["diagnostics"] = [{"kind": "energy", "every_steps": 50},
                          {"kind": "timeseries", "every_steps": 10,
                           "quantities": ["kinetic_energy", "contacts"]},
                          {"kind": "snapshots", "every_steps": 10}]
    return raw


def _limit(raw) -> float:
    limit, how = health.stability_limit(SlotSimulation(validate(copy.deepcopy(raw))))
    assert "time-step hint" in how
    return limit


@pytest.fixture(scope="module")
def ten_times(tmp_path_factory):
    """(config with dt = 10 x the stability limit, the limit)."""
    d = tmp_path_factory.mktemp("blowup")
    raw = _raw()
    limit = _limit(raw)
    raw["integration"]["dt"] = 10 * limit
    return write_config(d / "bed.yaml", raw), limit


def test_fixed_dt_ten_times_the_limit_is_refused_before_compiling(ten_times, tmp_path):
    cfg, limit = ten_times
    r = granflow("run", cfg, "-o", tmp_path / "run.h5")
    err = assert_ended(r, 2, "integration.dt", "stability limit", f"{limit:.4g}",
                       "time-step hint", "integration.allow_unstable_dt: true")
    assert "10 x the stability limit" in err
    assert "compiled" not in r.stdout and "loaded from cache" not in r.stdout
    assert not (tmp_path / "run.h5").exists()


def test_forced_unstable_run_stops_with_a_report_and_keeps_its_output(ten_times, tmp_path):
    cfg, _ = ten_times
    out = tmp_path / "run.h5"
    r = granflow("run", cfg, "-o", out, "--set", "integration.allow_unstable_dt=true")
    err = assert_ended(r, 3, "the run blew up", "config index", "likely cause",
                       "time step too large")
    assert "running anyway" in r.stdout
    step = int(re.search(r"stopped at step (\d+) \(t = ", err).group(1))
    assert 0 < step < 400
    assert re.search(r"particle\(s\) \d+", err)
    with h5py.File(out, "r") as f:  # everything written until then is readable
        summary = dict(f["summary"].attrs)
        assert "RunUnstable" in summary["failed"] and summary["step"] == step
        ke = f["timeseries/history/kinetic_energy"][()]
        assert 0 < len(ke) <= step // 10 + 1 and np.isfinite(ke[0])
        assert snapshot_count(f) >= 1


NAN_PLUGIN = '''
"""A third-party body damping with a bug: it returns NaN."""
from typing import Literal

import numpy as np
from numba import njit

from granflow.plugin_api import DampingScheme, PluginParams, hookimpl


class NanParams(PluginParams):
    kind: Literal["nan_damping"] = "nan_damping"


@njit
def damp(f, v, c):
    return np.nan


class NanDamping(DampingScheme):
    name = "nan_damping"
    Params = NanParams
    scope = "particle"
    damp = damp

    @classmethod
    def pack(cls, params):
        return np.zeros(1)


@hookimpl
def granflow_damping_schemes():
    return [NanDamping]
'''


def _install(site, module: str, source: str) -> None:
    """A plugin package on ``site`` (to go on PYTHONPATH), published through the granflow
    entry point as an installed distribution publishes it."""
    (site / f"{module}.py").write_text(textwrap.dedent(source))
    info = site / f"{module}-0.1.dist-info"
    info.mkdir(parents=True)
    (info / "METADATA").write_text(f"Metadata-Version: 2.1\nName: {module}\nVersion: 0.1\n")
    (info / "entry_points.txt").write_text(f"[granflow]\n{module} = {module}\n")


def test_a_plugin_returning_nan_is_caught_and_named(tmp_path):
    site = tmp_path / "site"
    site.mkdir()
    _install(site, "nanplug", NAN_PLUGIN)
    raw = _raw()
    raw["damping"] = [{"kind": "nan_damping"}]
    raw["diagnostics"] = raw["diagnostics"][1:2]  # the time series: no energy pass to compile
    cfg = write_config(tmp_path / "nan.yaml", raw)
    out = tmp_path / "run.h5"
    r = granflow("run", cfg, "-o", out, timeout=600, PYTHONPATH=str(site))
    assert_ended(r, 3, "not finite", "nan_damping from nanplug==0.1", "returning NaN",
                 "config index", "stopped at step")
    with h5py.File(out, "r") as f:
        assert "failed" in f["summary"].attrs


def test_energy_created_from_nothing_is_reported(monkeypatch):
    """The check itself, on a built (not compiled) run: a balance that grows by more than the
    largest energy term stops the run, naming the particles with the most kinetic energy."""
    sim = SlotSimulation(validate(_raw()))
    monitor = health.HealthMonitor(sim)
    terms = {"kinetic": 1.0, "strain": 0.0, "gravity_work": 0.0, "balance": 1.0}
    monkeypatch.setattr(sim, "energies", lambda: dict(terms))
    monitor.check(force=True)
    terms.update(kinetic=1.5, balance=1.5)  # grew by half of the largest term: still allowed
    monitor.check(force=True)
    terms.update(kinetic=5.0, balance=5.0)
    with pytest.raises(health.RunUnstable, match="energy growth") as exc:
        monitor.check(force=True)
    ke = sim.state.mass * (sim.state.vel ** 2).sum(axis=1)
    assert int(sim.ids[np.argmax(ke)]) in exc.value.particles


def test_a_particle_placed_at_a_runaway_speed_is_refused_before_the_first_step():
    raw = _raw()
    raw["particles"][7]["vz"] = 1e6
    sim = SlotSimulation(validate(raw))
    with pytest.raises(health.RunUnstable, match="particle 7 moves at 1e"):
        health.HealthMonitor(sim).check(before_run=True)


@pytest.mark.parametrize("rel, flagged", [(0.001, False), (0.029, False), (0.031, True),
                                          (float("nan"), True)])
def test_energy_drift_above_three_per_cent_is_flagged(rel, flagged):
    line = health.drift_warning({"energy.balance_error_relative": rel})
    assert (line is not None) == flagged
    if flagged:
        assert "energy balance drift" in line
    assert health.drift_warning({}) is None  # no energy diagnostic: nothing to flag


def _built(engine: str):
    """A built (not compiled) run on the slot engine: the 3D bed, the 2D two-ball case as
    slots, or as the short form (translated to slots by validate)."""
    if engine == "slots3d":
        return SlotSimulation(validate(_raw()))
    if engine == "slots2d":
        return SlotSimulation(validate(as_slots(two_balls())))
    sim = build_simulation(validate(two_balls()))
    assert isinstance(sim, SlotSimulation)
    return sim


ENGINES = ("slots3d", "slots2d", "short_form2d")


def _overlap(sim, depth: float) -> None:
    """Particles 0 and 1 (config order) at ``depth`` x the smaller radius, in the pair list."""
    st = sim.state
    a, b = sim.slot(0), sim.slot(1)
    r = st.rad[[a, b]]
    st.pos[b] = st.pos[a]
    st.pos[b, 0] += r.sum() - depth * r.min()
    st.pairs.i[0], st.pairs.j[0] = min(a, b), max(a, b)
    st.sim_i[1] = 1  # one candidate pair


@pytest.mark.parametrize("engine", ENGINES)
def test_an_overlap_beyond_half_the_radius_stops_the_run(engine):
    sim = _built(engine)
    monitor = health.HealthMonitor(sim)
    _overlap(sim, 0.3)
    monitor.check(force=True)
    _overlap(sim, 0.6)
    with pytest.raises(health.RunUnstable, match="overlap 0.6 x the smaller radius") as exc:
        monitor.check(force=True)
    assert exc.value.particles == [0, 1]


@pytest.mark.parametrize("engine", ENGINES)
def test_nan_and_runaway_speeds_are_found_in_2d_and_3d(engine):
    sim = _built(engine)
    st = sim.state
    monitor = health.HealthMonitor(sim)
    monitor.check(force=True)
    st.vel[sim.slot(1), 0] = 0.6 * st.rad[sim.slot(1)] / sim.dt
    with pytest.raises(health.RunUnstable, match="runaway speed: particle 1 ") as exc:
        monitor.check(force=True)
    assert exc.value.particles == [1]
    st.omg[sim.slot(0)] = np.nan
    with pytest.raises(health.RunUnstable, match="not finite.*particle\\(s\\) 0 "):
        monitor.check(force=True)


def test_a_run_that_starts_overlapping_may_keep_but_not_deepen_its_overlaps():
    """A checkpoint's (or a radius-expanded 2D bed's) starting overlaps are accepted."""
    sim = _built("slots3d")
    monitor = health.HealthMonitor(sim)
    monitor.may_start_overlapping = True
    _overlap(sim, 0.8)
    monitor.check(force=True)
    _overlap(sim, 0.95)  # below 1.25 x 0.8
    monitor.check(force=True)
    _overlap(sim, 1.05)
    with pytest.raises(health.RunUnstable, match="more than 1"):
        monitor.check(force=True)
