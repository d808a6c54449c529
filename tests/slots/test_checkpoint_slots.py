"""Slot-engine checkpoints: a 3D run interrupted by Ctrl-C and resumed from its checkpoint is
bit-identical to the uninterrupted run (positions, velocities, spins, tangent frames and
contact history, the diagnostics' series); a whole-law checkpoint is refused by name."""
from __future__ import annotations

import os

import h5py
import numpy as np
import pytest

from granflow.engine import constants as K
from granflow.engine.run_loop import RunInterrupted
from granflow.experiment import resume_experiment, run_experiment
from granflow.io import checkpoint
from granflow.io.snapshots import snapshot_times
from tests.slots.test_engine3d import _bed

INTERRUPT_STEP = 1300


def _cfg(at_step):
    return _bed(steps=3000, extra={"diagnostics": [
        {"kind": "energy", "every_steps": 50},
        {"kind": "timeseries", "every_steps": 20, "quantities": ["kinetic_energy", "contacts"]},
        {"kind": "snapshots", "every_steps": 1000},
        {"kind": "python", "function": "tests.test_checkpoint:send_sigint", "every_steps": 100,
         "kwargs": {"at_step": at_step}}]})


def _series(path):
    with h5py.File(path) as f:
        return ({k: f["timeseries/history"][k][()] for k in f["timeseries/history"]},
                f["timeseries/energy/balance"][()], snapshot_times(f).tolist())


@pytest.mark.skipif(os.name == "nt", reason="SIGINT to self")
def test_interrupted_and_resumed_3d_run_is_bit_identical(tmp_path):
    quiet = {"echo": lambda *a: None, "progress": False}
    ref = run_experiment(_cfg(-1), tmp_path / "ref.h5", **quiet)
    out = tmp_path / "cut.h5"
    with pytest.raises(RunInterrupted):
        run_experiment(_cfg(INTERRUPT_STEP), out, **quiet)
    ckpt = checkpoint.path_for(out)
    saved = checkpoint.load(ckpt)
    assert saved.meta["step"] == INTERRUPT_STEP and saved.meta["engine"] == "slots"
    res = resume_experiment(ckpt, **quiet)
    assert res.sim.step == ref.sim.step == 3000
    a, b = ref.sim.state, res.sim.state
    for name in ("pos", "vel", "omg"):
        assert np.array_equal(getattr(a.P, name), getattr(b.P, name)), name
    n = int(a.S.i[K.I_NPAIRS])
    for name in ("i", "j", "act", "hist", "t1"):
        assert np.array_equal(getattr(a.pairs, name)[:n], getattr(b.pairs, name)[:n]), name
    assert a.S.i[K.I_NPAIRS] == b.S.i[K.I_NPAIRS] and np.array_equal(a.wpairs.hist, b.wpairs.hist)
    ts_a, bal_a, snaps_a = _series(tmp_path / "ref.h5")
    ts_b, bal_b, snaps_b = _series(out)
    for k in ts_a:
        assert np.array_equal(ts_a[k], ts_b[k]), k
    assert np.array_equal(bal_a, bal_b) and snaps_a == snaps_b




def test_a_state_saved_with_force_rows_in_pair_order_is_upgraded():
    """States saved before Index.jrow keep idx.jlist (pair k's place among its j's pairs,
    inverted) and the parallel cycle's force rows in pair order: loading turns them into
    jrow and rows in jrow's order, the arrays the running engine has."""
    from granflow.engine.slot_simulation import SlotSimulation
    from tests.slots.test_engine3d import _bed

    sim = SlotSimulation(_bed(steps=20000, extra={"threads": 2, "diagnostics": []}))
    sim.compile()
    st = sim.state
    while np.count_nonzero(st.pairs.act[:st.S.i[K.I_NPAIRS]]) < 2 and st.S.i[K.I_STEP] < 20000:
        sim.advance(100)  # until at least two contacts (force rows that are not zero)
    n = int(st.S.i[K.I_NPAIRS])
    assert np.count_nonzero(st.pairs.act[:n]) >= 2
    jrow = st.idx.jrow.copy()
    jlist = np.zeros_like(jrow)
    jlist[jrow[:n]] = np.arange(n)
    old_pf = np.zeros_like(st.pairs.pf)
    old_pf[:n] = st.pairs.pf[jrow[:n]]
    idx = {k: v for k, v in st.idx._asdict().items() if k != "jrow"}
    state = {"idx": {**idx, "jlist": jlist}, "S": {"i": st.S.i.copy()},
             "pairs": {"pf": old_pf}, "spairs": {"pf": st.spairs.pf.copy()}}
    checkpoint._upgrade_force_rows(state)
    assert "jlist" not in state["idx"]
    assert np.array_equal(state["idx"]["jrow"][:n], jrow[:n])
    assert np.array_equal(state["pairs"]["pf"][:n], st.pairs.pf[:n])


def test_resume_after_the_contact_buffers_grew(tmp_path):
    """A run whose ball-ball and ball-wall candidate buffers grew past a fresh build's sizes
    resumes from its checkpoint (the buffers are taken as saved) and ends where the
    uninterrupted run ends, bit for bit."""
    from granflow.experiment import build_simulation
    from tests.slots.test_engine3d import _bed

    cfg = _bed(steps=600, extra={"diagnostics": []})
    whole = build_simulation(cfg)
    whole.run()
    first = build_simulation(cfg)
    first.n_steps = 300
    first.compile()
    st = first.state
    st.grow_pairs(3 * len(st.pairs.i))  # as a denser bed would have made them
    st.grow_wall_pairs(3 * len(st.wpairs.i))
    first.run()
    saved = checkpoint.save(first, tmp_path / "half.checkpoint.h5")
    fresh = build_simulation(cfg)
    assert len(fresh.state.wpairs.i) < len(st.wpairs.i)
    resumed = build_simulation(cfg, restore=checkpoint.load(saved))
    resumed.run()
    assert resumed.step == whole.step == 600
    for name in ("pos", "vel", "omg"):
        assert np.array_equal(getattr(whole.state.P, name), getattr(resumed.state.P, name)), name
