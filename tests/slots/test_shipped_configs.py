"""Every shipped slot-engine config (2D or 3D, a ``contact:`` section) validates and runs a few
steps (the whole-law engine's configs: tests/test_config_errors.py; a file of its own so that
the two sets compile their kernels on different test workers)."""
from __future__ import annotations

import pytest

from granflow.config import load_config
from tests.test_config_errors import shipped_run_configs

PATHS = shipped_run_configs(slot_engine=True)


def test_there_are_slot_engine_configs():
    assert PATHS


def _writer_of(checkpoint_path: str):
    """The shipped config whose output's checkpoint is ``checkpoint_path``."""
    from granflow.config.loader import read_yaml
    from granflow.io import checkpoint

    for p in PATHS:
        out = read_yaml(p).get("output", {}).get("path")
        if out and str(checkpoint.path_for(out)) == checkpoint_path:
            return p
    raise AssertionError(f"nothing shipped writes {checkpoint_path}")


def _run_a_few_steps(path, out, extra=()):
    from granflow.experiment import run_experiment

    # one thread: the serial cycle (half the compile time of the parallel one)
    over = ["integration.duration=null", "integration.steps=50", "threads=1",
            f"output.path={out}", *extra]
    cfg = load_config(path, over)
    res = run_experiment(cfg, cfg.output.path, echo=lambda *a: None, progress=False)
    assert res.sim.step == 50 or res.sim.stop_reason, path


@pytest.mark.parametrize("path", PATHS, ids=[p.stem for p in PATHS])
def test_shipped_slot_config_validates_and_runs(path, tmp_path):
    from granflow.config.loader import read_yaml
    from granflow.io import checkpoint

    extra = []
    start = read_yaml(path).get("start_from")
    if start:  # first a few steps of the config that writes its checkpoint
        _run_a_few_steps(_writer_of(start["checkpoint"]), tmp_path / "first.h5")
        extra.append(f"start_from.checkpoint={checkpoint.path_for(tmp_path / 'first.h5')}")
    _run_a_few_steps(path, tmp_path / "run.h5", extra)
