"""The short form ``contact_model:`` as a preset of slots (granflow.config.presets).

Each built-in whole law with its mappable options is translated by ``slots_from_whole_law``
and runs on the slot engine, on an oblique two-ball collision with friction and free spins and
on a ball thrown obliquely at a 2D wall segment of another material: the contact is made and
ends, friction turns the spins, no energy is created. (Until 2026-12-21 each row was also run
on the whole-law engine and agreed to 1e-12 relative: docs/slot-engine.md, "Migration from the
whole-law engine".) What has no exact slot equivalent is refused by name (docs/slot-engine.md,
"The short form as a preset").

Compile cost: each distinct slot combination (normal x damping x fn_crit x rolling x particle
damping, all with contact events) compiles one kernel per engine; the cases below share seven
(four without the slow ones).
"""
from __future__ import annotations

import copy

import numpy as np
import pytest

from granflow.config import validate
from granflow.config.loader import ConfigError
from granflow.config.presets import slots_from_whole_law
from granflow.engine.slot_simulation import SlotSimulation
from granflow.experiment import build_simulation
from tests.conftest import two_balls

EVENTS = [{"kind": "collisions"}]


def ball_on_wall(speed=50.0) -> dict:
    """A disk (R = 0.5 m) thrown at 30 degrees onto a floor segment of another material,
    spin free, 0.5 mm above it."""
    return {
        "materials": {"ball": {"density": 1.0, "friction": 0.3, "kn": 1e8, "ks": 1e8},
                      "steel": {"friction": 0.6, "kn": 3e8, "ks": 2e8}},
        "particles": [{"x": 0.0, "y": 0.5005, "radius": 0.5, "material": "ball",
                       "vx": 0.5 * speed, "vy": -0.866 * speed, "spin": 3.0}],
        "walls": [{"id": "floor", "points": [[-5.0, 0.0], [5.0, 0.0]], "material": "steel"}],
        "contact_model": {"kind": "hooke"},
        "damping": [],
        "integration": {"dt": 1e-6, "duration": 1.5e-3},
        "diagnostics": list(EVENTS),
    }


def oblique_pair() -> dict:
    """Thesis case 3's balls (R = 0.5 m, +-50 m/s, offset 0.4 m), spins free; ball 0 spins
    at 20 rad/s, so that the pair's relative spin (what rolling resistance acts on) is not 0."""
    raw = two_balls(friction=0.3, y1=0.4, spin_fixed=False, diagnostics=list(EVENTS))
    raw["particles"][0]["spin"] = 20.0
    raw["damping"] = []
    return raw


def with_law(raw: dict, law: dict, damping: list, materials: dict) -> dict:
    """``raw`` with the contact law, the damping list and the law's material keys replaced
    (materials: name -> the law's keys; density and friction are kept)."""
    raw = copy.deepcopy(raw)
    raw["contact_model"] = copy.deepcopy(law)
    raw["damping"] = copy.deepcopy(damping)
    for name, m in raw["materials"].items():
        keep = {k: v for k, v in m.items() if k in ("density", "friction")}
        raw["materials"][name] = {**keep, **materials[name]}
    return raw


VISCOUS = {"kind": "viscous", "beta_n": 0.2, "beta_s": 0.3}
HYS = {"ball": {"kn_load": 1e8, "kn_unload": 1.5e8, "ks": 1e8},
       "steel": {"kn_load": 2e8, "kn_unload": 3e8, "ks": 2e8}}
HYS_ITASCA = {"ball": {"hys_knm": 1.5e8, "hys_dampn": 0.6, "ks": 1e8},
              "steel": {"hys_knm": 2.5e8, "hys_dampn": 0.8, "ks": 2e8}}
LUD = {"ball": {"k1": 1e8, "k2": 1.5e8, "kc": 2e6, "ks": 1e8},
       "steel": {"k1": 2e8, "k2": 3e8, "kc": 1e6, "ks": 2e8}}
LUD_KP = {"ball": {"k1": 1e8, "k2": 3e8, "kc": 2e7, "ks": 1e8, "kp": 5e8},
          "steel": {"k1": 2e8, "k2": 4e8, "kc": 1e7, "ks": 2e8, "kp": 6e8}}
HOOKE = {"ball": {"kn": 1e8, "ks": 1e8}, "steel": {"kn": 3e8, "ks": 2e8}}
HERTZ = {"ball": {"shear_modulus": 1e9, "poisson_ratio": 0.3},
         "steel": {"shear_modulus": 2e9, "poisson_ratio": 0.25}}


def case(name, law, damping, materials, marks=()):
    """One row: the whole law, its damping list and the materials' law keys."""
    return pytest.param(name, law, damping, materials, id=name, marks=marks)


def slow_case(*row):
    """A row whose slot combination only the slow rows compile (about 40 s per engine and
    combination on a cold kernel cache); the other rows share three combinations."""
    return case(*row, marks=pytest.mark.slow)


# the comments name the slot combination (normal + damping, fn_crit, rolling) of the rows below
CASES = [
    # hooke + viscous, fn_crit elastic
    case("hooke-viscous", {"kind": "hooke"}, [VISCOUS], HOOKE),
    case("hooke-viscous-notension-geometric", {"kind": "hooke", "friction_rule": "geometric"},
         [{**VISCOUS, "notension": True}], HOOKE),
    # hooke alone: the dashpot options are moot without a dashpot (exact as elastic)
    case("hooke-options-without-dashpot-harmonic",
         {"kind": "hooke", "coulomb_with_dashpot": True, "shear_dashpot_while_sliding": True,
          "friction_rule": "harmonic"}, [], HOOKE),
    # hooke + mass_viscous, fn_crit total (a dashpot that cannot pull)
    case("hooke-mass-viscous-coulomb-with-dashpot",
         {"kind": "hooke", "coulomb_with_dashpot": True},
         [{"kind": "mass_viscous", "gamma_n": 3000.0, "gamma_t": 2000.0, "notension": True}],
         HOOKE),
    # hooke + viscous that pulls, fn_crit total_positive (max(F_n + F_d, 0), as the whole law)
    case("hooke-viscous-pulling-coulomb-with-dashpot", {"kind": "hooke",
                                                        "coulomb_with_dashpot": True},
         [VISCOUS], HOOKE),
    # ... the shear dashpot kept on while sliding (linear_history cap: spring_keep_dashpot)
    case("hooke-viscous-shear-dashpot-while-sliding",
         {"kind": "hooke", "shear_dashpot_while_sliding": True}, [VISCOUS], HOOKE),
    # two contact dashpots, summed in order (the dashpots damping slot)
    slow_case("hooke-two-dashpots", {"kind": "hooke"},
              [VISCOUS, {"kind": "mass_viscous", "gamma_n": 3000.0, "gamma_t": 2000.0,
                         "notension": True}], HOOKE),
    # PFC's Hertz-Mindlin + viscous: hertz_pfc normal and tangential, force scaling on
    case("hertz-viscous", {"kind": "hertz"}, [VISCOUS], HERTZ),
    # ... with the walls' mean properties, PFC's unscaled spring, a dashpot-limited Coulomb
    slow_case("hertz-mean-walls-unscaled-coulomb-with-dashpot",
              {"kind": "hertz", "wall_properties": "mean", "shear_force_scaling": False,
               "coulomb_with_dashpot": True}, [{**VISCOUS, "beta_s": 0.0}], HERTZ),
    # hysteretic + viscous, fn_crit elastic, epsd rolling
    slow_case("hysteretic-tension-rolling", {"kind": "hysteretic", "rolling_friction": 0.05},
              [VISCOUS], HYS),
    # hysteretic + viscous, fn_crit total (law and dashpot without tension), epsd rolling
    slow_case("hysteretic-itasca-notension-coulomb-with-dashpot-rolling",
              {"kind": "hysteretic", "notension": True, "coulomb_with_dashpot": True,
               "rolling_friction": 0.1},
              [{**VISCOUS, "notension": True}], HYS_ITASCA),
    # luding + viscous (the normal slot sets F_n,crit)
    slow_case("luding-f0", {"kind": "luding", "f0": 50.0}, [VISCOUS], LUD),
    slow_case("luding-phi-f-kp", {"kind": "luding", "phi_f": 1e-4},
              [{**VISCOUS, "beta_s": 0.0}], LUD_KP),
]


def records(sim) -> dict[str, np.ndarray]:
    (diag,) = [d for d in sim.diagnostics if d.name == "collisions"]
    return diag.table()


def case_config(law: dict, damping: list, materials: dict, geometry: str) -> dict:
    """One row of CASES on the oblique pair or the ball thrown at a wall (short form)."""
    base = oblique_pair() if geometry == "pair" else ball_on_wall()
    if geometry == "pair":
        materials = {"ball": materials["ball"]}
    return with_law(base, law, damping, materials)


@pytest.mark.parametrize("geometry", ["pair", "wall"])
@pytest.mark.parametrize("case, law, damping, materials", CASES)
def test_translated_law_on_the_slot_engine(case, law, damping, materials, geometry):
    """The short form on the slot engine alone: the contact is made and ends, friction turns
    the spins, and no energy is created (no gravity, a fixed wall: the kinetic energy grows by
    no more than the leapfrog's 1e-4 relative, as in tests/models/test_conservation.py)."""
    raw = case_config(law, damping, materials, geometry)
    sim = build_simulation(validate(raw))
    assert isinstance(sim, SlotSimulation)
    ke0 = sim.kinetic_energy()
    sim.run()
    assert len(records(sim)["i"]) >= 1
    spin0 = np.array([p.get("spin", 0.0) for p in raw["particles"]])
    assert np.abs(sim.state.P.omg[:, 0] - spin0).max() > 1.0
    assert sim.kinetic_energy() <= ke0 * (1 + 1e-4)


# -- what has no exact slot equivalent ------------------------------------------------------

def hooke_pair(**law) -> dict:
    raw = oblique_pair()
    raw["contact_model"] = {"kind": "hooke", **law}
    return raw


@pytest.mark.parametrize("raw, words", [
    ({**hooke_pair(), "contact_model": {"kind": "linear_cohesion"}},
     ["'linear_cohesion'", "not a built-in whole law", "third-party"]),
    ({**hooke_pair(), "contact_model": {"kind": "luding", "coulomb_with_dashpot": True},
      "damping": [{**VISCOUS, "notension": True}],
      "materials": {"ball": {"density": 1.0, **LUD["ball"]}}},
     ["contact_model.coulomb_with_dashpot", "luding normal slot sets"]),
    ({**hooke_pair(), "dimension": 3}, ["dimension", "2D only"]),
    ({**hooke_pair(), "contact": {"normal": {"kind": "hooke"}}}, ["already gives its law"]),
])
def test_what_has_no_slot_equivalent_is_refused_by_name(raw, words):
    with pytest.raises(ValueError) as err:
        slots_from_whole_law(raw)
    for w in words:
        assert w in str(err.value), (w, str(err.value))


@pytest.fixture
def lopsided_installed():
    """The registry with a third-party whole law (tests/testing_plugin/broken.py) installed."""
    from granflow.plugin_api.registry import Registry, get_registry, set_registry
    from tests.testing_plugin.broken import Lopsided

    good = get_registry()
    reg = Registry(plugins={k: dict(v) for k, v in good.plugins.items()},
                   origin=dict(good.origin), problems=list(good.problems))
    reg.plugins["contact_model"]["lopsided"] = Lopsided
    reg.origin[Lopsided] = "lopsided-law==0.1"
    set_registry(reg)
    yield reg
    set_registry(None)


def test_a_third_party_whole_law_is_refused_with_how_to_port(lopsided_installed):
    """No engine runs a whole law: validate refuses an installed third-party one (it does not
    fall back), and the message says how to port it to slots."""
    raw = {**hooke_pair(), "contact_model": {"kind": "lopsided"}}
    raw["materials"] = {"ball": {"density": 1.0, "friction": 0.3, "kn": 1e8, "ks": 1e8}}
    with pytest.raises(ConfigError) as err:
        validate(raw)
    for w in ("contact_model.kind: 'lopsided'", "not a built-in whole law", "cannot run",
              "SubModel", "slot = 'normal'", "abi_version", "--slot normal", "contact:"):
        assert w in str(err.value), (w, str(err.value))
    assert validate(raw, preset=False).contact_model.kind == "lopsided"  # the schema knows it


def luding_dashpot_limit() -> dict:
    """Luding with the Coulomb limit of the force above the adhesive limit plus the normal
    dashpot (the whole law's coulomb_with_dashpot), on the oblique pair."""
    raw = {**hooke_pair(), "contact_model": {"kind": "luding", "coulomb_with_dashpot": True},
           "damping": [{**VISCOUS, "notension": True}]}
    raw["materials"] = {"ball": {"density": 1.0, "friction": 0.3, **LUD["ball"]}}
    return raw


def test_luding_with_the_dashpot_in_its_coulomb_limit_is_refused_saying_what_to_write():
    """The luding normal slot sets the Coulomb limit's normal force itself (the force above
    the adhesive limit); the engine adds the dashpot only to a limit it computes, and no
    damping slot adds it: no exact slot form, so validate refuses it (no fallback)."""
    with pytest.raises(ConfigError) as err:
        validate(luding_dashpot_limit())
    for w in ("contact_model.coulomb_with_dashpot: True", "no slot equivalent",
              "drop coulomb_with_dashpot", "contact: {normal: {kind: luding}"):
        assert w in str(err.value), (w, str(err.value))
    # what the message offers instead is valid and translates
    for change in ({"coulomb_with_dashpot": False}, {}):
        raw = luding_dashpot_limit()
        raw["contact_model"].update(change)
        if not change:
            raw["damping"] = []
        assert validate(raw).contact.normal.kind == "luding"


def test_two_dashpots_and_the_sliding_dashpot_translate():
    raw = hooke_pair(shear_dashpot_while_sliding=True)
    raw["damping"] = [VISCOUS, {"kind": "mass_viscous", "gamma_n": 10.0, "notension": True}]
    out = slots_from_whole_law(raw)
    assert out["contact"]["tangential"] == {"kind": "linear_history",
                                            "cap": "spring_keep_dashpot"}
    assert out["contact"]["damping"] == {"kind": "dashpots", "terms": [
        {"kind": "viscous", "normal": 0.2, "tangential": 0.3, "notension": False},
        {"kind": "mass_viscous", "normal": 10.0, "tangential": 0.0, "notension": True}]}
    validate(out)  # a valid slot config


def test_a_bad_option_is_an_error_naming_it():
    with pytest.raises(ValueError, match="notension"):
        slots_from_whole_law(hooke_pair(notension=True))  # hysteretic's option, not hooke's


def test_the_translation_leaves_its_input_alone_and_keeps_particle_damping():
    raw = hooke_pair(rolling_friction=0.02, friction_rule="harmonic")
    raw["damping"] = [{"kind": "local", "alpha": 0.1}, {**VISCOUS, "notension": True}]
    before = copy.deepcopy(raw)
    out = slots_from_whole_law(raw)
    assert raw == before
    assert "contact_model" not in out and out["damping"] == [{"kind": "local", "alpha": 0.1}]
    assert out["materials"]["ball"] == {"density": 1.0, "friction": 0.3, "kn": 1e8, "kt": 1e8}
    assert out["contact"] == {
        "normal": {"kind": "hooke"},
        "damping": {"kind": "viscous", "beta_n": 0.2, "beta_t": 0.3, "notension": True},
        "tangential": {"kind": "linear_history", "cap": "spring"},
        "rolling": {"kind": "epsd", "mu_r": 0.02},
        "fn_crit": "elastic", "lever_arm": "radius", "friction_rule": "harmonic"}
    validate(out)  # a valid slot config
