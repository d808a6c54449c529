"""The Python API (granflow.api) as docs/python-api.md shows it, and what the page promises.

The page's ``python`` blocks run in order in one namespace (as a notebook would run them);
each output a block prints is compared with the ``text`` block after it (``...`` matches
anything, as doctest's ELLIPSIS). The other tests reuse the page's configs, so no kernel is
compiled that the page did not compile already.
"""
from __future__ import annotations

import contextlib
import doctest
import io
import re
from pathlib import Path

import numpy as np
import pytest

import granflow

DOC = Path(__file__).resolve().parent.parent / "docs" / "python-api.md"
_BLOCK = re.compile(r"```(python|text)\n(.*?)```", re.S)


def doc_blocks() -> list[tuple[str, str | None]]:
    """(code, expected output or None) for each python block of the page."""
    blocks = _BLOCK.findall(DOC.read_text())
    out = []
    for k, (lang, body) in enumerate(blocks):
        if lang == "python":
            nxt = blocks[k + 1] if k + 1 < len(blocks) else None
            out.append((body, nxt[1] if nxt and nxt[0] == "text" else None))
    return out


@pytest.fixture(scope="module")
def page():
    """The namespace after running the page, and what each block printed."""
    ns: dict = {"__name__": "python_api_page"}
    printed = []
    for code, _ in doc_blocks():
        buf = io.StringIO()
        with contextlib.redirect_stdout(buf):
            exec(compile(code, str(DOC), "exec"), ns)  # noqa: S102 - the page's own examples
        printed.append(buf.getvalue())
    return ns, printed


def test_the_page_runs_as_shown(page):
    _, printed = page
    checker = doctest.OutputChecker()
    blocks = doc_blocks()
    assert len(blocks) >= 6
    for (code, expected), got in zip(blocks, printed, strict=True):
        if expected is None:
            continue
        assert checker.check_output(expected, got, doctest.ELLIPSIS), (
            f"block\n{code}\nprinted\n{got}\nthe page shows\n{expected}")


def _fresh(cfg):
    return granflow.Simulation(cfg)


def test_running_in_steps_equals_one_run(page):
    """run(until) twice (and a paused callback run) reach the state of one run, bit for bit."""
    ns, _ = page
    one = _fresh(ns["cfg"]).run()
    two = _fresh(ns["cfg"]).run(until=0.0337).run(until=0.07).run()
    assert one.step == two.step == round(0.1 / 1e-5)
    for name in ("positions", "velocities", "spins", "forces"):
        assert np.array_equal(getattr(one, name), getattr(two, name)), name
    a, b = one.results().timeseries["history"], two.results().timeseries["history"]
    for col in a:
        assert np.array_equal(a[col], b[col]), col


def test_state_is_read_only_and_in_config_order(page):
    ns, _ = page
    sim = ns["sim"]
    for name in ("positions", "velocities", "spins", "forces", "radii", "masses", "materials",
                 "removed"):
        arr = getattr(sim, name)
        assert not arr.flags.writeable, name
        with pytest.raises(ValueError):
            arr[...] = 0
    # config order: the spheres were placed at x = 0.03 k and only fell
    assert np.allclose(sim.positions[:, 0], [0.0, 0.03, 0.06], atol=1e-9)
    assert sim.spins.shape == (3, 3) and ns["stack"].spins.shape == (2,)
    assert not sim.contacts()["i"].flags.writeable


def test_stacked_disks_contact_and_floor_carry_the_weight(page):
    """2D: the lower disk's floor contact carries both weights, the pair is one contact."""
    ns, _ = page
    stack = ns["stack"]
    w = stack.masses * 9.81
    assert stack.wall_forces()["floor"][1] == pytest.approx(-w.sum(), rel=1e-6)
    wc = stack.wall_contacts()
    assert wc["particle"].tolist() == [0]
    assert wc["force"][0, 1] == pytest.approx(w.sum(), rel=1e-6)
    pairs = stack.contacts()
    assert (pairs["i"].tolist(), pairs["j"].tolist()) == ([0], [1])
    assert np.allclose(pairs["normal"], [[0.0, -1.0, 0.0]])  # from j (above) to i


def test_callback_every_chunk_and_pause():
    """Without ``every`` the callback runs after each chunk; False pauses, run continues."""
    ns: dict = {}
    exec(compile(doc_blocks()[0][0], str(DOC), "exec"), ns)  # noqa: S102 - the page's config
    sim = ns["sim"]
    seen = []
    sim.run(callback=lambda s: seen.append(s.step) or False)
    assert len(seen) == 1 and 0 < sim.step == seen[0] < round(sim.end_time / sim.dt)
    sim.run()
    assert sim.time == pytest.approx(sim.end_time)


def test_results_and_finish(page):
    ns, _ = page
    res = ns["stack"].finish()
    energy = res.timeseries["energy"]
    assert res.units["energy"] == "J"
    assert len(energy["t"]) == len(energy["kinetic"]) > 10
    # the energy balance closes (docs/physics.md): gravity's work went into the dashpots
    assert abs(energy["balance"][-1]) < 1e-4 * energy["gravity_work"][-1]
    with pytest.raises(RuntimeError, match="finished"):
        ns["stack"].run()
    assert res.measured["final.particle.1.y"] == pytest.approx(ns["stack"].positions[1, 1])


def test_run_arguments_are_checked(page):
    sim = page[0]["sim"]
    with pytest.raises(ValueError, match="before the current time"):
        sim.run(until=0.0)
    with pytest.raises(ValueError, match="not both"):
        sim.run(until=1.0, steps=3)
    with pytest.raises(ValueError, match="every"):
        sim.run(until=sim.time, every=0.0)
    sim.run(steps=0)  # nothing to do


def test_load_config_from_a_file_with_overrides(tmp_path, page):
    import yaml

    raw = page[0]["cfg"].model_dump(mode="json")
    path = tmp_path / "spheres.yaml"
    path.write_text(yaml.safe_dump(raw))
    cfg = granflow.load_config(path, set=["integration.duration=0.02", "title=short"])
    assert cfg.integration.duration == 0.02 and cfg.title == "short"
    with pytest.raises(granflow.ConfigError, match="materials.glass.friction"):
        granflow.load_config(raw, set=["materials.glass.friction=-1"])
    with pytest.raises(TypeError, match="file name or a mapping"):
        granflow.load_config(3)


@pytest.mark.slow
def test_contact_forces_where_the_parallel_cycle_keeps_them(page):
    """threads > 1: the parallel cycle keeps each pair's force, and contacts() gives it: the
    upper disk of the settled stack pushes the lower one down with its weight."""
    import numba

    if numba.config.NUMBA_NUM_THREADS < 2:
        pytest.skip("needs NUMBA_NUM_THREADS >= 2 (the parallel cycle)")
    raw = page[0]["cfg2"].model_dump(mode="json")
    stack = granflow.Simulation(granflow.load_config(raw, set=["threads=2"])).run()
    pairs = stack.contacts()
    assert pairs["force"].shape == (1, 2)
    assert pairs["force"][0] == pytest.approx([0.0, -stack.masses[1] * 9.81], rel=1e-6, abs=1e-12)
    assert "force" not in page[0]["stack"].contacts()  # one thread: none kept


def test_snapshots_without_a_file():
    """The snapshots diagnostic writes into the in-memory output as into a file: per-particle
    arrays in config order, the step and the walls of each snapshot."""
    R = 0.01
    cfg = granflow.load_config({
        "dimension": 3, "gravity": [0, 0, -9.81],
        "materials": {"glass": {"density": 2500, "friction": 0.3, "kn": 2.0e4, "kt": 2.0e4}},
        "contact": {"normal": {"kind": "hooke"}, "damping": {"kind": "viscous", "beta_n": 0.3},
                    "tangential": {"kind": "linear_history"}},
        "particles": [{"x": 0.03 * k, "y": 0.0, "z": 1.2 * R, "radius": R, "material": "glass"}
                      for k in range(2)],
        "walls": [{"id": "floor", "plane": {"point": [0, 0, 0], "normal": [0, 0, 1]},
                   "material": "glass"}],
        "integration": {"dt": 1.0e-5, "duration": 0.02},
        "diagnostics": [{"kind": "snapshots", "every": 0.01}],
    })
    sim = granflow.Simulation(cfg)
    sim.run()
    snaps = sim.results().snapshots
    assert [s["step"] for s in snaps] == [0, 1000, 2000]
    last = snaps[-1]
    assert last["time"] == pytest.approx(0.02)
    assert last["position"].shape == (2, 3)
    assert last["position"][:, 2] == pytest.approx(sim.positions[:, 2])
    points, cells, row = last["walls"]
    assert len(row) >= 1 and points.shape[1] == 3
