"""Checkpoints: a run interrupted (Ctrl-C) and resumed gives bit-identical results to an
uninterrupted one -- positions, velocities, spins, contact history, diagnostics' series -- and
a config can start from another run's saved state."""
from __future__ import annotations

import os
import signal

import h5py
import numba
import numpy as np
import pytest

from granflow.engine.constants import I_NPAIRS
from granflow.engine.run_loop import RunInterrupted
from granflow.engine.slot_simulation import SlotSimulation
from granflow.experiment import build_simulation, resume_experiment, run_experiment
from granflow.io import checkpoint
from granflow.io.snapshots import snapshot_times
from tests.conftest import build
from tests.test_neighbours_bed import bed_config

INTERRUPT_STEP = 1700


def send_sigint(state, out, at_step=-1):
    """python-diagnostic hook: Ctrl-C (SIGINT to this process) at one chosen step."""
    if state.step == at_step:
        os.kill(os.getpid(), signal.SIGINT)


def _bed(at_step):
    # 1000 disks: multi-threaded, re-sorted by cell every 50 rebuilds (both must survive a
    # restart); energy bookkeeping and a time series are diagnostics with state to restore
    raw = bed_config(n=1000, width=0.5, duration=0.08)
    raw["diagnostics"] = [
        {"kind": "energy", "every_steps": 25},
        {"kind": "timeseries", "every_steps": 10,
         "quantities": ["kinetic_energy", "contacts", "particle.7.y", "particle.900.vx"]},
        {"kind": "snapshots", "every_steps": 500},
        {"kind": "python", "function": "tests.test_checkpoint:send_sigint", "every_steps": 100,
         "kwargs": {"at_step": at_step}},
    ]
    # two threads where numba has them (NUMBA_NUM_THREADS=1 runs it on one, not a failure)
    raw["threads"] = min(2, numba.config.NUMBA_NUM_THREADS)
    return build(raw)


def _arrays(sim):
    st = sim.state
    order = sim.in_config_order
    n = int(st.sim_i[I_NPAIRS])
    ids = sim.ids
    p = st.pairs._asdict()
    pairs = {(min(ids[i], ids[j]), max(ids[i], ids[j])): h.tobytes()
             for i, j, a, h in zip(p["i"][:n], p["j"][:n], p["act"][:n], p["hist"][:n],
                                   strict=True) if a}
    return order(st.pos), order(st.vel), order(st.omg), pairs


def _read(path):
    with h5py.File(path) as f:
        return ({k: f["timeseries/history"][k][()] for k in f["timeseries/history"]},
                f["timeseries/energy/balance"][()], snapshot_times(f).tolist(),
                f["particles/all/position/value"][3])


@pytest.mark.skipif(os.name == "nt", reason="SIGINT to self")
def test_interrupted_and_resumed_run_is_bit_identical(tmp_path):
    ref = run_experiment(_bed(-1), tmp_path / "ref.h5", echo=lambda *a: None, progress=False)
    assert ref.sim.resorts >= 2  # re-sorting happened (before and after the interruption)

    out = tmp_path / "cut.h5"
    lines = []
    with pytest.raises(RunInterrupted):
        run_experiment(_bed(INTERRUPT_STEP), out, echo=lines.append, progress=False)
    ckpt = checkpoint.path_for(out)
    assert any("resume with: granflow run --resume" in s for s in lines)
    saved = checkpoint.load(ckpt)
    assert saved.meta["step"] == INTERRUPT_STEP and not saved.finished
    res = resume_experiment(ckpt, echo=lambda *a: None, progress=False)
    assert res.sim.step == ref.sim.step

    a, b = _arrays(ref.sim), _arrays(res.sim)
    for x, y in zip(a[:3], b[:3], strict=True):
        assert np.array_equal(x, y)  # bit for bit
    assert a[3] == b[3]  # the same contacts with the same history bits
    ts_a, bal_a, snaps_a, pos_a = _read(tmp_path / "ref.h5")
    ts_b, bal_b, snaps_b, pos_b = _read(out)
    assert ts_a.keys() == ts_b.keys()
    for k in ts_a:
        assert np.array_equal(ts_a[k], ts_b[k]), k
    assert np.array_equal(bal_a, bal_b)
    assert snaps_a == snaps_b and np.array_equal(pos_a, pos_b)
    assert checkpoint.load(ckpt).finished
    with pytest.raises(checkpoint.CheckpointError, match="nothing to resume"):
        resume_experiment(ckpt, echo=lambda *a: None, progress=False)


def test_chunking_does_not_change_the_run():
    """Re-sorting is triggered by the kernel at a rebuild, not at Python's chunk boundaries
    (which follow wall time), so advancing in different chunk sizes gives the same bits."""
    cfg = _bed(-1)
    sims = []
    for chunks in ([3000], [7, 500, 1111, 1382]):
        sim = build_simulation(cfg)
        sim.start_diagnostics()
        for c in chunks:
            sim.advance(c)
        sims.append(sim)
    assert sims[0].resorts >= 2 and sims[0].resorts == sims[1].resorts
    for x, y in zip(_arrays(sims[0]), _arrays(sims[1]), strict=True):
        assert np.array_equal(x, y) if isinstance(x, np.ndarray) else x == y


def test_start_from_takes_particles_contacts_and_walls(tmp_path):
    raw = bed_config(n=300, duration=0.1)
    raw["diagnostics"] = []
    first = run_experiment(build(raw), tmp_path / "fill.h5", echo=lambda *a: None,
                           progress=False)
    ckpt = checkpoint.path_for(tmp_path / "fill.h5")
    nxt = bed_config(n=1, duration=0.001)
    nxt.pop("particles")
    # the first run's dt, so that both runs step alike
    nxt["integration"] = {**nxt["integration"], "dt": first.sim.dt}
    nxt["start_from"] = {"checkpoint": str(ckpt)}
    nxt["diagnostics"] = []
    cfg = build(nxt)
    assert cfg.contact is not None and isinstance(first.sim, SlotSimulation)  # slots, both
    with pytest.raises(ValueError, match="start_from|starts from"):
        SlotSimulation(cfg)  # the engine reads no files: the caller loads the checkpoint
    sim = SlotSimulation(cfg, start=checkpoint.load(ckpt))
    assert sim.adopted_contacts and sim.adopted_walls
    assert sim.time == 0.0
    assert np.array_equal(sim.in_config_order(sim.state.pos),
                          first.sim.in_config_order(first.sim.state.pos))
    # contacts carried over with their history: one more step of the new run equals one more
    # step of the saved run (to rounding), and the history is not zero
    for s in (sim, first.sim):
        s.advance(20)
    a, b = _arrays(first.sim), _arrays(sim)
    assert a[3].keys() == b[3].keys() and len(a[3]) > 100
    ha = np.array([np.frombuffer(a[3][k]) for k in a[3]])
    hb = np.array([np.frombuffer(b[3][k]) for k in a[3]])
    assert np.abs(ha).max() > 0
    assert np.abs(ha - hb).max() <= 1e-9 * np.abs(ha).max()
    assert np.abs(a[0] - b[0]).max() < 1e-12


def test_missing_and_foreign_checkpoints_are_clear_errors(tmp_path):
    with pytest.raises(checkpoint.CheckpointError, match="does not exist"):
        checkpoint.load(tmp_path / "nope.h5")
    with h5py.File(tmp_path / "x.h5", "w") as f:
        f["a"] = 1
    with pytest.raises(checkpoint.CheckpointError, match="not a granflow checkpoint"):
        checkpoint.load(tmp_path / "x.h5")
