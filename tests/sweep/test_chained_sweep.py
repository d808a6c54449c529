"""A sweep with a fill stage: one fill per seed, run first, and every run of the sweep started
from its own fill's checkpoint (granflow/sweep, ``fill:``). The problem is tiny: 12 disks
generated in a box and settled for 0.02 s (the fill), then the floor removed for 0.02 s (the
runs), on a LocalCluster of 2 workers."""
from __future__ import annotations

import csv
import json

import numpy as np
import pytest
import yaml

from granflow.io import checkpoint
from granflow.sweep.execute import prepare, run_sweep
from granflow.sweep.spec import SweepError

pytest.importorskip("distributed")

BOX = {"materials": {"grain": {"density": 1000.0, "friction": 0.3, "kn": 1e5, "ks": 1e5},
                     "steel": {"friction": 0.3, "kn": 1e5, "ks": 1e5}},
       "gravity": [0.0, -9.81],
       "walls": [{"id": "floor", "points": [[0.0, 0.0], [0.1, 0.0]], "material": "steel"},
                 {"id": "left", "points": [[0.0, 0.2], [0.0, 0.0]], "material": "steel"},
                 {"id": "right", "points": [[0.1, 0.0], [0.1, 0.2]], "material": "steel"}],
       "contact_model": {"kind": "hooke"},
       "damping": [{"kind": "local", "alpha": 0.3}],
       "output": {"checkpoint_every": None}}


def _configs(tmp_path):
    fill = {**BOX, "title": "box fill",
            "generate": {"region": [[0.0, 0.0], [0.1, 0.0], [0.1, 0.1], [0.0, 0.1]],
                         "radius": {"kind": "uniform", "lo": 0.008, "hi": 0.01}, "count": 12,
                         "porosity": 0.6, "seed": 1, "material": "grain"},
            "integration": {"dt": 2e-5, "duration": 0.02}}
    run = {**BOX, "title": "box discharge", "start_from": {"checkpoint": "set-by-the-sweep"},
           "events": [{"at": 0.0, "remove": ["floor"]}],
           "integration": {"dt": 2e-5, "duration": 0.15},
           "diagnostics": [{"kind": "flow", "line_y": -0.002, "every": 1e-3}]}
    (tmp_path / "fill.yaml").write_text(yaml.safe_dump(fill))
    (tmp_path / "run.yaml").write_text(yaml.safe_dump(run))


def _sweep(tmp_path, **extra) -> str:
    spec = {"base": "run.yaml", "parameters": {"materials.grain.friction": [0.1, 0.5]},
            "seeds": [1, 2], "fill": {"base": "fill.yaml"}, "outputs": ["flow.total"],
            "directory": str(tmp_path / "runs"), "cache_dir": str(tmp_path / "cache"), **extra}
    path = tmp_path / "chained.yaml"
    path.write_text(yaml.safe_dump(spec, sort_keys=False))
    return str(path)


def test_fill_per_seed_then_the_runs_from_it(tmp_path):
    _configs(tmp_path)
    plan = prepare(_sweep(tmp_path))
    assert [f.params for f in plan.fills] == [{"generate.seed": 1}, {"generate.seed": 2}]
    assert [r.fill for r in plan.runs] == [plan.fills[k].run_id for k in (0, 1, 0, 1)]
    for run in plan.runs:  # the seed went to the fill; the run starts from its checkpoint
        raw = plan.raws[run.run_id]
        assert "generate" not in raw
        assert raw["start_from"]["checkpoint"] == str(checkpoint.path_for(
            plan.directory / run.fill / "run.h5"))
    out = run_sweep(plan, workers=2)
    assert [r["status"] for r in out.rows] == ["ok"] * 4
    with open(plan.directory / "fills.csv", newline="") as fh:
        fills = list(csv.DictReader(fh))
    assert [(f["generate.seed"], f["status"]) for f in fills] == [("1", "ok"), ("2", "ok")]
    # each run starts from its fill's final state: same seed, same start; seeds differ
    starts = {}
    for run in plan.runs:
        saved = checkpoint.load(plan.run_dir(run) / "run.checkpoint.h5")
        cfg = yaml.safe_load(saved.meta["config_yaml"])
        assert cfg["start_from"]["checkpoint"].endswith(f"{run.fill}/run.checkpoint.h5")
        starts.setdefault(run.fill, []).append(run.run_id)
    def saved_pos(path):
        state = checkpoint.load(path).state  # either engine's layout
        return state["P"]["pos"] if "P" in state else state["pos"]

    fill_pos = [saved_pos(plan.directory / f.run_id / "run.checkpoint.h5") for f in plan.fills]
    assert not np.allclose(fill_pos[0], fill_pos[1])
    assert {k: len(v) for k, v in starts.items()} == {f.run_id: 2 for f in plan.fills}
    # the floor is gone: disks of every run fall through (3-6 of the 12 within 0.15 s)
    assert all(0 < r["flow.total"] <= 12 for r in out.rows)
    # a rerun executes nothing: fills and runs are finished
    again = run_sweep(prepare(_sweep(tmp_path)), workers=1)
    assert again.executed == 0
    assert json.loads((plan.run_dir(plan.runs[0]) / "result.json").read_text())["status"] == "ok"


def test_fill_keys_must_be_parameters_and_a_broken_fill_is_named(tmp_path):
    _configs(tmp_path)
    with pytest.raises(SweepError, match="fill.keys materials.grain.kn: not among the parameters"):
        prepare(_sweep(tmp_path, fill={"base": "fill.yaml", "keys": ["materials.grain.kn"]}))
    with pytest.raises(SweepError, match=r"f0001-\w+ \(fill: generate.seed=2\)"):
        prepare(_sweep(tmp_path, seeds=[1, 2], fill={"base": "fill.yaml", "fixed": {
            "generate.radius.lo": 0.05}}))
