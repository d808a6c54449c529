"""The command line's habits: --version, -q/-v, help text for every argument, coarse progress
off a terminal, a run without output says so, config paths relative to the config file, and
new-plugin refusing installed names."""
from __future__ import annotations

import argparse
import io
import subprocess
import sys
from pathlib import Path
from types import SimpleNamespace

import pytest

import granflow
from granflow.cli import build_parser, main

ROOT = Path(__file__).resolve().parent.parent
CASE2 = ROOT / "configs" / "thesis" / "case2_head_on_tension.yaml"


def test_version():
    r = subprocess.run([sys.executable, "-m", "granflow", "--version"], capture_output=True,
                       text=True, check=True)
    assert r.stdout.strip() == f"granflow {granflow.__version__}"


def _parsers(parser, path=("granflow",)):
    yield path, parser
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for name, sub in action.choices.items():
                yield from _parsers(sub, (*path, name))


def test_every_argument_has_help_text():
    parsers = list(_parsers(build_parser()))
    missing = [f"{' '.join(path)}: {a.dest}" for path, p in parsers
               for a in p._actions if not (a.help or "").strip()]
    assert not missing, missing
    for _, p in parsers:
        assert p.format_help()  # every help text formats (a stray '%' would raise here)


@pytest.mark.parametrize("argv", [["-q", "validate", str(CASE2)], ["validate", "-q", str(CASE2)],
                                  ["validate", str(CASE2), "--quiet"]])
def test_quiet_before_or_after_the_sub_command(argv, capsys):
    assert main(argv) == 0
    assert capsys.readouterr().out == ""
    assert main(["validate", str(CASE2)]) == 0
    assert "valid" in capsys.readouterr().out


def test_quiet_echo_keeps_warnings_and_failed_checks(capsys):
    from granflow.cli.verbosity import echo_for, level

    quiet = SimpleNamespace(quiet=True, verbose=2)
    assert level(quiet) == -1 and level(SimpleNamespace(verbose=2)) == 2
    echo = echo_for(quiet)
    for line in ("granflow run: x", "  WARNING a - b: a contact lasts only 3.0 steps",
                 "    [PASS] fine", "    [FAIL] t_c: measured 1, expected 2"):
        echo(line)
    out, err = capsys.readouterr()
    assert out == ""
    assert err.splitlines() == ["  WARNING a - b: a contact lasts only 3.0 steps",
                                "    [FAIL] t_c: measured 1, expected 2"]


def test_quiet_stream_keeps_failures_with_their_explanation():
    from granflow.cli.verbosity import QuietStream

    err = io.StringIO()
    out = QuietStream(err)
    out.write("granflow conformance suite 1\n  PASS  C1 fine\n  FAIL  C2 broken\n")
    out.write("        the law: f = k d\n        inputs: d = 1\n  PASS  C3 fine\nsweep: 3 ok\n")
    out.write("sweep: FAILED r002 (lost): its worker died\nPROBLEM plugin x: import failed")
    out.flush()
    assert err.getvalue().splitlines() == [
        "  FAIL  C2 broken", "        the law: f = k d", "        inputs: d = 1",
        "sweep: FAILED r002 (lost): its worker died", "PROBLEM plugin x: import failed"]


@pytest.mark.parametrize("argv, product", [
    (["schema"], '"$schema"'),                      # a product on stdout is kept with -q
    (["plugins", "--kind", "damping"], "damping:"),
    (["new-plugin", "quiet_law"], None),              # a report ("wrote ...") is not
])
def test_quiet_on_every_sub_command(argv, product, tmp_path, capsys):
    extra = ["--dir", str(tmp_path)] if argv[0] == "new-plugin" else []
    assert main([*argv, *extra]) == 0
    loud = capsys.readouterr().out
    assert loud.strip()
    if argv[0] == "new-plugin":
        extra = ["--dir", str(tmp_path / "again")]
    assert main(["-q", *argv, *extra]) == 0
    got = capsys.readouterr()
    assert got.err == ""
    if product is None:
        assert got.out == ""
    else:
        assert product in got.out and got.out == loud


def test_quiet_and_verbose_reach_nested_sub_commands_and_errors(tmp_path, capsys):
    missing = str(tmp_path / "missing.h5")
    assert main(["plot", "flow", missing, "-o", str(tmp_path / "f.png"), "-q"]) == 2
    got = capsys.readouterr()
    assert got.out == "" and "granflow plot flow: error:" in got.err
    for argv in (["export", missing, "-f", "csv"], ["upgrade", missing, str(tmp_path / "n.h5")]):
        assert main(argv) == 2
        assert "Traceback" not in capsys.readouterr().err
        assert main(["-v", *argv]) == 2
        err = capsys.readouterr().err
        assert "Traceback" in err and err.rstrip().splitlines()[-1].startswith(f"granflow {argv[0]}: error:")


def test_verbose_run_names_its_plugins_and_shows_the_traceback(tmp_path, capsys):
    out = tmp_path / "not_ours.h5"
    out.write_text("someone else's file")  # refused before anything is compiled
    assert main(["run", "-v", str(CASE2), "-o", str(out)]) == 2
    got = capsys.readouterr()
    assert "plugins used:" in got.out and "submodel normal.hooke: granflow==" in got.out
    assert "kernel cache:" in got.out
    assert "Traceback" in got.err and got.err.rstrip().splitlines()[-1].startswith("error:")
    assert main(["run", str(CASE2), "-o", str(out)]) == 2
    got = capsys.readouterr()
    assert "plugins used:" not in got.out and "Traceback" not in got.err


class _FakeSim:
    n_steps, dt = 1000, 1e-3
    state = SimpleNamespace(pos=[0.0])

    def __init__(self):
        self.step = 0

    @property
    def time(self):
        return self.step * self.dt


@pytest.mark.parametrize("seconds_per_percent, lines", [(1.0, 10), (10.0, 16)])
def test_progress_off_a_terminal_every_minute_or_tenth(monkeypatch, seconds_per_percent, lines):
    """Called every second of a run as the run loop does: a line per 10 % (fast run) or per
    60 s (slow run: 1000 s, 16 lines), never one per call."""
    from granflow import experiment

    clock = [0.0]
    monkeypatch.setattr(experiment.time, "perf_counter", lambda: clock[0])
    stream = io.StringIO()
    bar = experiment.Progress(stream)
    sim = _FakeSim()
    calls = 0
    while sim.step < sim.n_steps:
        clock[0] += 1.0
        sim.step = min(sim.n_steps, round(clock[0] / seconds_per_percent * 10))
        bar(sim)
        calls += 1
    printed = stream.getvalue().splitlines()
    assert calls >= 100 and len(printed) == lines
    assert all("%" in line and "ETA" in line for line in printed)


def test_a_run_without_output_says_so():
    from granflow.experiment import run_experiment
    from tests.test_python_api import doc_blocks

    ns: dict = {}
    exec(compile(doc_blocks()[0][0], "python-api.md", "exec"), ns)  # noqa: S102 - the page's config
    lines: list[str] = []
    run_experiment(ns["cfg"], None, echo=lines.append, progress=False)
    assert any("no output file: nothing is saved" in line for line in lines), lines


def test_config_paths_are_relative_to_the_file_that_gives_them(tmp_path, monkeypatch):
    from granflow.config.loader import read_yaml

    (tmp_path / "base").mkdir()
    (tmp_path / "study" / "deep").mkdir(parents=True)
    (tmp_path / "base" / "b.yaml").write_text(
        "start_from: {checkpoint: runs/fill.checkpoint.h5}\noutput: {path: base.h5}\n"
        "walls: [{id: w, mesh: {file: mesh/w.stl}}]\n")
    (tmp_path / "study" / "deep" / "v.yaml").write_text(
        "extends: ../../base/b.yaml\noutput: {path: ../out/v.h5}\n")
    monkeypatch.chdir(tmp_path)
    raw = read_yaml("study/deep/v.yaml")
    assert raw["output"]["path"] == str(Path("study/out/v.h5"))
    assert raw["start_from"]["checkpoint"] == str(Path("base/runs/fill.checkpoint.h5"))
    assert raw["walls"][0]["mesh"]["file"] == str(Path("base/mesh/w.stl"))
    monkeypatch.chdir(tmp_path / "study")
    assert read_yaml("deep/v.yaml")["output"]["path"] == str(Path("out/v.h5"))
    absolute = tmp_path / "abs.h5"
    (tmp_path / "a.yaml").write_text(f"output: {{path: '{absolute}'}}\n")
    assert read_yaml(tmp_path / "a.yaml")["output"]["path"] == str(absolute)


def test_shipped_hopper_configs_write_and_read_under_runs(monkeypatch):
    """The hopper chain (fill, then discharge from its checkpoint) meets at one file under
    runs/, from whatever folder granflow is run."""
    from granflow.config.loader import apply_overrides, read_yaml

    monkeypatch.chdir(ROOT / "docs")
    for folder in ("configs/hopper", "configs/hopper/small"):
        fill = read_yaml(ROOT / folder / "fill.yaml")["output"]["path"]
        start = read_yaml(ROOT / folder / "discharge.yaml")["start_from"]["checkpoint"]
        assert Path(fill).parent == Path(start).parent
        assert Path(start).name == "fill.checkpoint.h5"
        assert Path(fill).parent.relative_to(ROOT / "runs")
    raw = apply_overrides(read_yaml(ROOT / "configs/hopper/fill.yaml"), ["output.path=x.h5"])
    assert raw["output"]["path"] == "x.h5"  # --set: from the current folder


@pytest.mark.parametrize("argv, why", [
    (["hooke"], "an installed contact model has this name"),
    (["hertz", "--slot", "normal"], "an installed normal sub-model has this name"),
    (["builtin"], "entry point 'builtin'"),
])
def test_new_plugin_refuses_installed_names(tmp_path, capsys, argv, why):
    assert main(["new-plugin", *argv, "--dir", str(tmp_path)]) == 2
    assert why in capsys.readouterr().err
    assert not any(tmp_path.iterdir())
