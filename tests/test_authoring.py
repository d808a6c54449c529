"""The authoring path: `granflow new-plugin` writes a package whose law passes the suite, and
the example third-party package (plugins/examples/granflow-linear-cohesion, a normal-slot
sub-model) is discovered, runs its 2D and 3D configs and passes `granflow check-plugin` once
installed on its own."""
from __future__ import annotations

import importlib
import sys
from pathlib import Path

import pytest

from granflow.cli import main
from granflow.testing import run_checks

ROOT = Path(__file__).resolve().parent.parent
EXAMPLE = ROOT / "plugins" / "examples" / "granflow-linear-cohesion"


def test_new_plugin_scaffold_passes_the_suite(tmp_path, monkeypatch, capsys):
    assert main(["new-plugin", "demo_law", "--dir", str(tmp_path)]) == 0
    root = tmp_path / "granflow-demo-law"
    for rel in ("pyproject.toml", "src/granflow_demo_law/__init__.py",
                "src/granflow_demo_law/model.py", "tests/test_conformance.py",
                "examples/collision2d.yaml", "examples/collision3d.yaml", "README.md"):
        assert (root / rel).is_file(), rel
    text = (root / "pyproject.toml").read_text()
    assert '[project.entry-points.granflow]\ndemo_law = "granflow_demo_law"' in text
    assert main(["new-plugin", "demo_law", "--dir", str(tmp_path)]) == 2  # no overwrite
    assert main(["new-plugin", "Bad-Name", "--dir", str(tmp_path)]) == 2
    monkeypatch.syspath_prepend(str(root / "src"))
    model = importlib.import_module("granflow_demo_law.model")
    try:
        results = run_checks([model.DemoLaw], engine=False)
    finally:
        for m in [m for m in sys.modules if m.startswith("granflow_demo_law")]:
            del sys.modules[m]
    assert {r.plugin for r in results} == {"submodel.normal.demo_law"}
    bad = {r.check: r.message for r in results if not r.ok}
    assert not bad, bad
    assert "next:" in capsys.readouterr().out


def test_example_package_is_not_part_of_granflow():
    import granflow_plugins

    assert not (Path(granflow_plugins.__file__).parent / "examples" / "__init__.py").exists()
    from granflow.plugin_api.registry import get_registry

    for table in get_registry().plugins.values():
        for cls in table.values():
            assert "granflow_linear_cohesion" not in cls.__module__ or \
                "granflow-linear-cohesion" in get_registry().origin[cls]


installed = importlib.util.find_spec("granflow_linear_cohesion") is not None
needs_example = pytest.mark.skipif(
    not installed, reason="install the example first: pip install "
    "plugins/examples/granflow-linear-cohesion")


@needs_example
def test_example_package_discovered_runs_and_passes(capsys):
    """The example is a normal-slot sub-model: listed, both examples (2D, 3D) pass their
    checks, and check-plugin passes (engine checks in both dimensions)."""
    assert main(["plugins", "--kind", "submodel"]) in (0, 1)
    out = capsys.readouterr().out
    assert "normal.linear_cohesion  [granflow-linear-cohesion==" in out
    for config in ("collision2d.yaml", "collision3d.yaml"):
        assert main(["run", str(EXAMPLE / "examples" / config), "--no-progress"]) == 0
        assert capsys.readouterr().out.count("[PASS]") == 2, config
    assert main(["check-plugin", "granflow-linear-cohesion"]) == 0
    out = capsys.readouterr().out
    assert "1 plugin(s)" in out and "FAIL" not in out
    assert "submodel.normal.linear_cohesion" in out
    for chk in ("S8_engine_2d", "S9_engine_3d"):
        assert f"PASS  {chk}" in out, out
