"""The shipped small hopper configs end to end: fill and settle (stops by the unbalanced-force
criterion), discharge without the insert (empties completely), vibrated discharge with the
insert (a flow curve in the HDF5 output, plotted)."""
from __future__ import annotations

import h5py
import numpy as np
import pytest

from granflow.config.loader import apply_overrides, read_yaml, validate
from granflow.experiment import run_experiment
from granflow.io import checkpoint
from tests.conftest import CONFIGS

SMALL = CONFIGS / "hopper" / "small"


def _cfg(name: str, tmp, overrides=()):
    raw = apply_overrides(read_yaml(SMALL / name), [f"output.path={tmp / name}.h5", *overrides])
    raw["diagnostics"] = [d for d in raw["diagnostics"] if d["kind"] != "pictures"]
    return validate(raw)


def _quiet(*_):
    pass


@pytest.fixture(scope="module")
def filled(tmp_path_factory):
    """small/fill.yaml as shipped (its pictures left out): the loaded state of the others."""
    tmp = tmp_path_factory.mktemp("hopper")
    res = run_experiment(_cfg("fill.yaml", tmp), tmp / "fill.h5", echo=_quiet, progress=False)
    return tmp, res


def test_fill_reaches_porosity_and_stops_by_the_ratio_criterion(filled):
    tmp, res = filled
    sim = res.sim
    g = sim.generation
    # generation: the target porosity (thesis Eq. 5.1 over the vessel minus the insert; 0.22
    # in the small version, see its config)
    assert abs(g.porosity - 0.22) < 0.005
    assert 1000 < len(sim.state.pos) < 1100
    # stopped by the unbalanced-force criterion, after min_time and before the time limit
    assert sim.stop_reason is not None and "ratio" in sim.stop_reason
    assert res.measured["unbalanced.met"] == 1.0
    assert res.measured["unbalanced.ratio"] < 1e-2
    assert 0.05 <= sim.time < 0.5
    # the porosity diagnostic sees the target (disks cut by walls are clipped exactly)
    assert abs(res.measured["porosity.final"] - 0.22) < 0.005
    # settled under gravity: the walls carry the weight (within 5 %: at a ratio of 1e-2 the bed
    # still decelerates a little), the lid nothing (not a jammed packing)
    m = res.measured
    st = sim.state
    weight = st.mass.sum() * 9.81
    total = sum(m[f"wall_forces.{w}.fy"] for w in ("vessel", "insert", "lid", "bottom"))
    assert total == pytest.approx(-weight, rel=0.05)
    assert m["wall_forces.lid.f"] < 1e-3 * weight
    # and exactly (action = reaction): forces on the walls = weight - sum of resultants
    assert sim.wall_forces()[:, 1].sum() == pytest.approx(-weight - st.frc[:, 1].sum(), rel=1e-9)
    assert sim.wall_forces()[:, 0].sum() == pytest.approx(-st.frc[:, 0].sum(), abs=1e-9 * weight)
    # every particle is still inside the vessel
    from granflow.geometry import polygon

    vessel = sim.regions["vessel"]
    assert polygon.contains(vessel, sim.state.pos).all()
    saved = checkpoint.load(checkpoint.path_for(tmp / "fill.h5"))
    assert saved.finished


def test_vibrated_discharge_writes_and_plots_a_flow_curve(filled, tmp_path):
    tmp, _ = filled
    ckpt = checkpoint.path_for(tmp / "fill.h5")
    cfg = _cfg("discharge_50hz.yaml", tmp_path,
               [f"start_from.checkpoint={ckpt}", "integration.duration=0.25"])
    res = run_experiment(cfg, tmp_path / "d.h5", echo=_quiet, progress=False)
    with h5py.File(tmp_path / "d.h5") as f:
        flow = {k: f["timeseries/flow"][k][()] for k in f["timeseries/flow"]}
    assert flow["cumulative"][-1] > 20  # particles left through the outlet
    assert np.all(np.diff(flow["cumulative"]) >= 0)
    assert flow["cumulative"][-1] == res.measured["flow.total"]
    # the insert moved as the driver says: x = x_peak sin(omega t) with v_peak = 0.01 m/s
    seg = res.sim.segments_of("insert")[0]
    x_peak = 0.01 / (2 * np.pi * 50.0)
    dx = res.sim.state.wa[seg, 0] - (-0.17)
    assert dx == pytest.approx(x_peak * np.sin(2 * np.pi * 50.0 * res.sim.time), abs=1e-9)
    from granflow.viz.flow_curves import plot_flow_curves

    png = plot_flow_curves([tmp_path / "d.h5"], out=tmp_path / "flow.png")
    assert png.stat().st_size > 5000


@pytest.mark.slow
def test_hopper_without_insert_discharges_completely(tmp_path):
    res = run_experiment(_cfg("fill_no_insert.yaml", tmp_path), tmp_path / "f.h5",
                         echo=_quiet, progress=False)
    ckpt = checkpoint.path_for(tmp_path / "f.h5")
    cfg = _cfg("discharge_no_insert.yaml", tmp_path, [f"start_from.checkpoint={ckpt}"])
    res = run_experiment(cfg, tmp_path / "d.h5", echo=_quiet, progress=False)
    n = len(res.sim.state.pos)
    # stop_when_empty ended the run: every particle crossed the outlet line, counted once
    assert res.sim.stop_reason is not None and "crossed" in res.sim.stop_reason
    assert res.measured["flow.total"] == n
    assert res.sim.time < 5.0
