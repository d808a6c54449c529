"""granflow's threading layer and thread count (engine/threads.py): omp without being told,
also where libtbb is on the library path; the documented override; fewer threads where other
processes keep the cores busy; the run report names the layer and the threads."""
from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numba
import pytest

from granflow.engine import threads
from tests.conftest import build

# a tiny parallel function after importing granflow.engine: which layer did numba launch?
PROBE = """
import numba, numpy as np
import granflow.engine
@numba.njit(parallel=True)
def total(a):
    s = 0.0
    for i in numba.prange(len(a)):
        s += a[i]
    return s
total(np.ones(64))
print(numba.threading_layer())
"""


def probe_layer(code: str = PROBE, **env) -> str:
    """The layer a fresh process launches, without the layer variables of this one (importing
    granflow.engine here set NUMBA_THREADING_LAYER_PRIORITY, which children inherit)."""
    e = {k: v for k, v in os.environ.items()
         if k not in (threads.ENV_LAYER, threads.ENV_PRIORITY)}
    e.update(env)
    out = subprocess.run([sys.executable, "-c", code], env=e, capture_output=True, text=True,
                         timeout=300)
    assert out.returncode == 0, out.stderr
    return out.stdout.split()[-1]


def libtbb_dir() -> str | None:
    """A folder holding libtbb.so.12 (the pip wheel 'tbb' puts one in <prefix>/lib)."""
    for d in (Path(sys.prefix) / "lib", Path("/usr/lib/x86_64-linux-gnu")):
        if (d / "libtbb.so.12").exists():
            return str(d)
    return None


@pytest.mark.skipif(not threads.layer_loads("omp")[0], reason="no OpenMP runtime here")
def test_omp_without_numba_threading_layer_set():
    assert probe_layer() == "omp"


@pytest.mark.skipif(not threads.layer_loads("omp")[0] or libtbb_dir() is None,
                    reason="needs the OpenMP runtime and a libtbb.so.12")
def test_omp_even_where_numba_would_pick_tbb():
    env = {"LD_LIBRARY_PATH": libtbb_dir()}
    assert probe_layer(**env) == "omp"
    # without granflow's order numba itself takes tbb there: the case this guards against
    assert probe_layer(PROBE.replace("import granflow.engine", ""), **env) == "tbb"


def test_numba_threading_layer_override_is_used():
    assert probe_layer(NUMBA_THREADING_LAYER="workqueue") == "workqueue"


@pytest.mark.parametrize(("cores", "load", "free"), [(2, 0.05, 2), (2, 1.0, 1), (2, 0.6, 1),
                                                      (2, 2.0, 1), (4, 1.0, 3), (1, 0.0, 1)])
def test_free_cores(cores, load, free):
    assert threads.free_cores(cores, load) == free


def test_fewer_threads_when_the_cores_are_busy(monkeypatch):
    monkeypatch.setenv(threads.ENV_ADAPT, "1")
    monkeypatch.setattr(threads, "usable_cores", lambda: 2)
    monkeypatch.setattr(numba.config, "NUMBA_NUM_THREADS", 2)
    busy = threads.choose_threads(2, 5000, 1000, measure=lambda: (1.0, "test"))
    assert busy.count == 1 and busy.requested == 2 and "1.0 of 2 cores busy" in busy.note
    quiet = threads.choose_threads(2, 5000, 1000, measure=lambda: (0.1, "test"))
    assert quiet.count == 2 and quiet.note == ""
    assert threads.choose_threads(None, 5000, 1000, measure=lambda: (1.0, "")).count == 1
    assert threads.choose_threads(None, 10, 1000, measure=lambda: (0.0, "")).count == 1
    monkeypatch.setenv(threads.ENV_ADAPT, "0")
    assert threads.choose_threads(2, 5000, 1000, measure=lambda: (1.0, "test")).count == 2


def test_more_threads_than_numba_has_is_refused(monkeypatch):
    monkeypatch.setattr(numba.config, "NUMBA_NUM_THREADS", 2)
    with pytest.raises(ValueError, match="threads: 3 requested, but numba has 2"):
        threads.choose_threads(3, 5000, 1000)


def test_other_load_is_within_the_cores():
    load, how = threads.other_load(0.05)
    assert 0.0 <= load <= threads.usable_cores() + 1e-9 and how


def test_report_names_layer_and_threads(tmp_path):
    """A run's report: the serial cycle on one thread; a parallel layer line from the
    report's formatter (a parallel compile is too slow for this test)."""
    from granflow.experiment import run_experiment

    raw = {"dimension": 2, "gravity": [0.0, -9.81],
           "materials": {"m": {"density": 2500, "friction": 0.3, "kn": 1e4, "kt": 1e4}},
           "contact": {"normal": {"kind": "hooke"},
                       "damping": {"kind": "viscous", "beta_n": 0.5},
                       "tangential": {"kind": "linear_history"}},
           "particles": [{"x": 0.0, "y": 0.005, "radius": 0.005, "material": "m"}],
           "walls": [{"id": "floor", "points": [[-0.1, 0.0], [0.1, 0.0]], "material": "m"}],
           "integration": {"dt": 1e-5, "duration": 1e-3}, "threads": 1}
    lines: list[str] = []
    run_experiment(build(raw), tmp_path / "r.h5", echo=lines.append, progress=False)
    assert any(line.strip() == "threads: 1 (serial cycle, no threading layer)"
               for line in lines), lines
    text = threads.report_line(2, True, threads.ThreadChoice(2, 2))
    assert text.startswith("threads: 2 on numba's '") and "threading layer" in text
    reduced = threads.report_line(1, True, threads.ThreadChoice(1, 2, "busy"))
    assert "(2 requested)" in reduced and reduced.endswith("; busy")
