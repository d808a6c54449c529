"""granflow sweep: expansion and run ids, validation of every combination before anything runs,
and execution on a Dask LocalCluster (2 worker processes, 1 thread each): an 8-run sweep and
its summary, a failing run among good ones, a worker killed mid-run, a rerun that executes
nothing, an interrupted run resumed from its checkpoint.

The runs are the two-ball collision of tests/conftest.py (300 steps); all of them need the
same kernel, compiled once into a cache shared by the whole module."""
from __future__ import annotations

import csv
import io
import json
import os
import re
import signal
import threading
import time

import h5py
import numpy as np
import pytest
import yaml

from granflow.cli import main as cli
from granflow.cli.verbosity import QuietStream
from granflow.config import validate
from granflow.engine.run_loop import RunInterrupted
from granflow.experiment import run_experiment
from granflow.sweep.execute import prepare, run_one, run_sweep
from granflow.sweep.spec import SweepError, SweepSpec, adopt_existing, expand, params_digest
from tests.conftest import two_balls

# Dask comes with the dev extra (granflow[sweep] for users); these tests are not skipped
# without it, so CI cannot pass without running them

HOOKS = '''
import os
import signal
import time
from pathlib import Path


def probe(state, out, fail=False, gate="", sigint_at=-1):
    """fail: raise; gate: say "started" (a file named by this pid) and wait for a "go" file;
    sigint_at: Ctrl-C this process at that step."""
    if fail:
        raise RuntimeError("boom: this run was made to fail")
    if state.step == sigint_at:
        os.kill(os.getpid(), signal.SIGINT)
    if gate and not (Path(gate) / "go").exists():
        (Path(gate) / f"started-{os.getpid()}").write_text(str(state.step))
        t0 = time.monotonic()
        while not (Path(gate) / "go").exists() and time.monotonic() - t0 < 300:
            time.sleep(0.05)
'''


@pytest.fixture(scope="module")
def shared(tmp_path_factory):
    """The module's kernel cache and hook file."""
    root = tmp_path_factory.mktemp("sweep-shared")
    hooks = root / "hooks.py"
    hooks.write_text(HOOKS)
    return root / "cache", hooks


@pytest.fixture(scope="module")
def cluster(shared):
    import dask
    from distributed import Client, LocalCluster

    cache = shared[0]
    env = {"GRANFLOW_CACHE_DIR": str(cache / "granflow"), "NUMBA_CACHE_DIR": str(cache / "numba"),
           "NUMBA_NUM_THREADS": "1"}
    with dask.config.set({"distributed.scheduler.allowed-failures": 2}):
        with LocalCluster(n_workers=2, processes=True, threads_per_worker=1, env=env,
                          dashboard_address=":0") as c, Client(c) as client:
            yield c, client


def _base(hooks) -> dict:
    raw = two_balls(duration=3e-4, diagnostics=[
        {"kind": "collisions"}, {"kind": "energy", "every_steps": 10},
        {"kind": "python", "function": f"{hooks}:probe", "every_steps": 50,
         "kwargs": {"fail": False, "gate": "", "sigint_at": -1}}])
    raw["output"] = {"checkpoint_every": None}
    return raw


def write_sweep(tmp_path, shared, name="sweep", **spec) -> str:
    cache, hooks = shared
    (tmp_path / "base.yaml").write_text(yaml.safe_dump(_base(hooks)))
    spec = {"base": "base.yaml", "directory": str(tmp_path / f"{name}_runs"),
            "cache_dir": str(cache), "outputs": ["collisions.0.e_n", "run.steps"], **spec}
    path = tmp_path / f"{name}.yaml"
    path.write_text(yaml.safe_dump(spec, sort_keys=False))
    return str(path)


def read_csv(path):
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


def headers_in(text: str) -> int:
    """Attempts logged in a run.log (each starts with '=== <date> <time> run <id> on ...')."""
    return len(re.findall(r"^=== \S+ \S+ run k\d+-", text, re.M))


def headers(log) -> int:
    return headers_in(log.read_text())


# -- no cluster needed -------------------------------------------------------------------------
def test_expansion_modes_and_stable_ids(tmp_path):
    grid = SweepSpec.model_validate({
        "base": "b.yaml", "parameters": {"damping.0.beta_n": [0.0, 0.1],
                                         "integration.dt": {"linspace": [5e-7, 1e-6, 3]},
                                         "materials.ball.friction": {"range": [0.0, 0.3, 0.1]}},
        "seeds": [1, 2]})
    runs = expand(grid)
    assert len(runs) == 2 * 3 * 3 * 2
    # the last key varies fastest, seeds faster still
    assert [r.params["materials.ball.friction"] for r in runs[:6:2]] == [0.0, 0.1, 0.2]
    assert sorted({r.params["integration.dt"] for r in runs}) == [5e-7, 7.5e-7, 1e-6]
    assert runs[0].params["generate.seed"] == 1 and runs[1].params["generate.seed"] == 2
    assert runs[3].run_id.startswith("k0003-") and len(runs[3].run_id) == 14
    assert runs[0].overrides[0] == "damping.0.beta_n=0.0"
    # ids: by parameter values, not by key order, position or 0 vs 0.0
    assert params_digest({"a": 1, "b": 0}) == params_digest({"b": 0.0, "a": 1.0})
    again = expand(SweepSpec.model_validate(grid.model_dump()))
    assert [r.run_id for r in again] == [r.run_id for r in runs]

    zipped = expand(SweepSpec.model_validate({
        "base": "b.yaml", "mode": "zip", "parameters": {"a.x": [1, 2, 3], "a.y": ["p", "q", "r"]},
        "fixed": {"a.z": 5}}))
    assert [r.params for r in zipped] == [{"a.x": 1, "a.y": "p"}, {"a.x": 2, "a.y": "q"},
                                          {"a.x": 3, "a.y": "r"}]
    assert zipped[1].overrides == ["a.z=5", "a.x=2", 'a.y="q"']
    # a combination met again under another index (values reordered) keeps its directory
    (tmp_path / f"k0007-{zipped[0].digest}").mkdir()
    adopt_existing(zipped, tmp_path)
    assert zipped[0].run_id == f"k0007-{zipped[0].digest}" and zipped[1].run_id.startswith("k0001-")

    with pytest.raises(ValueError) as err:
        SweepSpec.model_validate({"base": "b", "mode": "zip", "colour": 1,
                                  "parameters": {"a": [1, 2], "b": [1], "c": [], "d": 3}})
    text = str(err.value)
    assert "colour" in text and "c: no values" in text and "d: expected a list" in text
    with pytest.raises(SweepError, match="same parameters"):
        expand(SweepSpec.model_validate({"base": "b", "parameters": {"a": [1, 1.0]}}))


def test_every_invalid_combination_is_reported_before_anything_runs(tmp_path, shared, capsys):
    path = write_sweep(tmp_path, shared, parameters={"damping.0.beta_n": [0.1, -1.0],
                                                     "integration.dt": [1e-6, -1e-6]})
    assert cli(["sweep", path]) == 2
    err = capsys.readouterr().err
    assert "3 of 4 run(s) invalid, nothing was run" in err
    ids = [r.run_id for r in expand(SweepSpec.model_validate(yaml.safe_load(open(path))))]
    assert ids[0] not in err and all(i in err for i in ids[1:])
    assert "damping.0.beta_n" in err and "integration.dt" in err
    assert not (tmp_path / "sweep_runs").exists()

    good = write_sweep(tmp_path, shared, name="good", parameters={"damping.0.beta_n": [0.1, 0.2]})
    assert cli(["sweep", good, "--dry-run"]) == 0
    out = capsys.readouterr().out
    assert "2 run(s), all valid: 2 to run" in out and "damping.0.beta_n=0.2" in out
    assert not (tmp_path / "good_runs").exists()


# -- on the cluster ----------------------------------------------------------------------------
@pytest.fixture(scope="module")
def eight(cluster, shared, tmp_path_factory):
    tmp = tmp_path_factory.mktemp("eight")
    path = write_sweep(tmp, shared, parameters={"damping.0.beta_n": [0.0, 0.1, 0.2, 0.3],
                                                "integration.dt": [1e-6, 5e-7]},
                       plot={"timeseries": "energy", "column": "kinetic"})
    plan = prepare(path)
    return path, plan, run_sweep(plan, client=cluster[1], stream=io.StringIO())


def test_eight_run_sweep_and_its_summary(eight):
    path, plan, out = eight
    assert out.executed == 8 and out.count(status="ok") == 8
    rows = read_csv(out.csv)
    assert [r["run_id"] for r in rows] == [r.run_id for r in plan.runs]
    got = [(float(r["damping.0.beta_n"]), float(r["integration.dt"])) for r in rows]
    assert got == [(b, dt) for b in (0.0, 0.1, 0.2, 0.3) for dt in (1e-6, 5e-7)]
    assert all(r["status"] == "ok" and r["action"] == "started" for r in rows)
    e_n = [float(r["collisions.0.e_n"]) for r in rows]
    assert e_n[0] == pytest.approx(1.0, abs=1e-3) and all(np.diff(e_n[::2]) < 0)
    assert [float(r["run.steps"]) for r in rows[:2]] == [300.0, 600.0]
    with h5py.File(out.h5) as f:
        g = f["runs"]
        assert g["damping.0.beta_n"][()].tolist() == [b for b in (0.0, 0.1, 0.2, 0.3) for _ in "ab"]
        assert np.allclose(g["collisions.0.e_n"][()], e_n)
        assert [s.decode() for s in g["status"][()]] == ["ok"] * 8
        assert json.loads(f.attrs["parameters"]) == ["damping.0.beta_n", "integration.dt"]
    assert out.plot is not None and out.plot.stat().st_size > 0
    for run in plan.runs:
        d = plan.run_dir(run)
        assert all((d / n).exists() for n in ("run.h5", "run.checkpoint.h5", "run.log",
                                              "params.json"))
        assert json.loads((d / "params.json").read_text())["params"] == run.params
        with h5py.File(d / "run.h5") as f:
            assert f["timeseries/energy/t"].shape == f["timeseries/energy/kinetic"].shape


def test_rerun_executes_nothing_new(eight, cluster, capsys):
    path, plan, out = eight
    mtimes = {r.run_id: (plan.run_dir(r) / "run.h5").stat().st_mtime_ns for r in plan.runs}
    again = prepare(path)
    assert set(again.states.values()) == {"finished"}
    assert cli(["sweep", path, "--scheduler", cluster[0].scheduler_address]) == 0
    assert "8/8 done (0 ok, 0 failed, 8 skipped)" in capsys.readouterr().err
    rows = read_csv(out.csv)
    assert [r["action"] for r in rows] == ["skipped"] * 8
    assert [float(r["collisions.0.e_n"]) for r in rows] == [r["collisions.0.e_n"] for r in out.rows]
    assert {r.run_id: (plan.run_dir(r) / "run.h5").stat().st_mtime_ns for r in plan.runs} == mtimes
    assert all(headers(plan.run_dir(r) / "run.log") == 1 for r in plan.runs)

    # a run whose directory went away is the only one run again (on the existing scheduler)
    gone = plan.runs[5]
    for p in plan.run_dir(gone).iterdir():
        p.unlink()
    assert cli(["sweep", path, "--scheduler", cluster[0].scheduler_address]) == 0
    rows = read_csv(out.csv)
    assert [r["action"] for r in rows] == ["skipped"] * 5 + ["started"] + ["skipped"] * 2
    assert rows[5]["collisions.0.e_n"] == repr(out.rows[5]["collisions.0.e_n"])


def test_failing_run_is_reported_and_the_others_finish(shared, tmp_path):
    # on the sweep's own LocalCluster (workers: 2), sharing the module's kernel cache
    path = write_sweep(tmp_path, shared, mode="zip", workers=2,
                       parameters={"damping.0.beta_n": [0.0, 0.1, 0.2],
                                   "diagnostics.2.kwargs.fail": [False, True, False]})
    plan = prepare(path)
    stream = io.StringIO()
    out = run_sweep(plan, stream=stream)
    assert [r["status"] for r in out.rows] == ["ok", "failed", "ok"]
    bad = out.rows[1]
    assert "RuntimeError: boom: this run was made to fail" in bad["error"]
    assert "boom" in stream.getvalue() and bad["run_id"] in stream.getvalue()
    quiet = io.StringIO()  # what `granflow -q sweep` keeps of that report: the failed run
    QuietStream(quiet).write(stream.getvalue())
    kept = quiet.getvalue()
    assert f"sweep: FAILED {bad['run_id']} (failed): " in kept and "boom" in kept
    assert "ok, 1 not" not in kept and out.rows[0]["run_id"] not in kept
    log = plan.run_dir(plan.runs[1]) / "run.log"
    assert "Traceback" in log.read_text() and headers(log) == 1  # not retried by dask
    rows = read_csv(out.csv)
    assert rows[1]["status"] == "failed" and "boom" in rows[1]["error"]
    assert rows[1]["diagnostics.2.kwargs.fail"] == "True"
    assert float(rows[2]["collisions.0.e_n"]) < float(rows[0]["collisions.0.e_n"])


def test_killed_worker_run_is_retried_and_the_sweep_completes(cluster, shared, tmp_path):
    gate = tmp_path / "gate"
    gate.mkdir()
    path = write_sweep(tmp_path, shared, parameters={"damping.0.beta_n": [0.0, 0.1, 0.2]},
                       fixed={"diagnostics.2.kwargs.gate": str(gate)})
    plan = prepare(path)
    result = {}
    th = threading.Thread(target=lambda: result.update(
        out=run_sweep(plan, client=cluster[1], stream=io.StringIO())), daemon=True)
    th.start()
    deadline = time.monotonic() + 240  # generous: the first run may compile the kernel
    while not list(gate.glob("started-*")) and time.monotonic() < deadline:
        time.sleep(0.1)
    started = sorted(gate.glob("started-*"))
    assert started, "no run reached its gate"
    pid = int(started[0].name.split("-")[1])
    os.kill(pid, signal.SIGKILL)  # a worker lost mid-run (its nanny starts a new one)
    (gate / "go").write_text("")
    th.join(300)
    assert not th.is_alive()
    out = result["out"]
    assert [r["status"] for r in out.rows] == ["ok"] * 3
    assert not any(r["worker"].endswith(f":{pid}") for r in out.rows)
    logs = [(plan.run_dir(r) / "run.log").read_text() for r in plan.runs]
    killed = [log for log in logs if f":{pid}: " in log]
    assert len(killed) == 1 and headers_in(killed[0]) == 2  # ran again after the loss


# -- in this process ---------------------------------------------------------------------------
def test_interrupted_run_is_resumed_and_edited_base_is_refused(shared, tmp_path):
    path = write_sweep(tmp_path, shared, parameters={"diagnostics.2.kwargs.sigint_at": [150]})
    plan = prepare(path)
    run = plan.runs[0]
    out_h5 = plan.run_dir(run) / "run.h5"
    with pytest.raises(RunInterrupted):  # Ctrl-C at step 150: an unfinished checkpoint
        run_experiment(validate(plan.raws[run.run_id]), out_h5, echo=lambda *a: None,
                       progress=False)
    plan = prepare(path)
    assert plan.states[run.run_id] == "interrupted"
    task = {**plan.task(run), "env": {}}  # keep this process' caches
    row = run_one(task)
    assert row["status"] == "ok" and row["action"] == "resumed", row
    assert row["outputs"]["run.steps"] == 300.0
    with h5py.File(out_h5) as f:
        assert f.attrs["resumed"] == 1
    assert prepare(path).states[run.run_id] == "finished"

    spec = yaml.safe_load(open(path))
    spec["fixed"] = {"integration.duration": 4e-4}
    open(path, "w").write(yaml.safe_dump(spec))
    with pytest.raises(SweepError, match="saved config differs from this sweep's at "
                       "integration.duration"):
        prepare(path)
