"""docs/writing-a-contact-model.md, followed word by word: every ``<!-- run -->`` bash block
is executed and every ``<!-- file: PATH -->`` block written, in order, in an empty folder.

The fast variant runs in the current environment and installs the new package with
``pip install --no-deps --target`` instead of ``pip install -e .`` (entry points then come
from that folder on PYTHONPATH); the slow one makes a fresh virtual environment and installs
granflow from this checkout first, exactly as a new user would.
"""
from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
DOC = ROOT / "docs" / "writing-a-contact-model.md"


def steps(text: str):
    pat = re.compile(r"<!-- (run|file: ([^>]+?)) -->\s*```\w*\n(.*?)```", re.S)
    for m in pat.finditer(text):
        yield ("run", None, m.group(3)) if m.group(1) == "run" else \
            ("file", m.group(2).strip(), m.group(3))


def follow(tmp_path: Path, env: dict, fast: bool) -> str:
    work = tmp_path / "work"
    work.mkdir()
    cwd = work
    log = []
    for kind, path, body in steps(DOC.read_text()):
        if kind == "file":
            (cwd / path).write_text(body)
            continue
        for line in body.strip().splitlines():
            log.append(f"$ {line}")
            if line.startswith("cd "):
                cwd = cwd / line[3:].strip()
                continue
            if fast and line.strip() == "pip install -e .":
                site = tmp_path / "site"
                line = (f"{sys.executable} -m pip install -q --no-deps --target {site} .")
                env["PYTHONPATH"] = str(site)
            r = subprocess.run(line, shell=True, cwd=cwd, env=env, capture_output=True,
                               text=True, timeout=900)
            log.append(r.stdout + r.stderr)
            assert r.returncode == 0, "\n".join(log)
    return "\n".join(log)


def _env(bin_dir: Path) -> dict:
    env = dict(os.environ)
    env["PATH"] = f"{bin_dir}{os.pathsep}{env.get('PATH', '')}"
    env.pop("PYTHONPATH", None)
    return env


def _check(log: str) -> None:
    """The sub-model was found, passed the whole suite (the engine checks in 2D and 3D), and
    both example runs (2D, 3D: one source) passed their checks against the closed form."""
    assert "normal.power_law" in log and "granflow-power-law" in log
    assert "submodel.normal.power_law" in log
    assert re.search(r"7 checks in .*: 6 passed, 1 skipped", log), log
    for chk in ("S8_engine_2d", "S9_engine_3d"):
        assert re.search(rf"PASS +{chk}", log), log
    for label in ("speed after the collision equals the approach speed",
                  "contact duration of the closed form"):
        assert log.count(f"[PASS] {label}") == 2, (label, log)
    assert "FAIL" not in log, log
    assert re.search(r"\d+ passed", log), log  # the package's own pytest run


def test_tutorial_in_this_environment(tmp_path):
    _check(follow(tmp_path, _env(Path(sys.executable).parent), fast=True))


@pytest.mark.slow
def test_tutorial_in_a_fresh_environment(tmp_path):
    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True)
    pip = venv / "bin" / "pip"
    subprocess.run([str(pip), "install", "-q", f"{ROOT}[testing]"], check=True, timeout=1800)
    _check(follow(tmp_path, _env(venv / "bin"), fast=False))
