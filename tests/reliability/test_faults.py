"""Faults during a run: a signal (SIGTERM from a batch scheduler, SIGINT from Ctrl-C, SIGHUP
from a closed terminal) after the first checkpoint, then ``--resume``, gives the uninterrupted
run bit for bit; a run killed outright keeps its time series up to the last checkpoint; two
runs on one output; a full disk during a checkpoint; checkpoints that hold no pickles
(docs/reliability.md)."""
from __future__ import annotations

import errno
import os
import pickle
import signal
import time

import h5py
import numpy as np
import pytest

from granflow.config.loader import load_config
from granflow.engine import run_loop
from granflow.experiment import build_simulation, resume_experiment, run_experiment
from granflow.io import checkpoint, plain
from tests.reliability._cli import assert_ended, granflow, start, write_config
from tests.reliability.hooks import PACE_ENV
from tests.test_neighbours_bed import bed_config

pytestmark = pytest.mark.skipif(os.name == "nt", reason="POSIX signals")
QUIET = {"echo": lambda *a: None, "progress": False}


def _config(tmp_path):
    """40 disks settling in a box (contacts with history), energy, a time series, snapshots,
    a hook that paces the run (only while GRANFLOW_TEST_PACE is set) and a checkpoint every
    0.1 s of wall time."""
    raw = bed_config(n=40, width=0.1, duration=0.05)
    raw["diagnostics"] = [
        {"kind": "energy", "every_steps": 25},
        {"kind": "timeseries", "every_steps": 10,
         "quantities": ["kinetic_energy", "contacts", "particle.7.y"]},
        {"kind": "snapshots", "every_steps": 300},
        {"kind": "python", "function": "tests.reliability.hooks:pace", "every_steps": 20},
    ]
    raw["output"] = {"checkpoint_every": 0.1}
    raw["threads"] = 1
    return write_config(tmp_path / "bed.yaml", raw)


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    """The uninterrupted run (in this process; same config)."""
    d = tmp_path_factory.mktemp("ref")
    cfg = _config(d)
    run_experiment(load_config(cfg), d / "ref.h5", **QUIET)
    return d / "ref.h5"


def _wait_for_checkpoint(proc, ckpt, timeout=120.0):
    t0 = time.monotonic()
    while not ckpt.exists():
        assert proc.poll() is None, proc.communicate()
        assert time.monotonic() - t0 < timeout, "no checkpoint written"
        time.sleep(0.05)
    return checkpoint.load(ckpt).meta["step"]


def _content(path):
    """Everything a run's output and final checkpoint hold that must not depend on an
    interruption: time series, snapshots, the summary's measured values, the engine state."""
    out = {}
    with h5py.File(path) as f:
        f.visititems(lambda name, obj: out.__setitem__(name, obj[()])
                     if isinstance(obj, h5py.Dataset) else None)
        for k, v in f["summary"].attrs.items():
            # wall-clock figures (wall_seconds, the time_* split) differ between any two runs
            if (k not in ("wall_seconds", "interrupted", "partial", "step")
                    and not k.startswith("time_")):
                out[f"summary:{k}"] = v
    with h5py.File(checkpoint.path_for(path)) as f:
        g = f["checkpoint/state"]
        g.visititems(lambda name, obj: out.__setitem__(f"state/{name}", obj[()])
                     if isinstance(obj, h5py.Dataset) else None)
    return out


def _same_bits(a, b):
    assert a.keys() == b.keys()
    for k in a:
        x, y = np.asarray(a[k]), np.asarray(b[k])
        assert x.dtype == y.dtype and x.shape == y.shape, k
        assert x.tobytes() == y.tobytes(), k  # bit for bit (NaN included)


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGINT, signal.SIGHUP])
def test_signal_after_a_checkpoint_then_resume_is_bit_identical(tmp_path, reference, sig):
    cfg = _config(tmp_path)
    out = tmp_path / "cut.h5"
    ckpt = checkpoint.path_for(out)
    proc = start("run", cfg, "-o", out, "--no-progress", **{PACE_ENV: "0.05"})
    first = _wait_for_checkpoint(proc, ckpt)
    time.sleep(0.3)  # past the first checkpoint, between two others
    proc.send_signal(sig)
    stdout, stderr = proc.communicate(timeout=120)
    assert proc.returncode == 128 + sig, stdout + stderr
    assert "Traceback" not in stderr
    assert f"interrupted ({signal.Signals(sig).name})" in stdout
    assert f"resume with: granflow run --resume {ckpt}" in stdout
    saved = checkpoint.load(ckpt)
    assert not saved.finished and saved.meta["step"] >= first > 0
    r = granflow("run", "--resume", ckpt, "--no-progress")
    assert r.returncode == 0, r.stdout + r.stderr
    assert checkpoint.load(ckpt).finished
    _same_bits(_content(reference), _content(out))


def test_killed_run_keeps_series_to_its_last_checkpoint(tmp_path):
    cfg = _config(tmp_path)
    out = tmp_path / "killed.h5"
    ckpt = checkpoint.path_for(out)
    proc = start("run", cfg, "-o", out, "--no-progress", **{PACE_ENV: "0.05"})
    first = _wait_for_checkpoint(proc, ckpt)
    # past a second checkpoint (a fixed sleep was too short on a loaded machine): every
    # series then holds rows written before it
    t0 = time.monotonic()
    while checkpoint.load(ckpt).meta["step"] <= first:
        assert proc.poll() is None, proc.communicate()
        assert time.monotonic() - t0 < 120.0, "no second checkpoint written"
        time.sleep(0.05)
    proc.kill()  # SIGKILL: no handler runs
    proc.communicate(timeout=60)
    step = checkpoint.load(ckpt).meta["step"]
    with h5py.File(out) as f:
        s = f["summary"].attrs
        assert s["partial"] and s["step"] >= step > 0
        t = f["timeseries/history/t"][()]
        assert len(t) >= 2 and t[-1] > 0
        assert len(f["timeseries/energy/balance"][()]) >= 2
    r = granflow("run", "--resume", ckpt, "--no-progress")  # and it still resumes
    assert r.returncode == 0, r.stdout + r.stderr


def test_second_run_on_one_output_is_refused(tmp_path):
    cfg = _config(tmp_path)
    out = tmp_path / "shared.h5"
    lock = out.with_name(out.name + ".lock")
    first = start("run", cfg, "-o", out, "--no-progress", **{PACE_ENV: "0.05"})
    try:
        _wait_for_checkpoint(first, checkpoint.path_for(out))
        assert lock.exists()
        stamp = out.stat().st_mtime_ns
        r = granflow("run", cfg, "-o", out, "--no-progress", "--overwrite")
        assert_ended(r, 2, str(out), "another granflow run", f"process {first.pid}")
        assert "kernel" not in r.stdout
        assert first.poll() is None  # the first run goes on
        assert out.stat().st_mtime_ns >= stamp
    finally:
        first.send_signal(signal.SIGTERM)
        first.communicate(timeout=120)
    assert first.returncode == 128 + signal.SIGTERM
    assert not lock.exists()  # released with the run


def test_full_disk_during_a_checkpoint_keeps_the_previous_one(tmp_path, monkeypatch):
    out = tmp_path / "run.h5"
    ckpt = checkpoint.path_for(out)
    res = run_experiment(load_config(_config(tmp_path)), out, **QUIET)
    before = ckpt.read_bytes()
    real_write = checkpoint._write

    def write_half_then_enospc(sim, tmp, *args):
        real_write(sim, tmp, *args)
        with open(tmp, "r+b") as fh:  # the disk filled up half way through
            fh.truncate(os.path.getsize(tmp) // 2)
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), str(tmp))

    monkeypatch.setattr(checkpoint, "_write", write_half_then_enospc)
    with pytest.raises(checkpoint.CheckpointWriteError) as info:
        checkpoint.save(res.sim, ckpt, output=out)
    assert info.value.errno == errno.ENOSPC and "previous checkpoint" in str(info.value)
    assert ckpt.read_bytes() == before  # untouched
    assert sorted(p.name for p in tmp_path.iterdir() if ".tmp" in p.name) == []
    assert checkpoint.load(ckpt).finished


def test_full_disk_mid_run_stops_cleanly_and_resumes(tmp_path, monkeypatch):
    out = tmp_path / "run.h5"
    ckpt = checkpoint.path_for(out)
    real_write = checkpoint._write
    calls = []

    def second_write_fails(sim, tmp, *args):
        calls.append(sim.step)
        if len(calls) == 2:
            tmp.write_bytes(b"\0" * 100)
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), str(tmp))
        real_write(sim, tmp, *args)

    monkeypatch.setattr(checkpoint, "_write", second_write_fails)
    monkeypatch.setattr(run_loop, "FIRST_CHECKPOINT_AFTER", 0.0)
    monkeypatch.setenv(PACE_ENV, "1")
    lines = []
    with pytest.raises(checkpoint.CheckpointWriteError) as info:
        run_experiment(load_config(_config(tmp_path)), out, echo=lines.append, progress=False)
    assert info.value.granflow_run_step[0] == calls[1]
    assert any("the last checkpoint (step" in s for s in lines)
    saved = checkpoint.load(ckpt)
    assert saved.meta["step"] == calls[0] and not saved.finished
    assert [p for p in tmp_path.iterdir() if ".tmp" in p.name] == []
    with h5py.File(out) as f:
        assert "No space left" in f["summary"].attrs["failed"]
    monkeypatch.setattr(checkpoint, "_write", real_write)
    monkeypatch.delenv(PACE_ENV)
    res = resume_experiment(ckpt, **QUIET)
    assert res.sim.step == res.sim.n_steps


class _Evil:
    """Unpickling this would create a file: what a malicious checkpoint could do."""

    def __init__(self, marker):
        self.marker = marker

    def __reduce__(self):
        return (open, (self.marker, "w"))


def test_checkpoints_hold_no_pickles_and_old_pickles_are_never_loaded(tmp_path):
    out = tmp_path / "run.h5"
    raw = bed_config(n=10, width=0.1, duration=0.002)
    raw["diagnostics"] = [{"kind": "timeseries", "every_steps": 10,
                           "quantities": ["kinetic_energy"]}]
    cfg = write_config(tmp_path / "c.yaml", raw)
    run_experiment(load_config(cfg), out, **QUIET)
    ckpt = checkpoint.path_for(out)
    with h5py.File(ckpt, "a") as f:
        g = f["checkpoint/diagnostics/0"]
        assert isinstance(g, h5py.Group) and g.attrs["state"].startswith("{")
        # rewrite it as an old (format 1) checkpoint whose diagnostic state is a pickle
        del f["checkpoint/diagnostics/0"]
        marker = tmp_path / "pwned"
        ds = f["checkpoint/diagnostics"].create_dataset(
            "0", data=np.void(pickle.dumps({"t": _Evil(str(marker))})))
        ds.attrs["name"] = "timeseries"
        f["checkpoint"].attrs["format"] = 1
        f["checkpoint"].attrs["finished"] = False
    saved = checkpoint.load(ckpt)  # readable (start_from uses the particles) ...
    assert saved.diagnostics == [("timeseries", None)]
    with pytest.raises(checkpoint.CheckpointError, match="pickles"):
        resume_experiment(ckpt, **QUIET)  # ... but never resumed from its pickle
    assert not marker.exists()


def test_plain_data_round_trip_is_exact():
    value = {"rows": [[0.1, float("nan"), float("-inf")], [1e-300, 5e-324, -0.0]],
             "open": {(0, 3, 7): np.arange(4.0), (1, 2, 0): np.array([True, False])},
             "records": [(np.int64(3), np.float64(0.1) / 3, 2, np.float32(1.5))],
             "seen": {1, 2}, "name": "x", "none": None, "flag": np.bool_(True)}
    text, arrays = plain.encode(value)
    back = plain.decode(text, arrays)
    assert back.keys() == value.keys()
    assert np.array_equal(np.array(back["rows"]), np.array(value["rows"]), equal_nan=True)
    assert str(back["rows"][1][2]) == "-0.0"
    for k, v in value["open"].items():
        assert np.array_equal(back["open"][k], v) and back["open"][k].dtype == v.dtype
    rec = back["records"][0]
    assert [type(x) for x in rec] == [type(x) for x in value["records"][0]]
    assert rec[1] == value["records"][0][1]
    assert back["seen"] == {1, 2} and back["flag"] is np.True_ or back["flag"] == np.True_
    with pytest.raises(TypeError, match=r"state\['obj'\]: a .*_Evil cannot be checkpointed"):
        plain.encode({"obj": _Evil("x")})


def test_a_first_checkpoint_comes_early(tmp_path, monkeypatch):
    """checkpoint_every = 1000 s, but a first checkpoint after FIRST_CHECKPOINT_AFTER s."""
    raw = bed_config(n=10, width=0.1, duration=0.005)
    raw["diagnostics"] = [{"kind": "timeseries", "every_steps": 10,
                           "quantities": ["kinetic_energy"]}]
    raw["output"] = {"checkpoint_every": 1000.0}
    cfg = load_config(write_config(tmp_path / "c.yaml", raw))
    sim = build_simulation(cfg)
    saves = []
    monkeypatch.setattr(run_loop, "FIRST_CHECKPOINT_AFTER", 0.0)
    sim.run(checkpoint=lambda s: saves.append(s.step), checkpoint_every=1000.0)
    assert len(saves) == 1 and 0 < saves[0] <= sim.n_steps


class _Terminated(Exception):
    pass


def test_a_signal_during_the_final_writes_waits_for_them(tmp_path):
    """SIGTERM while the output is being completed (here: from a hook's on_finish) is held
    back until the output and the final checkpoint are written, then delivered."""
    raw = bed_config(n=10, width=0.1, duration=0.002)
    raw["diagnostics"] = [{"kind": "timeseries", "every_steps": 10,
                           "quantities": ["kinetic_energy"]},
                          {"kind": "python", "function": "tests.reliability.hooks:pace",
                           "every_steps": 10, "on_finish": "sigterm_self"}]
    out = tmp_path / "run.h5"
    cfg = load_config(write_config(tmp_path / "c.yaml", raw))

    def terminate(signum, frame):
        raise _Terminated

    previous = signal.signal(signal.SIGTERM, terminate)
    try:
        with pytest.raises(_Terminated):
            run_experiment(cfg, out, **QUIET)
    finally:
        signal.signal(signal.SIGTERM, previous)
    assert checkpoint.load(checkpoint.path_for(out)).finished
    with h5py.File(out) as f:
        assert not f["summary"].attrs["partial"] and len(f["timeseries/history/t"]) > 1
