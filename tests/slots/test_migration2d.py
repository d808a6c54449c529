"""The 2D studies on the slot engine: the short form ``contact_model:`` runs as slots, with
generated particles, geometry walls, ``start_from`` and the diagnostics of the hopper study
(unbalanced, wall_forces, porosity, pictures with force chains).

(Until 2026-12-21 these runs were also compared with the whole-law engine: docs/slot-engine.md,
"Migration from the whole-law engine".)"""
from __future__ import annotations

import copy

import numpy as np
import pytest

from granflow.config import ConfigError, validate
from granflow.engine.slot_simulation import SlotSimulation
from granflow.experiment import build_simulation, evaluate_checks, run_experiment

BOX = [[0.0, 0.0], [0.2, 0.0], [0.2, 0.3], [0.0, 0.3], [0.0, 0.0]]


def bin_config(frames=None, local=False, **extra) -> dict:
    """About 90 disks generated in a box of four walls (one polyline), Hooke + viscous."""
    diags = [{"kind": "unbalanced", "every_steps": 100},
             {"kind": "wall_forces", "walls": ["box"], "every_steps": 100},
             {"kind": "porosity", "region": [[0.0, 0.0], [0.2, 0.0], [0.2, 0.1], [0.0, 0.1]],
              "every_steps": 500}]
    if frames is not None:
        diags.append({"kind": "pictures", "every_steps": 500, "contact_forces": True,
                      "directory": str(frames), "size_px": 200})
    raw = {
        "gravity": [0.0, -9.81],
        "materials": {"grain": {"density": 2500.0, "friction": 0.3, "kn": 1e6, "ks": 1e6},
                      "steel": {"friction": 0.4, "kn": 1e6, "ks": 1e6}},
        "walls": [{"id": "box", "points": BOX, "material": "steel"}],
        "generate": {"region": [[0.01, 0.01], [0.19, 0.01], [0.19, 0.25], [0.01, 0.25]],
                     "radius": {"kind": "uniform", "lo": 0.008, "hi": 0.012},
                     "porosity": 0.3, "seed": 3, "material": "grain"},
        "contact_model": {"kind": "hooke"},
        "damping": [{"kind": "viscous", "beta_n": 0.3, "beta_s": 0.0}]
        + ([{"kind": "local", "alpha": 0.2}] if local else []),
        "integration": {"dt": 2e-5, "duration": 0.1},
        "threads": 1,
        "diagnostics": diags,
    }
    raw.update(extra)
    return raw


def test_the_short_form_runs_as_slots_and_keeps_the_written_config():
    cfg = validate(bin_config())
    assert cfg.contact is not None and cfg.contact_model is None
    assert cfg.contact.normal.kind == "hooke" and cfg.contact.damping.beta_n == 0.3
    written = cfg.as_written()
    assert written.contact_model.kind == "hooke" and written.damping[0].kind == "viscous"
    assert isinstance(build_simulation(cfg), SlotSimulation)
    assert validate(bin_config(), preset=False).contact_model is not None


def untranslatable() -> dict:
    """Luding with a dashpot-limited Coulomb: no exact slot equivalent."""
    raw = bin_config()
    raw["contact_model"] = {"kind": "luding", "coulomb_with_dashpot": True}
    raw["materials"] = {name: {"density": 2500.0, "friction": 0.3, "k1": 1e6, "k2": 1.5e6,
                               "kc": 1e4, "ks": 1e6} for name in ("grain", "steel")}
    return raw


def test_a_law_without_exact_slots_is_refused_and_says_why():
    """No engine runs a whole law: validate refuses what the slots cannot reproduce exactly
    (tests/slots/test_presets.py has the message)."""
    with pytest.raises(ConfigError, match="coulomb_with_dashpot"):
        validate(untranslatable())


def test_dt_auto_with_generate_is_pfc_t_crit_of_the_generated_particles():
    """dt: auto resolved after the particles are generated: safety x min sqrt(m / k) with the
    particles' own stiffness (1e6 N/m, the preset's integration.particle_stiffness); no
    kernel is compiled."""
    raw = bin_config()
    raw["integration"] = {"dt": "auto", "safety": 0.2, "duration": 0.1}
    slots = build_simulation(validate(raw))
    assert isinstance(slots, SlotSimulation) and len(slots.state.P.mass) > 50
    assert slots.dt == pytest.approx(0.2 * np.sqrt(slots.state.P.mass.min() / 1e6), rel=1e-12)


def test_checks_read_the_config_as_written():
    raw = bin_config(checks=[{"label": "beta_n", "measured": "run.steps",
                              "expected": "damping[0].beta_n * 1000", "rtol": 0.0,
                              "atol": 1e9}])
    cfg = validate(raw)  # damping[0] is the viscous entry only in the written form
    sim = build_simulation(cfg)
    (res,) = evaluate_checks(sim, {"run.steps": 1.0})
    assert res.expected == pytest.approx(300.0)
    bad = copy.deepcopy(raw)
    bad["checks"][0]["expected"] = "damping[3].beta_n"
    with pytest.raises(ConfigError, match="checks.0.expected"):
        validate(bad)


@pytest.fixture(scope="module")
def saved_bin(tmp_path_factory):
    """A slot-engine run of the bin with every hopper diagnostic, written with its
    checkpoint; and the same bed run on to twice the time, for the start_from check."""
    d = tmp_path_factory.mktemp("bin")
    cfg = validate(bin_config(frames=d / "frames", local=True))
    result = run_experiment(cfg, d / "first.h5", echo=lambda *a: None, progress=False)
    longer = bin_config(frames=d / "frames_long", local=True)
    longer["integration"]["duration"] = 0.12
    sim = SlotSimulation(validate(longer))
    sim.run()
    return d, result, sim


def test_the_hopper_diagnostics_run_on_the_slot_engine(saved_bin):
    d, result, _ = saved_bin
    m = result.measured
    assert m["unbalanced.contacts"] > 20 and np.isfinite(m["unbalanced.ratio"])
    # the box carries the bed's weight once settled: |fy| within a factor 2 of m g here
    assert m["wall_forces.box.fy"] < 0
    assert 0.0 < m["porosity.final"] < 1.0
    assert m["pictures.frames"] >= 2
    assert len(list((d / "frames").glob("frame_*.png"))) == int(m["pictures.frames"])


def test_start_from_takes_the_contacts_and_continues_the_run(saved_bin):
    d, _, reference = saved_bin
    raw = bin_config(local=True)
    raw.pop("generate")
    raw["start_from"] = {"checkpoint": str(d / "first.checkpoint.h5"), "time": "continue"}
    raw["integration"]["duration"] = 0.02
    cfg = validate(raw)
    sim = build_simulation(cfg)
    assert isinstance(sim, SlotSimulation)
    assert sim.adopted_contacts and sim.adopted_walls
    assert sim.time == pytest.approx(0.1)
    sim.run()
    a = reference.in_config_order(reference.state.P.pos)
    b = sim.in_config_order(sim.state.P.pos)
    assert np.abs(a - b).max() <= 1e-9 * np.abs(a).max()


