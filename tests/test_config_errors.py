"""Bad input is rejected with the key path, the value and what is allowed; valid configs run."""
from __future__ import annotations

import copy
import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from granflow.config import ConfigError, load_config, validate
from tests.conftest import CONFIGS, two_balls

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


def shipped_run_configs(slot_engine: bool) -> list:
    """The shipped run configs (not fragments with a leading underscore, not sweep files) of
    one engine: the slot engine's have a ``contact:`` section."""
    from granflow.config.loader import read_yaml

    paths = [p for p in sorted(CONFIGS.rglob("*.yaml"))
             if not p.name.startswith("_") and "sweeps" not in p.parts]
    return [p for p in paths if ("contact" in read_yaml(p)) == slot_engine]


def test_every_shipped_config_validates_and_runs(tmp_path):
    """A config that passes `granflow validate` must run (a few steps of each; the slot
    engine's configs: tests/slots/test_shipped_configs.py). Configs that start from another
    run's saved state run after it, from its checkpoint (written here into tmp_path)."""
    from granflow.config.loader import read_yaml
    from granflow.experiment import run_experiment
    from granflow.io import checkpoint

    paths = shipped_run_configs(slot_engine=False)
    assert paths
    later = [p for p in paths if "start_from" in read_yaml(p)]
    written: dict[str, str] = {}
    for k, p in enumerate([p for p in paths if p not in later] + later):
        # one thread: the slot engine then compiles its serial cycle (half the compile time)
        over = ["integration.duration=null", "integration.steps=50", "threads=1",
                f"output.path={tmp_path / f'{k}.h5'}"]
        raw = read_yaml(p)
        if "start_from" in raw:
            ckpt = raw["start_from"]["checkpoint"]
            assert ckpt in written, f"{p}: nothing shipped writes {ckpt}"
            over.append(f"start_from.checkpoint={written[ckpt]}")
        cfg = load_config(p, over)
        res = run_experiment(cfg, cfg.output.path, echo=lambda *a: None, progress=False)
        assert res.sim.step == 50 or res.sim.stop_reason, p
        original = read_yaml(p).get("output", {}).get("path")
        if original:
            written[str(checkpoint.path_for(original))] = str(checkpoint.path_for(cfg.output.path))
