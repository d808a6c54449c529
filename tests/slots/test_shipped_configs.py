"""Every shipped slot-engine config (2D or 3D, a ``contact:`` section) validates and runs a few
steps (the short-form configs: tests/test_shipped_runs.py; a file of its own so that the two
sets compile their kernels on different test workers). A config that starts from another's
checkpoint runs after a few steps of that one."""
from __future__ import annotations

import pytest

from granflow.config import load_config
from tests.shipped import STEPS, checkpoint_source, few_steps, shipped_run_configs

PATHS = shipped_run_configs(slot_engine=True)


def test_there_are_slot_engine_configs():
    assert PATHS


def _run_a_few_steps(path, out, extra=()):
    from granflow.experiment import run_experiment

    cfg = load_config(path, [*few_steps(out), *extra])
    res = run_experiment(cfg, cfg.output.path, echo=lambda *a: None, progress=False)
    assert res.sim.step == STEPS or res.sim.stop_reason, path


@pytest.mark.parametrize("path", PATHS, ids=[p.stem for p in PATHS])
def test_shipped_slot_config_validates_and_runs(path, tmp_path):
    from granflow.io import checkpoint

    extra = []
    source = checkpoint_source(path, PATHS)
    if source is not None:  # first a few steps of the config that writes its checkpoint
        _run_a_few_steps(source, tmp_path / "first.h5")
        extra.append(f"start_from.checkpoint={checkpoint.path_for(tmp_path / 'first.h5')}")
    _run_a_few_steps(path, tmp_path / "run.h5", extra)
