"""The sink (particles leaving the domain are frozen out of the computation), config
``extends:`` and the particle-source rules of the config."""
from __future__ import annotations

import numpy as np
import pytest

from granflow.config.loader import ConfigError, load_config, read_yaml
from granflow.engine.constants import FIX_REMOVED, I_NPAIRS, I_NWPAIRS
from granflow.experiment import build_simulation
from tests.conftest import build


def _rain(sink_y):
    """A column of disks falling through a gap in a floor onto nothing."""
    mat = {"density": 723.25, "friction": 0.3, "kn": 1e6, "ks": 1e6}
    particles = [{"x": 0.0015 * (k % 3), "y": 0.05 + 0.012 * k, "radius": 0.005,
                  "material": "powder"} for k in range(30)]
    return {
        "gravity": [0.0, -9.81],
        "domain": {"sink_y": sink_y},
        "materials": {"powder": mat, "wall": {**mat, "density": None}},
        "particles": particles,
        "walls": [{"id": "shelf", "points": [[0.05, 0.0], [0.2, 0.0]], "material": "wall"}],
        "contact_model": {"kind": "hooke"},
        "damping": [{"kind": "viscous", "beta_n": 0.3}],
        "integration": {"dt": 1e-5, "duration": 0.5},
        "diagnostics": [{"kind": "flow", "line_y": 0.0, "every": 1e-3}],
    }


def test_particles_below_the_sink_are_frozen_and_still_counted():
    sim = build_simulation(build(_rain(-0.1)))
    sim.run()
    st = sim.state
    removed = (st.fix & FIX_REMOVED) != 0
    assert removed.all()  # all 30 fell through and past the sink
    assert np.all(st.vel == 0.0) and np.all(st.omg == 0.0)
    assert np.all(st.pos[:, 1] < -0.1) and np.all(st.pos[:, 1] > -0.1 - 0.02)  # where they fell
    n = int(st.sim_i[I_NPAIRS])
    assert not st.pairs.act[:n].any() and n == 0  # out of the neighbour search
    assert int(st.sim_i[I_NWPAIRS]) == 0
    assert sim.diagnostics[0].measured()["flow.total"] == 30  # counted when they crossed y = 0


def test_particles_in_contact_when_they_reach_the_sink_leave_cleanly():
    """Two touching disks crossing the sink: their contact ends with them (the neighbour
    list must not lose an active contact; this once stopped a run with 'contacts vanished')."""
    raw = _rain(-0.1)
    raw["particles"] = [
        # the first is 5 um above the sink (below it after one step of 10 um), overlapping the
        # second by 10 um: the contact is on when the first leaves
        {"x": 0.0, "y": -0.099995, "radius": 0.005, "material": "powder", "vy": -1.0},
        {"x": 0.00994, "y": -0.099, "radius": 0.005, "material": "powder", "vy": -1.0}]
    raw["diagnostics"] = []
    raw["integration"] = {"dt": 1e-5, "steps": 300}
    sim = build_simulation(build(raw))
    sim.advance(1)
    assert sim.state.pairs.act[0] == 1  # in contact as the first one goes
    assert sim.state.fix[0] & FIX_REMOVED
    sim.advance(299)
    assert ((sim.state.fix & FIX_REMOVED) != 0).all()
    assert int(sim.state.sim_i[I_NPAIRS]) == 0


def test_without_a_sink_the_same_particles_fall_on():
    cfg = _rain(None)
    sim = build_simulation(build(cfg))
    sim.run()
    assert not ((sim.state.fix & FIX_REMOVED) != 0).any()
    assert sim.state.pos[:, 1].max() < -0.5


def test_extends_merges_mappings_and_replaces_lists(tmp_path):
    (tmp_path / "base.yaml").write_text(
        "gravity: [0.0, -9.81]\nmaterials:\n  ball: {density: 1000.0, friction: 0.3, kn: 1.0e6, "
        "ks: 1.0e6}\nparticles:\n  - {x: 0.0, y: 0.0, radius: 0.01, material: ball}\n"
        "contact_model: {kind: hooke}\nintegration: {dt: 1.0e-5, steps: 10}\n"
        "damping: [{kind: viscous, beta_n: 0.1}]\n")
    (tmp_path / "variant.yaml").write_text(
        "extends: base.yaml\nmaterials:\n  ball: {friction: 0.5}\n"
        "damping: [{kind: local, alpha: 0.2}]\n")
    cfg = load_config(tmp_path / "variant.yaml")
    assert cfg.materials["ball"].friction == 0.5 and cfg.materials["ball"].density == 1000.0
    assert [d.kind for d in cfg.damping] == ["local"]
    (tmp_path / "a.yaml").write_text("extends: b.yaml\n")
    (tmp_path / "b.yaml").write_text("extends: a.yaml\n")
    with pytest.raises(ConfigError, match="extends itself"):
        read_yaml(tmp_path / "a.yaml")
    (tmp_path / "c.yaml").write_text("extends: missing.yaml\n")
    with pytest.raises(ConfigError, match="no such config file"):
        read_yaml(tmp_path / "c.yaml")


def test_exactly_one_particle_source():
    raw = _rain(None)
    raw["generate"] = {"region": [[0, 0], [1, 0], [1, 1]], "radius": {"kind": "uniform",
                       "lo": 0.01, "hi": 0.02}, "porosity": 0.5, "material": "powder"}
    with pytest.raises(ConfigError, match="exactly one of particles"):
        build(raw)
    raw.pop("particles")
    raw.pop("generate")
    with pytest.raises(ConfigError, match=r"got: none"):
        build(raw)


def test_unknown_wall_group_and_region_are_named():
    raw = _rain(None)
    raw["wall_drivers"] = [{"kind": "sinusoidal", "walls": ["insert"], "frequency": 50.0,
                            "v_peak": 0.01}]
    raw["events"] = [{"at": 0.1, "remove": ["bottom"]}]
    with pytest.raises(ConfigError) as exc:
        build(raw)
    text = str(exc.value)
    assert "wall_drivers.0.walls: unknown wall or group 'insert'" in text
    assert "events.0.remove: unknown wall or group 'bottom'" in text
    assert "walls: shelf" in text
    raw = read_yaml(__import__("tests.conftest", fromlist=["CONFIGS"]).CONFIGS
                    / "hopper" / "fill.yaml")
    raw["generate"]["exclude"] = ["insert", "cone"]
    with pytest.raises(ConfigError, match="generate.exclude.1: unknown region 'cone'"):
        build(raw)
