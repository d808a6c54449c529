"""The shipped run configs (configs/, without fragments and sweep files) and what their tests
share: the few-steps overrides, the checkpoint a config starts from, the code path it runs.

Used by tests/test_config_errors.py (every shipped config validates), tests/test_shipped_runs.py
(the short-form configs run) and tests/slots/test_shipped_configs.py (the slot engine's run).
"""
from __future__ import annotations

from pathlib import Path

from granflow.config.loader import read_yaml
from tests.conftest import CONFIGS

STEPS = 50  # a few steps of each run: it compiles, steps, samples and writes


def shipped_run_configs(slot_engine: bool | None = None) -> list[Path]:
    """The shipped run configs (not fragments with a leading underscore, not sweep files): all
    of them, or those of one engine (the slot engine's have a ``contact:`` section)."""
    paths = [p for p in sorted(CONFIGS.rglob("*.yaml"))
             if not p.name.startswith("_") and "sweeps" not in p.parts]
    if slot_engine is None:
        return paths
    return [p for p in paths if ("contact" in read_yaml(p)) == slot_engine]


def few_steps(out: Path) -> list[str]:
    """Overrides for a short run into ``out``: STEPS steps on one thread (the serial cycle
    compiles in about half the time of the parallel one)."""
    return ["integration.duration=null", f"integration.steps={STEPS}", "threads=1",
            f"output.path={out}"]


def checkpoint_source(path: Path, paths: list[Path]) -> Path | None:
    """The shipped config whose final checkpoint ``path`` starts from (``start_from``), or None
    for a config that starts from nothing saved. Raises if no shipped config writes it."""
    from granflow.io import checkpoint

    wanted = read_yaml(path).get("start_from", {}).get("checkpoint")
    if wanted is None:
        return None
    for p in paths:
        out = read_yaml(p).get("output", {}).get("path")
        if out and str(checkpoint.path_for(out)) == str(wanted):
            return p
    raise AssertionError(f"{path}: no shipped config writes {wanted}")


def code_path(sim) -> tuple:
    """What decides which code a run executes, as opposed to the values it works on: the fused
    cycle's source (``granflow.engine.fuse.render`` of the run's slot selection: sub-model
    kernels, particle dampings, wall drivers, compile-time flags, coefficient layout), the
    kinds of its diagnostics, its checks' expressions, where its particles come from and its
    geometry builder. Two runs with the same code path differ in values only (geometry sizes,
    particle counts, parameters, durations, output paths)."""
    from granflow.engine import fuse

    cfg = sim.cfg
    return (fuse.render(sim.selection),
            tuple(sorted(d.kind for d in cfg.diagnostics)),
            tuple((c.measured, c.expected) for c in cfg.checks),
            tuple(k for k in ("particles", "generate", "pack", "start_from") if getattr(cfg, k)),
            type(cfg.geometry).__name__)
