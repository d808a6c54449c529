"""Nonsense is refused before any work: every class of bad input listed as a table (not drawn
at random), each error naming the key path, the bad value and what is allowed.

Classes: numbers that are not finite numbers (booleans, text, inf, nan, 1e999) in every
numeric field of every config model and plugin parameter model; keys given twice in YAML;
negative or non-numeric ``--set`` list indices; particles placed outside the periodic domain,
below the sink, behind or on a wall (2D whole-law engine, 2D and 3D slot engine); misspelled
or unloadable plugin kinds and keys; check expressions and measured names that could only fail
after the run; sweep outputs nothing measures.
"""
from __future__ import annotations

import copy
import math
import subprocess
import sys
import textwrap

import numpy as np
import pytest

from granflow.config import ConfigError, load_config, validate
from granflow.config.schema import config_model
from granflow.numbers import loose_number_fields
from granflow.plugin_api.registry import Problem, Registry, get_registry, set_registry
from tests.conftest import CONFIGS, two_balls

# ---------------------------------------------------------------------------------------------
# bases: the 2D whole-law engine, and the slot engine in 3D and 2D


def base2d():
    raw = two_balls()
    raw["gravity"] = [0.0, 0.0]
    raw["walls"] = [{"id": "floor", "points": [[-5.0, -2.0], [5.0, -2.0]], "material": "ball"}]
    return raw


def base3d():
    mat = {"density": 2500.0, "friction": 0.3, "kn": 1e5, "kt": 1e5}
    return {
        "dimension": 3, "gravity": [0.0, 0.0, -9.81],
        "domain": {"periodic_x": [-0.1, 0.1], "periodic_y": [-0.1, 0.1], "sink_z": -0.05},
        "materials": {"g": mat},
        "contact": {"normal": {"kind": "hooke"}, "tangential": {"kind": "linear_history"}},
        "particles": [{"x": 0.0, "y": 0.0, "z": 0.02, "radius": 0.01, "material": "g"},
                      {"x": 0.03, "y": 0.0, "z": 0.02, "radius": 0.01, "material": "g"}],
        "walls": [{"id": "floor", "plane": {"point": [0, 0, 0], "normal": [0, 0, 1]},
                   "material": "g"}],
        "integration": {"dt": 1e-6, "steps": 10},
    }


def base2d_slots():
    mat = {"density": 2500.0, "friction": 0.3, "kn": 1e5, "kt": 1e5}
    return {
        "dimension": 2, "gravity": [0.0, -9.81],
        "domain": {"periodic_x": [-0.1, 0.1], "sink_y": -0.05},
        "materials": {"g": mat},
        "contact": {"normal": {"kind": "hooke"}, "tangential": {"kind": "linear_history"}},
        "particles": [{"x": 0.0, "y": 0.02, "radius": 0.01, "material": "g"}],
        "walls": [{"id": "floor", "points": [[-0.1, 0.0], [0.1, 0.0]], "material": "g"}],
        "integration": {"dt": 1e-6, "steps": 10},
    }


def with_(raw, path, value):
    raw = copy.deepcopy(raw)
    node = raw
    parts = path.split(".")
    for p in parts[:-1]:
        node = node[int(p)] if isinstance(node, list) else node[p]
    if isinstance(node, list):
        node[int(parts[-1])] = value
    else:
        node[parts[-1]] = value
    return raw


def problems_of(raw) -> str:
    with pytest.raises(ConfigError) as info:
        validate(copy.deepcopy(raw))
    return "\n".join(info.value.problems)


def test_the_bases_are_valid():
    for raw in (base2d(), base3d(), base2d_slots()):
        validate(copy.deepcopy(raw))


# ---------------------------------------------------------------------------------------------
# numbers: one policy for every numeric field

# (value, text every error about it shows): booleans, text (numeric text too), non-finite
NOT_A_NUMBER = [
    (True, "got the boolean True"), (False, "got the boolean False"),
    ("1e-3", "got the text '1e-3'"), ("1", "got the text '1'"), ("abc", "got the text 'abc'"),
    ("", "got the text ''"), ("inf", "got the text 'inf'"), ("nan", "got the text 'nan'"),
    (math.inf, "finite"), (-math.inf, "finite"), (math.nan, "finite"),
    (np.float64("inf"), "finite"), (1e308 * 10, "finite"),
]

# numeric fields of every section, in both engines (path in the base, the base)
NUMERIC_FIELDS = [
    ("materials.ball.kn", base2d), ("materials.ball.ks", base2d),
    ("materials.ball.density", base2d), ("materials.ball.friction", base2d),
    ("particles.0.x", base2d), ("particles.0.y", base2d), ("particles.0.vx", base2d),
    ("particles.0.radius", base2d), ("particles.0.spin", base2d),
    ("gravity.1", base2d), ("integration.dt", base2d), ("integration.duration", base2d),
    ("damping.0.beta_n", base2d), ("walls.0.points.0.1", base2d),
    ("materials.g.kt", base3d), ("particles.1.z", base3d), ("particles.1.vz", base3d),
    ("domain.sink_z", base3d), ("domain.periodic_x.1", base3d),
    ("walls.0.plane.normal.2", base3d), ("gravity.2", base3d), ("integration.steps", base3d),
    ("contact.tangential.x_gamma_t", base3d),
]


@pytest.mark.parametrize("path, base", NUMERIC_FIELDS, ids=[p for p, _ in NUMERIC_FIELDS])
@pytest.mark.parametrize("value, shown", NOT_A_NUMBER, ids=[repr(v) for v, _ in NOT_A_NUMBER])
def test_every_numeric_field_refuses_what_is_not_a_finite_number(path, base, value, shown):
    raw = base()
    if path == "contact.tangential.x_gamma_t":
        raw["contact"]["tangential"]["x_gamma_t"] = 0.5
    msg = problems_of(with_(raw, path, value))
    line = next((ln for ln in msg.splitlines() if ln.startswith(path + ":")), None)
    assert line is not None, msg
    assert shown in line, line
    assert "allowed" in line or "expected a" in line, line  # what would have been accepted


def test_no_config_or_plugin_model_has_a_plain_float_or_int_field():
    """The number policy covers every model, not only the fields listed above: every numeric
    field of the run config (with every installed plugin's parameters) and of every plugin's
    MaterialParams is a FiniteFloat or Integer."""
    from granflow.sweep.spec import Linspace, Range, SweepSpec

    reg = get_registry()
    loose = loose_number_fields(config_model())
    for table in reg.plugins.values():
        for cls in table.values():
            for attr in ("Params", "MaterialParams"):
                model = getattr(cls, attr, None)
                if model is not None:
                    loose += loose_number_fields(model)
    for model in (SweepSpec, Range, Linspace):
        loose += loose_number_fields(model)
    assert loose == []


def test_third_party_parameters_typed_float_still_refuse_inf_and_are_flagged():
    """A plugin written with a plain float: PluginParams refuses inf/nan all the same, and the
    conformance suite's note (via loose_number_fields) tells its author to use FiniteFloat."""
    from typing import Literal

    from pydantic import ValidationError

    from granflow.plugin_api import FiniteFloat, PluginParams

    class Loose(PluginParams):
        kind: Literal["loose"] = "loose"
        x: float = 1.0
        y: FiniteFloat = 1.0

    for bad in (math.inf, math.nan):
        with pytest.raises(ValidationError):
            Loose(x=bad)
    assert loose_number_fields(Loose) == ["Loose.x (float)"]
    with pytest.raises(ValidationError):
        Loose(y=True)


@pytest.mark.parametrize("path, value, stored", [
    ("particles.0.radius", 1, 1.0),  # YAML's 1: an int, valid for a float field
    ("materials.ball.kn", np.float64(2e8), 2e8),
    ("materials.ball.kn", np.int64(100000000), 1e8),
    ("integration.dt", 1, 1.0),
])
def test_ints_and_numpy_numbers_stay_valid(path, value, stored):
    cfg = validate(with_(base2d(), path, value))
    got = cfg.model_dump()
    for p in path.split("."):
        got = got[int(p)] if isinstance(got, list) else got[p]
    assert got == stored and not isinstance(got, bool)


def test_integer_fields_take_integral_floats_but_not_fractions_or_booleans():
    cfg = validate(with_(base3d(), "integration.steps", 1.0e5))
    assert cfg.integration.steps == 100000
    for bad, shown in [(10.5, "10.5"), (True, "boolean")]:
        msg = problems_of(with_(base3d(), "integration.steps", bad))
        assert "integration.steps" in msg and shown in msg, msg


def test_yaml_spellings_of_non_numbers_are_refused(tmp_path):
    """The same through the YAML reader: .inf, 1e999, .nan, true, quoted numbers."""
    text = (CONFIGS / "thesis" / "case2_head_on_tension.yaml").read_text()
    cases = {
        "x: -1.0,": ("x: .inf,", "particles.0.x"),
        "vx: 50.0,": ("vx: 1e999,", "particles.0.vx"),
        "kn: 1.0e8,": ("kn: .nan,", "materials.ball.kn"),
        "radius: 0.5, material: ball, vx: 50.0": ("radius: true, material: ball, vx: 50.0",
                                                  "particles.0.radius"),
        "density: 1.0,": ('density: "1e-3",', "materials.ball.density"),
    }
    for old, (new, path) in cases.items():
        p = tmp_path / "bad.yaml"
        assert old in text
        p.write_text(text.replace(old, new, 1))
        with pytest.raises(ConfigError) as info:
            load_config(p)
        assert any(line.startswith(path + ":") for line in info.value.problems), info.value


# ---------------------------------------------------------------------------------------------
# YAML: a key given twice


@pytest.mark.parametrize("yaml_text, key, line", [
    ("title: a\ntitle: b\n", "title", 2),
    ("materials:\n  ball: {density: 1.0, kn: 1.0e8, kn: 5.0}\n", "kn", 2),
    ("integration:\n  dt: 1.0e-6\n  duration: 1\n  dt: 2.0e-6\n", "dt", 4),
    ("particles:\n  - {x: 0, x: 1}\n", "x", 2),
])
def test_duplicate_yaml_keys_are_errors_with_line_numbers(tmp_path, yaml_text, key, line):
    p = tmp_path / "dup.yaml"
    p.write_text(yaml_text)
    with pytest.raises(ConfigError) as info:
        load_config(p)
    text = str(info.value)
    assert str(p) in text.splitlines()[0]  # the header names the file
    assert f"duplicate key '{key}'" in text and f"line {line}," in text and "first given" in text


def test_merge_keys_may_be_overridden_and_extends_may_repeat_a_key(tmp_path):
    """Not duplicates: a key brought in by a YAML merge (<<) and then set, and a variant
    (extends:) setting a key its base file sets."""
    from granflow.config.loader import parse_yaml, read_yaml

    assert parse_yaml("a: &m {p: 1, q: 2}\nb:\n  <<: *m\n  p: 3\n")["b"] == {"p": 3, "q": 2}
    (tmp_path / "base.yaml").write_text("title: base\nthreads: 1\n")
    (tmp_path / "variant.yaml").write_text("extends: base.yaml\ntitle: variant\n")
    assert read_yaml(tmp_path / "variant.yaml") == {"title": "variant", "threads": 1}


def test_duplicate_keys_in_a_set_value_are_errors():
    with pytest.raises(ConfigError) as info:
        load_config(CONFIGS / "thesis" / "case2_head_on_tension.yaml",
                    ["materials.ball={density: 1, density: 2, kn: 1.0e8, ks: 1.0e8}"])
    assert "duplicate key 'density'" in str(info.value)


# ---------------------------------------------------------------------------------------------
# --set list indices


@pytest.mark.parametrize("index", ["-1", "-2", "2", "x", "+0", " 0", "1e0", "٠"])
def test_set_list_index_must_be_a_non_negative_index_in_range(index):
    with pytest.raises(ConfigError) as info:
        load_config(CONFIGS / "thesis" / "case2_head_on_tension.yaml", [f"particles.{index}.x=1"])
    text = str(info.value)
    assert "needs a list index (0..1" in text and f"got '{index}'" in text


def test_set_list_index_in_range_still_works():
    cfg = load_config(CONFIGS / "thesis" / "case2_head_on_tension.yaml", ["particles.1.vx=-40"])
    assert cfg.particles[1].vx == -40.0


# ---------------------------------------------------------------------------------------------
# where particles start


PLACEMENT = [
    # (base, path, value, text in the error)
    (base2d, "particles.0.y", -2.0, "from wall 'floor'"),                 # centred on the wall
    (base2d, "particles.0.y", -1.8, "allowed: centre at least radius/2"),  # pressed in by 0.3
    (base2d_slots, "particles.0.y", 0.004, "from wall 'floor'"),
    (base2d_slots, "particles.0.x", 0.1, "outside the periodic interval domain.periodic_x"),
    (base2d_slots, "particles.0.x", -0.2, "allowed: -0.1 <= x < 0.1"),
    (base2d_slots, "particles.0.y", -0.06, "below the sink domain.sink_y"),
    (base3d, "particles.0.z", -0.02, "behind the one-sided wall 'floor'"),
    (base3d, "particles.0.z", 0.0, "from wall 'floor'"),
    (base3d, "particles.0.y", 0.1, "outside the periodic interval domain.periodic_y"),
    (base3d, "domain.sink_z", 0.03, "below the sink domain.sink_z"),
]


@pytest.mark.parametrize("base, path, value, text", PLACEMENT)
def test_particles_placed_where_a_run_cannot_start_are_errors(base, path, value, text):
    msg = problems_of(with_(base(), path, value))
    assert text in msg, msg
    assert "particles.0" in msg or "particles.1" in msg


@pytest.mark.parametrize("wall, centre", [
    ({"triangle": [[-1, -1, 0], [1, -1, 0], [0, 1, 0]]}, [0.0, 0.0, 0.003]),
    ({"cylinder": {"point": [0, 0, 0], "axis": [0, 0, 1], "radius": 0.05, "length": 0.2}},
     [0.048, 0.0, 0.02]),
    ({"annulus": {"centre": [0, 0, 0.01], "normal": [0, 0, 1], "inner_radius": 0.005,
                  "outer_radius": 0.05}}, [0.02, 0.0, 0.012]),
    ({"cone": {"point": [0, 0, 0], "axis": [0, 0, 1], "length": 0.1, "radius_start": 0.0,
               "radius_end": 0.1}}, [0.02, 0.0, 0.02]),  # on the 45-degree cone surface
])
def test_particles_on_3d_wall_shapes_are_errors(wall, centre):
    raw = base3d()
    raw["walls"] = [{"id": "w", "material": "g", **wall}]
    raw["particles"] = [{"x": centre[0], "y": centre[1], "z": centre[2], "radius": 0.01,
                         "material": "g"}]
    msg = problems_of(raw)
    assert "particles.0: its centre is" in msg and "from wall 'w'" in msg, msg
    # the same particle well clear of the wall is fine
    raw["walls"][0] = {"id": "w", "material": "g", "plane": {"point": [0, 0, -0.04],
                                                             "normal": [0, 0, 1]}}
    validate(raw)


def _packed(region):
    raw = base3d()
    del raw["particles"]
    raw["pack"] = {"region": region, "radius": {"kind": "uniform", "lo": 0.002, "hi": 0.003},
                   "count": 10, "material": "g"}
    return raw


@pytest.mark.parametrize("raw, text", [
    (_packed({"kind": "box", "lo": [-0.1, -0.1, 0.01], "hi": [0.2, 0.1, 0.05]}),
     "pack.region: reaches x = -0.1 .. 0.2, outside the periodic interval domain.periodic_x"),
    (_packed({"kind": "cylinder", "base": [0, 0, -0.08], "radius": 0.05, "height": 0.1}),
     "pack.region: reaches down to z = -0.08, below the sink domain.sink_z = -0.05"),
])
def test_generation_regions_outside_the_domain_are_errors(raw, text):
    assert text in problems_of(raw)
    raw["pack"]["region"] = {"kind": "box", "lo": [-0.1, -0.1, 0.01], "hi": [0.1, 0.1, 0.05]}
    validate(raw)  # the whole periodic width, above the sink: fine


def test_generate_region_below_the_sink_is_an_error():
    raw = base2d()
    del raw["particles"]
    raw["domain"] = {"sink_y": -0.5}
    raw["generate"] = {"region": [[0, -1], [1, -1], [1, 1], [0, 1]], "material": "ball",
                       "porosity": 0.5, "radius": {"kind": "uniform", "lo": 0.01, "hi": 0.02}}
    assert "generate.region: reaches down to y = -1, below the sink" in problems_of(raw)


def test_touching_and_slightly_pressed_particles_are_fine():
    """A particle resting on a wall, or pressed in by less than half its radius, is a valid
    start (e.g. a settled bed)."""
    validate(with_(base2d(), "particles.0.y", -1.5))   # touching (radius 0.5)
    validate(with_(base2d(), "particles.0.y", -1.74))  # pressed in by 0.24 < 0.25
    validate(with_(base3d(), "particles.0.z", 0.006))  # pressed in by 0.004 < 0.005


# ---------------------------------------------------------------------------------------------
# plugin kinds and keys


@pytest.mark.parametrize("path, value, expected", [
    ("contact_model", {"kind": "hookee"}, "did you mean 'hooke'"),
    ("damping", [{"kind": "viscos"}], "did you mean 'viscous'"),
    ("diagnostics", [{"kind": "colisions"}], "did you mean 'collisions'"),
])
def test_misspelled_plugin_kind_says_did_you_mean(path, value, expected):
    msg = problems_of(with_(base2d(), path, value))
    assert expected in msg and "installed:" in msg and "does not match" not in msg, msg


def test_misspelled_core_kind_says_did_you_mean():
    raw = _packed({"kind": "boxx", "lo": [0, 0, 0], "hi": [0.1, 0.1, 0.1]})
    msg = problems_of(raw)
    assert "pack.region.kind: unknown kind 'boxx' (did you mean 'box'?); allowed: box, " \
           "cylinder" in msg, msg


def test_misspelled_sub_model_kind_names_its_slot():
    msg = problems_of(with_(base3d(), "contact.normal", {"kind": "hook"}))
    assert "contact.normal.kind: unknown normal sub-model 'hook'" in msg
    assert "did you mean 'hooke'" in msg


@pytest.mark.parametrize("path, expected", [
    ("gravty", "gravty: unknown key (did you mean 'gravity'?)"),
    ("integration.durations", "(did you mean 'duration'?)"),
    ("materials.ball.knn", "(did you mean 'kn'?)"),
    ("materials.g.ktt", "(did you mean 'kt'?)"),
])
def test_misspelled_keys_say_did_you_mean(path, expected):
    base = base3d if ".g." in path else base2d
    msg = problems_of(with_(base(), path, 1.0))
    assert expected in msg and "allowed keys" in msg, msg


@pytest.fixture
def broken_plugin_registry():
    """The installed plugins plus two that failed to load: one by name (a contract
    violation), one package that could not be imported."""
    good = get_registry()
    reg = Registry(plugins={k: dict(v) for k, v in good.plugins.items()},
                   origin=dict(good.origin), problems=list(good.problems))
    reg.problems.append(Problem("acme==1.0 (entry point 'acme' = acme)",
                                "contact_model plugin 'acme_glue' from acme==1.0 breaks the "
                                "contract: missing njit function 'normal_force'"))
    reg.problems.append(Problem("brokenpkg==0.1 (entry point 'b' = brokenpkg)",
                                "failed to import: ModuleNotFoundError: No module named 'scipyx'"))
    set_registry(reg)
    yield reg
    set_registry(None)


def test_a_plugin_that_failed_to_load_is_named_with_its_reason(broken_plugin_registry):
    msg = problems_of(with_(base2d(), "contact_model", {"kind": "acme_glue"}))
    assert "contact_model.kind: unknown contact_model plugin 'acme_glue'" in msg
    assert "failed to load" in msg and "missing njit function 'normal_force'" in msg
    assert "does not match any of the expected tags" not in msg


def test_a_package_that_failed_to_import_is_mentioned(broken_plugin_registry):
    msg = problems_of(with_(base2d(), "damping", [{"kind": "acme_damper"}]))
    assert "unknown damping plugin 'acme_damper'" in msg
    assert "brokenpkg==0.1" in msg and "No module named 'scipyx'" in msg


# ---------------------------------------------------------------------------------------------
# checks: what would only fail after the run


@pytest.mark.parametrize("expected, text", [
    ("materials.ball.knn * 2", "no key 'knn'"),
    ("derived.masss[0]", "no key 'masss'"),
    ("undefined_function(1)", "is not allowed in a check expression"),
    ("particles[7].vx", "no item [7]"),
    ("__import__('os')", "is not allowed in a check expression"),
    ("materials.ball.__class__", "no key '__class__'"),
    ("1 +", "cannot parse"),
])
def test_check_expressions_are_evaluated_at_validation(expected, text):
    raw = with_(base2d(), "checks", [{"label": "l", "measured": "collisions.0.e_n",
                                      "expected": expected}])
    msg = problems_of(raw)
    assert "checks.0.expected" in msg and text in msg, msg


def test_check_expressions_with_real_arithmetic_pass_validation():
    cfg = load_config(CONFIGS / "thesis" / "case2_head_on_tension.yaml")
    assert len(cfg.checks) == 2
    raw = with_(base2d(), "checks", [{"label": "l", "measured": "final.time",
                                      "expected": "1 / (derived.dt - 1.0)"}])  # 1/0 on 1.0
    validate(raw)  # left for the real evaluation after the run


def test_check_measuring_what_no_diagnostic_measures_is_an_error():
    raw = with_(base2d(), "checks", [{"label": "l", "measured": "colisions.0.e_n",
                                      "expected": "1.0"}])
    msg = problems_of(raw)
    assert "checks.0.measured: 'colisions.0.e_n' is measured by nothing in this run" in msg
    assert "did you mean 'collisions'" in msg and "run., final., collisions." in msg


def test_sweep_output_nothing_measures_is_refused_before_running(tmp_path):
    from granflow.sweep.execute import prepare
    from granflow.sweep.spec import SweepError

    sweep = tmp_path / "s.yaml"
    sweep.write_text(textwrap.dedent(f"""\
        base: {CONFIGS / 'thesis' / 'case2_head_on_tension.yaml'}
        parameters: {{damping.0.beta_n: [0.1, 0.2]}}
        outputs: [collisions.0.e_n, colisions.0.t_c, flow.total, damping.0.beta_n]
        """))
    with pytest.raises(SweepError) as info:
        prepare(sweep, directory=tmp_path / "runs")
    text = str(info.value)
    assert "outputs.1: 'colisions.0.t_c' is measured by nothing" in text
    assert "outputs.2: 'flow.total'" in text
    assert "outputs.0" not in text and "outputs.3" not in text  # measured; a parameter
    assert not (tmp_path / "runs").exists() or not any((tmp_path / "runs").iterdir())


# ---------------------------------------------------------------------------------------------
# the error header, and the real command line


def test_error_header_names_the_file_or_says_config(tmp_path):
    assert str(ConfigError(["x"], None)).startswith("config: 1 problem(s)")
    with pytest.raises(ConfigError) as info:
        validate(with_(base2d(), "integration.dt", True), None)
    assert str(info.value).startswith("config: ")
    p = tmp_path / "c.yaml"
    p.write_text("materials: {}\n")
    with pytest.raises(ConfigError) as info:
        load_config(p)
    assert str(info.value).startswith(f"{p}: ")


def _cli(*args):
    code = "import sys; from granflow.cli import main; sys.exit(main(sys.argv[1:]))"
    return subprocess.run([sys.executable, "-c", code, *args], capture_output=True, text=True,
                          timeout=300)


@pytest.mark.parametrize("command, edit, expected", [
    ("validate", ("x: -1.0,", "x: .inf,"), "particles.0.x: Input should be a finite number"),
    ("validate", ("kn: 1.0e8, ks", "kn: 1.0e8, kn: 2, ks"), "duplicate key 'kn'"),
    ("validate", ("radius: 0.5, material: ball, vx: 50.0", "radius: true, material: ball, "
                  "vx: 50.0"), "particles.0.radius: expected a finite number"),
    ("run", ("kind: hooke", "kind: hookee"), "did you mean 'hooke'"),
    ("run", ("x: -1.0,", "x: 1e999,"), "particles.0.x"),
])
def test_cli_refuses_nonsense_with_exit_2_and_no_traceback(tmp_path, command, edit, expected):
    text = (CONFIGS / "thesis" / "case2_head_on_tension.yaml").read_text()
    assert edit[0] in text
    p = tmp_path / "bad.yaml"
    p.write_text(text.replace(edit[0], edit[1], 1))
    args = [command, str(p)] + (["-o", str(tmp_path / "o.h5")] if command == "run" else [])
    res = _cli(*args)
    assert res.returncode == 2, res.stderr
    assert "Traceback" not in res.stderr + res.stdout
    assert expected in res.stderr and str(p) in res.stderr
    assert not (tmp_path / "o.h5").exists()


def test_cli_negative_set_index_exit_2():
    res = _cli("validate", str(CONFIGS / "thesis" / "case2_head_on_tension.yaml"),
               "--set", "particles.-1.x=0")
    assert res.returncode == 2 and "Traceback" not in res.stderr
    assert "needs a list index (0..1; got '-1')" in res.stderr


@pytest.mark.parametrize("config, text", [
    ("bed3d/pour.yaml", "valid (particles packed in a box, 1 walls, 3D, contact slots: normal "
                        "'hertz'"),
    ("thesis/case1_friction_energy.yaml", "valid (1 particles, 1 walls, contact model 'hooke', run "
     "as slots: normal 'hooke', damping 'viscous', tangential 'linear_history')"),
])
def test_cli_validate_describes_both_engines_configs(config, text):
    """`granflow validate` of a slot-engine config once ended in an AttributeError."""
    res = _cli("validate", str(CONFIGS / config))
    assert res.returncode == 0 and "Traceback" not in res.stderr, res.stderr
    assert text in res.stdout
