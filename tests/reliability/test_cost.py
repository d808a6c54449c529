"""Cost before commitment (issue #14, class 5), through the real command line: every run says
its particles, steps, estimated time and memory before any work; a large one (a units mistake
that packs a million spheres) is refused off a terminal without ``--yes``, asked about on a
terminal, and never packed before that; Ctrl-C while the spheres are packed or the kernel is
compiled ends at once with exit code 130, a message and nothing written (granflow.cost,
granflow.interrupt, docs/reliability.md)."""
from __future__ import annotations

import os
import pty
import signal
import time

import pytest

from granflow import cost
from tests.reliability._cli import assert_ended, granflow, start, write_config
from tests.reliability.test_blowups import _raw

pytestmark = pytest.mark.skipif(os.name == "nt", reason="POSIX signals and terminals")


def _packed(count, duration=0.5, **pack) -> dict:
    """A periodic box packed with ``count`` glass beads (radius 1-1.5 mm) over a floor."""
    return {
        "dimension": 3, "gravity": [0, 0, -9.81],
        "domain": {"periodic_x": [0, 1.0], "periodic_y": [0, 1.0]},
        "materials": {"glass": {"density": 2500, "friction": 0.4, "kn": 1e4, "kt": 1e4}},
        "contact": {"normal": {"kind": "hooke"}, "tangential": {"kind": "linear_history"}},
        "pack": {"region": {"kind": "box", "lo": [0, 0, 0.002], "hi": [1.0, 1.0, 1.0]},
                 "radius": {"kind": "uniform", "lo": 0.001, "hi": 0.0015}, "count": count,
                 "material": "glass", **pack},
        "walls": [{"id": "floor", "plane": {"point": [0, 0, 0], "normal": [0, 0, 1]},
                   "material": "glass"}],
        "integration": {"dt": 1e-5, "duration": duration},
    }


@pytest.fixture
def million(tmp_path):
    return write_config(tmp_path / "million.yaml", _packed(1_000_000))


def test_a_million_sphere_bed_is_refused_off_a_terminal_without_yes(million, tmp_path):
    out = tmp_path / "run.h5"
    t0 = time.monotonic()
    r = granflow("run", million, "-o", out)
    err = assert_ended(r, 2, "this run is large", "1000000 particles", "50000 steps",
                       "--yes")
    assert "estimated wall time" in err
    assert "packing 1000000" not in r.stdout  # refused before a single sphere is placed
    assert time.monotonic() - t0 < 60 and not out.exists()


def test_on_a_terminal_the_large_run_is_asked_about_and_no_stops_it(million, tmp_path):
    controller, terminal = pty.openpty()
    try:
        proc = start("run", million, "-o", tmp_path / "run.h5", stdin=terminal)
        os.write(controller, b"n\n")
        out, err = proc.communicate(timeout=120)
    finally:
        os.close(controller)
        os.close(terminal)
    assert proc.returncode == 2, out + err
    assert "Run it? [y/N]" in err and "not confirmed" in err and "Traceback" not in err


def test_every_run_prints_its_cost_estimate_first(tmp_path):
    raw = _raw(steps=20)
    r = granflow("run", write_config(tmp_path / "small.yaml", raw), "--no-progress")
    assert_ended(r, 0)
    line = next(s for s in r.stdout.splitlines() if "cost estimate" in s)
    assert "48 particles, 20 steps" in line and "memory about" in line
    assert r.stdout.index("cost estimate") < r.stdout.index("kernel loaded" if "kernel loaded"
                                                            in r.stdout else "kernel compiled")


def test_the_estimate_scales_with_particles_steps_and_threads():
    small = cost.Estimate(1000, 1000, 3, 1)
    assert cost.Estimate(2000, 1000, 3, 1).seconds == pytest.approx(2 * small.seconds)
    assert cost.Estimate(1000, 3000, 3, 1).seconds == pytest.approx(3 * small.seconds)
    assert cost.Estimate(1000, 1000, 3, 2).seconds < small.seconds
    assert small.seconds == pytest.approx(1e6 * cost.COST_PER_PARTICLE_STEP[3])
    assert not small.too_large()
    big = cost.Estimate(10**6, 10**6, 3, 1)
    assert any("wall time" in why for why in big.too_large())
    assert cost.confirmation(yes=True)(big) is True
    assert cost.confirmation(yes=False)(small) is False


def _wait_for(proc, text: str, timeout=120.0) -> None:
    """Read the child's stdout until a line holds ``text`` (it runs unbuffered)."""
    t0 = time.monotonic()
    while True:
        line = proc.stdout.readline()
        assert line or proc.poll() is None, proc.communicate()
        if text in line:
            return
        assert time.monotonic() - t0 < timeout, f"'{text}' never printed"


def _interrupt(proc, after: str) -> tuple[str, float]:
    _wait_for(proc, after)
    time.sleep(1.0)  # well inside the phase
    t0 = time.monotonic()
    proc.send_signal(signal.SIGINT)
    _out, err = proc.communicate(timeout=30)
    return err, time.monotonic() - t0


def test_ctrl_c_while_the_spheres_are_packed(tmp_path):
    cfg = write_config(tmp_path / "pack.yaml", _packed(200_000, duration=1e-4))
    out = tmp_path / "run.h5"
    proc = start("run", cfg, "-o", out, "--yes", PYTHONUNBUFFERED="1")
    err, took = _interrupt(proc, "packing 200000 spheres")
    assert proc.returncode == 130, err
    assert "while generating the particles: nothing was written" in err
    assert "Traceback" not in err and took < 10
    assert not out.exists() and not (tmp_path / "run.h5.lock").exists()


def test_ctrl_c_while_the_kernel_is_compiled(tmp_path):
    """A cold cache (its own folder): the compilation takes tens of seconds, most of them in
    LLVM; Ctrl-C is answered within seconds all the same."""
    cfg = write_config(tmp_path / "cold.yaml", _raw(steps=20))
    out = tmp_path / "run.h5"
    proc = start("run", cfg, "-o", out, PYTHONUNBUFFERED="1",
                 GRANFLOW_CACHE_DIR=str(tmp_path / "cache"))
    err, took = _interrupt(proc, "compiling the kernel")
    assert proc.returncode == 130, err
    assert "while compiling the kernel: nothing was written" in err
    assert "Traceback" not in err and took < 10
    assert not out.exists() and not (tmp_path / "run.h5.lock").exists()
