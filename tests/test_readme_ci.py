"""README's test commands are what CI runs: .ci/run executes the README block between
``<!-- ci:begin -->`` and ``<!-- ci:end -->`` line by line; that block installs the example
third-party plugin, runs the suite, builds the docs without warnings and lints."""
from __future__ import annotations

import subprocess
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def ci_commands() -> list[str]:
    """The commands .ci/run would run, extracted by .ci/run's own line."""
    script = (ROOT / ".ci" / "run").read_text()
    (line,) = [s for s in script.splitlines() if s.startswith('cmds="$(sed')]
    out = subprocess.run(["bash", "-c", f"{line}; printf '%s' \"$cmds\""], cwd=ROOT,
                         capture_output=True, text=True, check=True).stdout
    return out.splitlines()


def test_ci_runs_the_readme_block_which_holds_the_whole_check():
    cmds = ci_commands()
    assert 'eval "$cmds"' in (ROOT / ".ci" / "run").read_text()
    assert cmds[0].startswith("pip install") and ".[dev,docs]" in cmds[0]
    assert "pip install -q plugins/examples/granflow-linear-cohesion" in cmds
    assert any(c.startswith("python -m pytest") and '-m "not slow"' in c for c in cmds)
    assert "mkdocs build --strict --quiet" in cmds
    assert cmds[-1] == "ruff check ."
    # one command a line: a failing left side of '&&' would not stop `set -e`
    assert not [c for c in cmds if "&&" in c or "||" in c]


def test_mkdocs_builds_the_python_api_reference():
    cfg = (ROOT / "mkdocs.yml").read_text()
    assert "strict: true" in cfg and "mkdocstrings" in cfg
    assert "::: granflow.api" in (ROOT / "docs" / "python-api.md").read_text()
    assert "python-api.md" in (ROOT / "docs" / "index.md").read_text()
