"""`granflow new-plugin NAME [--slot normal]` writes a normal-slot sub-model package (the
default: slots are the only kind of contact law) whose kernel passes the suite's contract
checks; other slot values are refused by name. (The engine checks
and the example runs of the package are exercised by tests/test_tutorial.py.)"""
from __future__ import annotations

import importlib
import sys

import yaml

from granflow.abi import ABI_VERSION
from granflow.cli import main
from granflow.testing import run_checks


def test_slot_normal_scaffold_passes_the_contract_checks(tmp_path, monkeypatch, capsys):
    assert main(["new-plugin", "demo_slot", "--slot", "normal", "--dir", str(tmp_path)]) == 0
    root = tmp_path / "granflow-demo-slot"
    for rel in ("pyproject.toml", "src/granflow_demo_slot/__init__.py",
                "src/granflow_demo_slot/model.py", "tests/test_conformance.py",
                "examples/collision3d.yaml", "examples/collision2d.yaml", "README.md"):
        assert (root / rel).is_file(), rel
    assert '[project.entry-points.granflow]\ndemo_slot = "granflow_demo_slot"' in \
        (root / "pyproject.toml").read_text()
    init = (root / "src/granflow_demo_slot/__init__.py").read_text()
    assert "def granflow_submodels" in init and "granflow_contact_models" not in init
    assert "PluginConformance" in (root / "tests/test_conformance.py").read_text()
    for dim in (2, 3):
        cfg = yaml.safe_load((root / f"examples/collision{dim}d.yaml").read_text())
        assert cfg["dimension"] == dim and cfg["contact"]["normal"] == {"kind": "demo_slot"}
        assert len(cfg["gravity"]) == dim and cfg["checks"]
    out = capsys.readouterr().out
    assert "granflow check-plugin normal.demo_slot" in out

    monkeypatch.syspath_prepend(str(root / "src"))
    model = importlib.import_module("granflow_demo_slot.model")
    try:
        cls = model.DemoSlot
        assert cls.slot == "normal" and cls.abi_version == ABI_VERSION
        results = run_checks([cls], engine=False)
    finally:
        for m in [m for m in sys.modules if m.startswith("granflow_demo_slot")]:
            del sys.modules[m]
    assert {r.check for r in results} >= {"C1_contract", "C2_schema", "C4_compiles", "S5_pack"}
    bad = {r.check: r.message for r in results if not r.ok}
    assert not bad, bad


def test_other_slots_are_refused_with_the_allowed_ones(tmp_path, capsys):
    for slot in ("tangential", "bogus"):
        assert main(["new-plugin", "x", "--slot", slot, "--dir", str(tmp_path)]) == 2
        err = capsys.readouterr().err
        assert f"--slot '{slot}'" in err and "allowed: normal" in err
    assert not any(tmp_path.iterdir())  # nothing written


def test_without_slot_the_package_is_a_normal_sub_model(tmp_path):
    """Slots are the only kind of contact law: the default is --slot normal, file for file."""
    assert main(["new-plugin", "demo_law", "--dir", str(tmp_path / "a")]) == 0
    assert main(["new-plugin", "demo_law", "--slot", "normal", "--dir", str(tmp_path / "b")]) == 0
    a, b = (tmp_path / d / "granflow-demo-law" for d in "ab")
    files = sorted(p.relative_to(a) for p in a.rglob("*") if p.is_file())
    assert files == sorted(p.relative_to(b) for p in b.rglob("*") if p.is_file())
    assert all((a / f).read_text() == (b / f).read_text() for f in files)
    assert not (a / "examples/collision.yaml").exists()
    init = (a / "src/granflow_demo_law/__init__.py").read_text()
    assert "def granflow_submodels" in init and "granflow_contact_models" not in init
    assert "ContactModel" not in (a / "src/granflow_demo_law/model.py").read_text()
