"""Every shipped short-form config (``contact_model:``: the hopper and thesis configs) builds
from its file and runs a few steps (every shipped config validates: tests/test_config_errors.py;
the slot engine's configs run: tests/slots/test_shipped_configs.py).

One test per config, in a file of its own: the tests are compile-bound (a fused cycle per code
path, 5-15 s cold), and pytest-xdist (``--dist loadfile``) hands a file with many tests out
early, so they no longer hold up the end of the suite.

Fast suite: a config runs (its cycle compiled, the steps taken, diagnostics sampled, output and
checkpoint written, its checks evaluated) when it is the first here on its code path
(``tests.shipped.code_path``: fused cycle, diagnostics, checks, particle source), or when another
config starts from its checkpoint. A config on a code path that already ran differs from that
run in values only (geometry, particle counts, parameters, durations): it is built (particles
generated or taken from its checkpoint, walls, drivers, diagnostics, time step), not stepped.
``-m slow`` runs every one.
"""
from __future__ import annotations

import pytest

from granflow.config import load_config
from granflow.experiment import build_simulation, run_experiment
from granflow.io import checkpoint
from tests.conftest import CONFIGS
from tests.shipped import STEPS, checkpoint_source, code_path, few_steps, shipped_run_configs

PATHS = shipped_run_configs(slot_engine=False)
IDS = [p.relative_to(CONFIGS).with_suffix("").as_posix() for p in PATHS]


class Runs:
    """This module's runs, into one folder: each config run at most once, and the first config
    run on each code path."""

    def __init__(self, folder):
        self.folder = folder
        self.results: dict = {}
        self.code_paths: dict = {}

    def out(self, path):
        return self.folder / (path.relative_to(CONFIGS).with_suffix("").as_posix()
                              .replace("/", "__") + ".h5")

    def config(self, path):
        """The config of ``path`` with the few-steps overrides; one that starts from another
        config's checkpoint starts from that config's run here (run first if need be)."""
        over = few_steps(self.out(path))
        source = checkpoint_source(path, PATHS)
        if source is not None:
            self.run(source)
            over.append(f"start_from.checkpoint={checkpoint.path_for(self.out(source))}")
        return load_config(path, over)

    def run(self, path):
        if path not in self.results:
            cfg = self.config(path)
            res = run_experiment(cfg, cfg.output.path, echo=lambda *a: None, progress=False)
            assert res.sim.step == STEPS or res.sim.stop_reason, path
            assert checkpoint.path_for(cfg.output.path).exists(), path
            self.results[path] = res
            self.code_paths.setdefault(code_path(res.sim), path)
        return self.results[path]


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    return Runs(tmp_path_factory.mktemp("shipped"))


def test_there_are_short_form_configs():
    assert len(PATHS) >= 30 and any(p.parent.name == "thesis" for p in PATHS)


@pytest.mark.parametrize("path", PATHS, ids=IDS)
def test_shipped_config_builds_and_its_code_path_runs(path, runs):
    if path in runs.results:  # run already: another config starts from its checkpoint
        return
    sim = build_simulation(runs.config(path))
    assert len(sim.state.pos) > 0 and sim.n_steps == STEPS and sim.dt > 0
    if code_path(sim) in runs.code_paths:
        return  # the same code ran (runs.code_paths names the config); this one's values built
    res = runs.run(path)
    assert code_path(res.sim) == code_path(sim)


@pytest.mark.slow  # the fast test above runs one config per code path
@pytest.mark.parametrize("path", PATHS, ids=IDS)
def test_every_shipped_config_runs(path, runs):
    runs.run(path)
