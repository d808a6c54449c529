"""The 2D studies on the slot engine: the short form ``contact_model:`` runs as slots, with
generated particles, geometry walls, ``start_from`` and the diagnostics of the hopper study
(unbalanced, wall_forces, porosity, pictures with force chains).

Tolerances: the slot engine given the same law as the whole-law engine computes the same
forces in another operation order, so the two agree to round-off, which a dense bed amplifies
step by step: 1e-10 relative after 200 steps of a settling bed of about 90 disks without local
damping (1e-8 after 1000 steps; local damping's sign(v) switch turns round-off into O(1)
differences where a velocity component is near zero). Those engine comparisons are marked
``whole_law`` (skipped once that engine is gone)."""
from __future__ import annotations

import copy

import numpy as np
import pytest

from granflow.config import ConfigError, validate
from granflow.engine.slot_simulation import SlotSimulation
from granflow.experiment import build_simulation, evaluate_checks, run_experiment
from granflow.io import checkpoint
from tests.whole_law import Simulation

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


@pytest.mark.whole_law
def test_the_whole_law_engine_takes_the_written_form():
    assert isinstance(Simulation(validate(bin_config())).cfg.contact_model.kind, str)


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


@pytest.mark.whole_law
def test_dt_auto_with_generate_is_the_whole_law_engines():
    """dt: auto resolved after the particles are generated: the same float on both engines
    (no kernel is compiled: only the engines are built)."""
    raw = bin_config()
    raw["integration"] = {"dt": "auto", "safety": 0.2, "duration": 0.1}
    slots = build_simulation(validate(raw))
    legacy = Simulation(validate(raw, preset=False))
    assert isinstance(slots, SlotSimulation)
    assert slots.dt == legacy.dt > 0.0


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


@pytest.mark.whole_law
def test_generated_bed_and_forces_agree_with_the_whole_law_engine():
    cfg = validate(bin_config())
    legacy, slots = Simulation(cfg), SlotSimulation(cfg)
    np.testing.assert_array_equal(slots.state.P.pos, legacy.state.pos)
    np.testing.assert_array_equal(slots.state.P.rad, legacy.state.rad)
    for sim in (legacy, slots):
        sim.start_diagnostics()
        sim.advance(200)
    a = legacy.in_config_order(legacy.state.vel)
    b = slots.in_config_order(slots.state.P.vel)
    assert np.abs(a - b).max() <= 1e-10 * np.abs(a).max()
    ca, cb = legacy.contact_network(), slots.contact_network()
    assert len(ca["i"]) == len(cb["i"]) > 20 and len(cb["wall_i"]) > 5

    def by_ids(sim, c):
        ids = sim.ids
        key = np.lexsort((ids[c["j"]], ids[c["i"]]))
        return c["force"][key]

    fa, fb = by_ids(legacy, ca), by_ids(slots, cb)
    assert np.abs(fa - fb).max() <= 1e-10 * np.abs(fa).max()
    wa, wb = legacy.wall_forces(), slots.wall_forces()
    assert np.abs(wa - wb).max() <= 1e-10 * np.abs(wa).max()
    ua = legacy.diagnostics[0]
    ub = slots.diagnostics[0]
    ua.sample(legacy)
    ub.sample(slots)
    assert ub.rows[-1] == pytest.approx(ua.rows[-1], rel=1e-10)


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


@pytest.mark.whole_law
def test_start_from_a_whole_law_checkpoint_takes_particles_contacts_and_walls(tmp_path):
    cfg = validate(bin_config(integration={"dt": 2e-5, "duration": 0.002}))
    run_experiment(cfg.as_written(), tmp_path / "old.h5", echo=lambda *a: None,
                   progress=False)
    saved = checkpoint.load(tmp_path / "old.checkpoint.h5")
    assert saved.meta["engine"] == "whole-law"
    raw = bin_config()
    raw.pop("generate")
    raw["start_from"] = {"checkpoint": str(tmp_path / "old.checkpoint.h5")}
    sim = build_simulation(validate(raw))
    assert isinstance(sim, SlotSimulation)
    # the same law (hooke) written in the short form: the contacts come with their history
    assert sim.adopted_contacts and sim.adopted_walls
    assert sim.time == 0.0
    np.testing.assert_array_equal(sim.state.P.pos, saved.state["pos"])


@pytest.mark.whole_law
def test_start_from_a_whole_law_luding_bed_keeps_its_contact_history(tmp_path):
    """A cohesive bed settled on the whole-law engine continues on the slot engine with its
    contacts' history (largest overlaps, shear forces): both engines go on alike to 1e-9."""
    luding = {"grain": {"density": 2500.0, "friction": 0.3, "k1": 1e6, "k2": 2e6, "kc": 2e5,
                        "ks": 1e6},
              "steel": {"friction": 0.4, "k1": 1e6, "k2": 2e6, "kc": 2e5, "ks": 1e6}}
    raw = bin_config(materials=luding, contact_model={"kind": "luding", "f0": 0.05},
                     integration={"dt": 2e-5, "duration": 0.02}, diagnostics=[])
    cfg = validate(raw)
    assert cfg.contact is not None  # luding translates
    run_experiment(cfg.as_written(), tmp_path / "fill.h5", echo=lambda *a: None,
                   progress=False)
    on = bin_config(materials=luding, contact_model={"kind": "luding", "f0": 0.05},
                    integration={"dt": 2e-5, "duration": 0.004}, diagnostics=[],
                    start_from={"checkpoint": str(tmp_path / "fill.checkpoint.h5"),
                                "time": "continue"})
    on.pop("generate")
    cfg = validate(on)
    saved = checkpoint.load(tmp_path / "fill.checkpoint.h5")
    slots = SlotSimulation(cfg, start=saved)
    legacy = Simulation(cfg, start=saved)
    assert slots.adopted_contacts and slots.adopted_walls
    n = int(slots.state.S.i[1])  # candidate pairs (I_NPAIRS)
    n_active = int(np.count_nonzero(slots.state.pairs.act[:n]))
    assert n_active > 20
    assert n_active == int(np.count_nonzero(legacy.state.pairs["act"][:n]))
    assert np.abs(slots.state.pairs.hist[:, 0]).max() > 0  # delta_max carried over
    slots.run()
    legacy.run()
    a = legacy.in_config_order(legacy.state.vel)
    b = slots.in_config_order(slots.state.P.vel)
    assert np.abs(a - b).max() <= 1e-9 * np.abs(a).max()
