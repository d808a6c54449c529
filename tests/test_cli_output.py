"""The CLI end to end: validate, schema, run with HDF5 + XDMF output readable by plain h5py."""
from __future__ import annotations

import json

import h5py
import numpy as np
import yaml

from granflow.cli import main
from granflow.io.snapshots import read_snapshot, snapshot_times
from tests.conftest import CONFIGS


def test_validate_ok_and_error(tmp_path, capsys):
    assert main(["validate", str(CONFIGS / "thesis" / "case2_head_on_tension.yaml")]) == 0
    bad = tmp_path / "bad.yaml"
    bad.write_text((CONFIGS / "thesis" / "case2_head_on_tension.yaml").read_text()
                   .replace("beta_n: 0.3", "beta_n: -0.3"))
    assert main(["validate", str(bad)]) == 2
    err = capsys.readouterr().err
    assert "damping.0.beta_n" in err and "-0.3" in err


def test_schema_is_json_schema(capsys):
    assert main(["schema"]) == 0
    schema = json.loads(capsys.readouterr().out)
    assert schema["title"] == "RunConfig"
    assert "contact_model" in schema["properties"]


def test_run_writes_documented_hdf5(tmp_path, capsys):
    cfg = tmp_path / "case.yaml"
    raw = yaml.safe_load((CONFIGS / "thesis" / "case2_head_on_tension.yaml").read_text())
    raw["diagnostics"].append({"kind": "snapshots", "every_steps": 2000})
    raw["diagnostics"].append({"kind": "timeseries", "every_steps": 500,
                               "quantities": ["particle.0.vx", "contacts"]})
    cfg.write_text(yaml.safe_dump(raw))
    out = tmp_path / "run.h5"
    code = main(["run", str(cfg), "-o", str(out), "--no-progress", "--set", "damping.0.beta_n=0.2"])
    text = capsys.readouterr().out
    assert code == 0, text
    assert "resolved contact parameters" in text and "steps per contact" in text
    assert "[PASS]" in text
    with h5py.File(out) as f:
        stored = yaml.safe_load(f.attrs["config_yaml"])
        # the resolved config, overrides included, as it ran: the short form's slots
        assert stored["contact"]["damping"]["beta_n"] == 0.2
        manifest = json.loads(f.attrs["plugin_manifest"])
        assert {"kind": "contact_model", "name": "hooke"}.items() <= manifest[0].items() or any(
            m["name"] == "hooke" for m in manifest)
        col = f["tables/collisions"]
        assert col["e_n"].shape == (1,)
        assert 0.5 < col["e_n"][0] < 0.56
        e = f["timeseries/energy"]
        assert set(e) >= {"t", "kinetic", "dashpot", "balance"}
        snaps = snapshot_times(f)
        assert len(snaps) >= 10
        assert read_snapshot(f, 0)["position"].shape == (2, 2)
        h = f["timeseries/history"]
        assert np.all(np.diff(h["t"][()]) > 0)
        assert "energy.balance_error_relative" in f["summary"].attrs
    xdmf = out.with_suffix(".xdmf").read_text()
    assert xdmf.count("<Grid Name=\"step") == len(snaps) and "run.h5:/particles/all/position/value" in xdmf


def test_run_reports_config_errors_without_traceback(tmp_path, capsys):
    bad = tmp_path / "bad.yaml"
    bad.write_text("materials: {ball: {density: 1}}\nparticles: []\n")
    assert main(["run", str(bad)]) == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err and "particles" in err
