"""Bad input is rejected with the key path, the value and what is allowed; valid configs run."""
from __future__ import annotations

import copy
import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from granflow.config import ConfigError, load_config, validate
from tests.conftest import CONFIGS, two_balls
from tests.shipped import STEPS, few_steps, shipped_run_configs

BASE = two_balls()


def errors_of(raw) -> str:
    with pytest.raises(ConfigError) as info:
        validate(copy.deepcopy(raw))
    return "\n".join(info.value.problems)


def with_(path, value, raw=None):
    raw = copy.deepcopy(raw or BASE)
    node = raw
    parts = path.split(".")
    for p in parts[:-1]:
        node = node[int(p)] if isinstance(node, list) else node[p]
    last = parts[-1]
    if isinstance(node, list):
        node[int(last)] = value
    else:
        node[last] = value
    return raw


def test_unknown_top_level_key_lists_allowed():
    msg = errors_of(with_("gravty", [0, -9.81]))
    assert "gravty: unknown key" in msg and "gravity" in msg and "materials" in msg


def test_unknown_nested_key_names_path_and_allowed():
    msg = errors_of(with_("integration.stepz", 10))
    assert "integration.stepz: unknown key" in msg and "steps" in msg and "duration" in msg


def test_unknown_plugin_parameter_names_plugin_fields():
    msg = errors_of(with_("damping.0.beta", 0.1))
    assert "damping.0.beta: unknown key" in msg and "beta_n" in msg


def test_unknown_material_key_of_the_contact_law():
    msg = errors_of(with_("materials.ball.kk", 1.0))
    assert "materials.ball.kk" in msg and "allowed keys" in msg and "kn" in msg


def test_wrong_type():
    msg = errors_of(with_("integration.dt", "fast"))
    assert "integration.dt" in msg and "'fast'" in msg and "auto" in msg


@pytest.mark.parametrize("path, value, allowed", [
    ("materials.ball.kn", -1.0, "greater than 0"),
    ("materials.ball.friction", -0.1, "greater than or equal to 0"),
    ("integration.dt", 0.0, "dt must be > 0"),
    ("integration.dt", -1e-6, "dt must be > 0"),
    ("particles.0.radius", 0.0, "greater than 0"),
    ("damping.0.beta_n", -0.5, "greater than or equal to 0"),
])
def test_out_of_range(path, value, allowed):
    msg = errors_of(with_(path, value))
    assert path in msg and allowed in msg and repr(value) in msg


def test_unknown_plugin_lists_installed():
    msg = errors_of(with_("contact_model", {"kind": "hertzz"}))
    assert "hertzz" in msg and "hooke" in msg


def test_unknown_damping_plugin_lists_installed():
    msg = errors_of(with_("damping", [{"kind": "viscouss"}]))
    assert "viscouss" in msg and "local" in msg and "viscous" in msg


def test_unknown_material_reference():
    msg = errors_of(with_("particles.0.material", "glass"))
    assert "particles.0.material" in msg and "glass" in msg and "ball" in msg


def test_initial_overlap_beyond_radius():
    raw = with_("particles.1.x", BASE["particles"][0]["x"] + 0.3)
    msg = errors_of(raw)
    assert "particles.0 and particles.1" in msg and "overlap" in msg


def test_missing_required():
    raw = copy.deepcopy(BASE)
    del raw["integration"]
    assert "integration: Field required" in errors_of(raw)


def test_duration_and_steps_exclusive():
    msg = errors_of(with_("integration", {"dt": 1e-6, "duration": 1e-3, "steps": 10}))
    assert "exactly one of integration.duration or integration.steps" in msg


def test_malformed_yaml(tmp_path):
    p = tmp_path / "bad.yaml"
    p.write_text("materials:\n  ball: {density: 1.0\nparticles: []\n")
    with pytest.raises(ConfigError) as info:
        load_config(p)
    assert "malformed YAML at line" in str(info.value)


def test_set_override_and_bad_override(tmp_path):
    cfg = load_config(CONFIGS / "thesis" / "case2_head_on_tension.yaml", ["damping.0.beta_n=0.7"])
    assert cfg.as_written().damping[0].beta_n == 0.7  # the short form, as written
    assert cfg.contact.damping.beta_n == 0.7  # and as the slots it runs as
    with pytest.raises(ConfigError) as info:
        load_config(CONFIGS / "thesis" / "case2_head_on_tension.yaml", ["particles.9.x=1"])
    assert "list index" in str(info.value)


# a class of bad inputs, listed (a random draw could miss a member, or draw a numeric string
# such as "1", which is a valid stiffness): non-positive, non-finite, non-numeric
BAD_STIFFNESS = [0.0, -0.0, -1.0, -1e300, -math.inf, math.inf, math.nan, "inf", "INF", "-inf",
                 "nan", "1e999", "abc", "", "1 N/m", "1e5,", [1e5], {"kn": 1e5}, None]


@pytest.mark.parametrize("kn", BAD_STIFFNESS, ids=repr)
def test_nonpositive_nonfinite_or_nonnumeric_stiffness_rejected(kn):
    msg = errors_of(with_("materials.ball.kn", kn))
    assert "materials.ball.kn" in msg


@settings(max_examples=40, deadline=None)
@given(kn=st.floats(max_value=0.0, allow_nan=False))
def test_nonpositive_stiffness_always_rejected(kn):
    msg = errors_of(with_("materials.ball.kn", kn))
    assert "materials.ball.kn" in msg


@settings(max_examples=40, deadline=None)
@given(mu=st.floats(min_value=0.0, max_value=10.0), beta=st.floats(min_value=0.0, max_value=5.0))
def test_physical_values_accepted(mu, beta):
    raw = with_("damping.0.beta_n", beta, with_("materials.ball.friction", mu))
    cfg = validate(raw)
    assert cfg.materials["ball"].friction == mu


@pytest.mark.parametrize("path", shipped_run_configs(),
                         ids=lambda p: p.relative_to(CONFIGS).with_suffix("").as_posix())
def test_every_shipped_config_validates(path, tmp_path):
    """Every shipped run config, of both engines, passes `granflow validate` with the overrides
    its run tests give it (they run: tests/test_shipped_runs.py for the short form,
    tests/slots/test_shipped_configs.py for the slot engine's)."""
    cfg = load_config(path, few_steps(tmp_path / "run.h5"))
    assert cfg.contact is not None  # translated into slots, or written as slots
    assert cfg.integration.steps == STEPS and cfg.threads == 1
