"""Bad input through the real command line: every case ends with its documented exit code
(docs/reliability.md), names the file, key or plugin at fault, and shows no traceback --
and nothing that could be checked before compiling waits for the kernel."""
from __future__ import annotations

import os
import shutil
from pathlib import Path

import h5py
import pytest

from granflow.engine.run_loop import RunInterrupted
from granflow.experiment import run_experiment
from granflow.io import checkpoint
from tests.conftest import two_balls
from tests.reliability._cli import assert_ended, granflow, write_config

QUIET = {"echo": lambda *a: None, "progress": False}


@pytest.fixture
def cfg(tmp_path):
    return write_config(tmp_path / "case.yaml", two_balls(duration=2e-5))


@pytest.fixture(scope="module")
def interrupted(tmp_path_factory):
    """An interrupted run (Ctrl-C at step 10): its folder with run.h5 and its checkpoint."""
    from tests.conftest import build

    d = tmp_path_factory.mktemp("interrupted")
    raw = two_balls(duration=1e-4)
    raw["diagnostics"].append({"kind": "python", "function": "tests.test_checkpoint:send_sigint",
                               "every_steps": 10, "kwargs": {"at_step": 10}})
    with pytest.raises(RunInterrupted):
        run_experiment(build(raw), d / "run.h5", **QUIET)
    return d


def _copy(src, dst):
    shutil.copytree(src, dst)
    return dst / "run.h5", checkpoint.path_for(dst / "run.h5")


def test_config_is_a_directory(tmp_path):
    assert_ended(granflow("run", tmp_path), 2, str(tmp_path), "is a directory")


def test_config_missing(tmp_path):
    assert_ended(granflow("run", tmp_path / "nope.yaml"), 2, "nope.yaml", "no such config")


def test_config_not_utf8(tmp_path):
    bad = tmp_path / "latin1.yaml"
    bad.write_bytes("title: caf\xe9\n".encode("latin-1"))
    assert_ended(granflow("run", bad), 2, "latin1.yaml", "UTF-8")
    assert_ended(granflow("validate", bad), 2, "latin1.yaml", "UTF-8")
    top = tmp_path / "top.yaml"  # reached through extends: the message names that file too
    top.write_text("extends: latin1.yaml\n")
    for command in ("run", "validate"):
        assert_ended(granflow(command, top), 2, "latin1.yaml (extends: of top.yaml)",
                     "not UTF-8", "byte 10")


def test_set_value_is_broken_yaml(cfg):
    assert_ended(granflow("run", cfg, "--set", "damping.0.beta_n=[0.3"), 2,
                 "--set damping.0.beta_n", "not valid YAML")


def test_config_errors_name_their_file(tmp_path):
    bad = write_config(tmp_path / "bad.yaml", two_balls(beta_n=-0.3))
    err = assert_ended(granflow("run", bad), 2, "damping.0.beta_n")
    assert f"error: {bad}: 1 problem(s)" in err  # the header names the file (not 'None')


def test_infinite_duration(tmp_path):
    raw = two_balls()
    raw["integration"]["duration"] = float("inf")
    assert_ended(granflow("run", write_config(tmp_path / "inf.yaml", raw)), 2, "duration")


def _refused_before_building(cfg, folder: Path) -> None:
    r = granflow("run", cfg, "-o", folder / "granflow-test" / "run.h5")
    assert_ended(r, 2, str(folder), "not writable")
    assert "kernel" not in r.stdout  # refused before anything was built or compiled


def test_output_in_an_unwritable_folder(cfg, tmp_path):
    """A folder without write permission; as root, whom permission bits do not bind, a folder
    no one can create files in (Linux's /proc): the output folder is probed by creating a
    file in it, not judged by its permission bits."""
    if getattr(os, "geteuid", lambda: 1)() == 0:
        if not os.path.isdir("/proc/self"):
            pytest.skip("root writes anywhere, and there is no /proc")
        _refused_before_building(cfg, Path("/proc"))
        return
    locked = tmp_path / "locked"
    locked.mkdir()
    locked.chmod(0o500)
    try:
        _refused_before_building(cfg, locked)
    finally:
        locked.chmod(0o700)


def test_output_below_a_file(cfg, tmp_path):
    (tmp_path / "notes.txt").write_text("x")
    r = granflow("run", cfg, "-o", tmp_path / "notes.txt" / "run.h5")
    assert_ended(r, 2, "notes.txt", "is a file, not a folder")
    assert "kernel" not in r.stdout


def test_output_is_a_directory(cfg, tmp_path):
    assert_ended(granflow("run", cfg, "-o", tmp_path), 2, str(tmp_path), "is a directory")


def test_output_onto_the_config_is_refused_even_with_overwrite(cfg):
    before = cfg.read_bytes()
    for extra in ([], ["--overwrite"]):
        r = granflow("run", cfg, "-o", cfg, *extra)
        assert_ended(r, 2, str(cfg), "not an HDF5 file")
        assert "kernel" not in r.stdout
    assert cfg.read_bytes() == before


def test_other_hdf5_data_is_never_overwritten(cfg, tmp_path):
    data = tmp_path / "data.h5"
    with h5py.File(data, "w") as f:
        f["measurements"] = [1.0, 2.0]
    before = data.read_bytes()
    r = granflow("run", cfg, "-o", data, "--overwrite")
    assert_ended(r, 2, str(data), "not a granflow output")
    assert data.read_bytes() == before


def test_existing_output_needs_overwrite(cfg, tmp_path):
    out = tmp_path / "run.h5"
    assert granflow("run", cfg, "-o", out, "--no-progress").returncode == 0
    stamp = out.stat().st_mtime_ns
    r = granflow("run", cfg, "-o", out, "--no-progress")
    assert_ended(r, 2, str(out), "--overwrite")
    assert "kernel" not in r.stdout and out.stat().st_mtime_ns == stamp
    r = granflow("run", cfg, "-o", out, "--no-progress", "--overwrite")
    assert r.returncode == 0, r.stdout + r.stderr


def test_python_hook_missing_module(tmp_path):
    raw = two_balls(duration=2e-5, diagnostics=[
        {"kind": "python", "function": "no_such_module_xyz:probe"}])
    r = granflow("run", write_config(tmp_path / "hook.yaml", raw), "-o", tmp_path / "o.h5")
    assert_ended(r, 2, "no_such_module_xyz")
    assert "kernel" not in r.stdout


def test_python_hook_that_raises_names_hook_and_time(tmp_path):
    raw = two_balls(duration=2e-4)
    raw["diagnostics"].append({"kind": "python", "name": "buggy", "every_steps": 10,
                               "function": "tests.reliability.hooks:fail",
                               "kwargs": {"at_step": 50}})
    out = tmp_path / "o.h5"
    r = granflow("run", write_config(tmp_path / "hook.yaml", raw), "-o", out, "--no-progress")
    assert_ended(r, 3, "python diagnostic 'buggy'", "tests.reliability.hooks:fail",
                 "ZeroDivisionError", "t = ", "step 50")
    with h5py.File(out) as f:  # the output is kept and closed, marked as failed
        assert "ZeroDivisionError" in f["summary"].attrs["failed"]


def test_resume_of_a_missing_or_foreign_or_broken_file(tmp_path, interrupted):
    assert_ended(granflow("run", "--resume", tmp_path / "nope.checkpoint.h5"), 2,
                 "nope.checkpoint.h5", "does not exist")
    assert_ended(granflow("run", "--resume", tmp_path), 2, str(tmp_path), "directory")
    text = tmp_path / "text.checkpoint.h5"
    text.write_text("not hdf5")
    assert_ended(granflow("run", "--resume", text), 2, "text.checkpoint.h5", "not an HDF5")
    foreign = tmp_path / "foreign.h5"
    with h5py.File(foreign, "w") as f:
        f["data"] = [1, 2, 3]
    assert_ended(granflow("run", "--resume", foreign), 2, "foreign.h5",
                 "not a granflow checkpoint")
    # the output given instead of its checkpoint: the message points at the checkpoint
    assert_ended(granflow("run", "--resume", interrupted / "run.h5"), 2,
                 "did you mean", "run.checkpoint.h5")
    real = checkpoint.path_for(interrupted / "run.h5")
    data = real.read_bytes()
    for name, blob in (("truncated", data[: len(data) // 2]),
                       ("corrupted", data[:2048] + bytes(len(data) - 2048))):
        p = tmp_path / f"{name}.checkpoint.h5"
        p.write_bytes(blob)
        assert_ended(granflow("run", "--resume", p), 2, p.name)


def test_resume_whose_output_was_deleted(tmp_path, interrupted):
    out, ckpt = _copy(interrupted, tmp_path / "run")
    out.unlink()
    r = granflow("run", "--resume", ckpt)
    assert_ended(r, 2, "run.h5", "missing", "start_from")
    assert "kernel" not in r.stdout


def test_resume_into_another_runs_output(tmp_path, interrupted, cfg):
    out, ckpt = _copy(interrupted, tmp_path / "run")
    other = write_config(tmp_path / "other.yaml", two_balls(duration=3e-5, beta_n=0.1))
    assert granflow("run", other, "-o", tmp_path / "other.h5", "--no-progress").returncode == 0
    shutil.copy(tmp_path / "other.h5", out)  # another run's output where this run's was
    r = granflow("run", "--resume", ckpt)
    assert_ended(r, 2, str(ckpt), "another run")
    assert "kernel" not in r.stdout


def test_resume_with_run_options_is_refused(tmp_path, interrupted):
    _, ckpt = _copy(interrupted, tmp_path / "run")
    assert_ended(granflow("run", "--resume", ckpt, "--overwrite"), 2, "--overwrite")
    assert_ended(granflow("run"), 2, "CONFIG")


def test_threads_below_one(cfg):
    assert_ended(granflow("run", cfg, "--threads", "0"), 2, "--threads 0")


def test_top_level_guard(tmp_path, monkeypatch, capsys):
    """A file another sub-command cannot read is named (exit 2); an unexpected error (a bug)
    shows its traceback with a request to report it (exit 70)."""
    from granflow import cli
    from granflow.cli import errors

    assert cli.main(["plot", "frame", str(tmp_path / "none.h5"), "-o",
                     str(tmp_path / "f.png")]) == errors.EXIT_BAD_INPUT
    err = capsys.readouterr().err
    assert "none.h5" in err and "Traceback" not in err

    def broken(args):
        raise KeyError("an engine bug")

    import granflow.cli.run as run_cli

    monkeypatch.setattr(run_cli, "main", broken)
    assert cli.main(["run", "x.yaml"]) == errors.EXIT_INTERNAL
    err = capsys.readouterr().err
    assert "Traceback" in err and "please report" in err


def test_python_hook_on_finish_that_raises(tmp_path):
    raw = two_balls(duration=2e-5)
    raw["diagnostics"].append({"kind": "python", "name": "closing", "every_steps": 10,
                               "function": "tests.reliability.hooks:pace", "on_finish": "fail"})
    out = tmp_path / "o.h5"
    r = granflow("run", write_config(tmp_path / "hook.yaml", raw), "-o", out, "--no-progress")
    assert_ended(r, 3, "python diagnostic 'closing'", "tests.reliability.hooks:fail",
                 "ZeroDivisionError")
    with h5py.File(out) as f:  # closed and readable, with the failure recorded
        assert "ZeroDivisionError" in f["summary"].attrs["failed"]
