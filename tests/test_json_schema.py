"""The editor JSON Schema (``granflow schema``) checked by a real validator (jsonschema): every
shipped config validates, ``extends:`` variants and fragments included, and wrong keys or types
fail, in complete configs and in variants alike."""
from __future__ import annotations

import copy
import json

import pytest

from granflow.cli import main
from granflow.config.loader import parse_yaml
from tests.conftest import CONFIGS

jsonschema = pytest.importorskip("jsonschema")

# sweep files (configs/sweeps/) are not run configs: they name a base config and its parameters
RUN_CONFIGS = sorted(p for p in CONFIGS.rglob("*.yaml") if "sweeps" not in p.parts)


@pytest.fixture(scope="module")
def validator(tmp_path_factory):
    out = tmp_path_factory.mktemp("schema") / "granflow.schema.json"
    assert main(["schema", "-o", str(out)]) == 0
    schema = json.loads(out.read_text())
    jsonschema.Draft202012Validator.check_schema(schema)
    assert schema["$schema"].endswith("2020-12/schema") and schema["$id"]
    return jsonschema.Draft202012Validator(schema)


def errors(validator, data) -> list[str]:
    return [e.message for e in validator.iter_errors(data)]


def load(rel: str) -> dict:
    return parse_yaml((CONFIGS / rel).read_text())


def test_the_shipped_configs_are_there():
    names = {p.relative_to(CONFIGS).as_posix() for p in RUN_CONFIGS}
    assert {"hopper/_base.yaml", "hopper/small/discharge_50hz.yaml", "bed3d/pour.yaml",
            "thesis/case1_friction_energy.yaml"} <= names
    assert sum("extends" in load(n) for n in names) >= 20


@pytest.mark.parametrize("path", RUN_CONFIGS, ids=lambda p: p.relative_to(CONFIGS).as_posix())
def test_every_shipped_config_validates(validator, path):
    assert errors(validator, parse_yaml(path.read_text())) == []


@pytest.mark.parametrize("rel", ["thesis/case2_head_on_tension.yaml",
                                 "hopper/small/discharge_50hz.yaml", "bed3d/pour.yaml"])
def test_wrong_key_fails(validator, rel):
    raw = load(rel)
    raw["integraton"] = {"dt": 1e-6}
    assert any("integraton" in m for m in errors(validator, raw))
    nested = load(rel)
    nested.setdefault("integration", {})["time_stepp"] = 1e-6
    assert any("time_stepp" in m for m in errors(validator, nested))


@pytest.mark.parametrize("rel", ["thesis/case2_head_on_tension.yaml",
                                 "hopper/small/discharge.yaml"])
def test_wrong_type_fails(validator, rel):
    raw = load(rel)
    raw["integration"]["dt"] = "fast"
    assert any("'fast'" in m for m in errors(validator, raw))
    bad_material = load(rel)
    first = next(iter(bad_material["materials"]))
    bad_material["materials"][first]["friction"] = "high"
    assert any("'high'" in m for m in errors(validator, bad_material))


@pytest.mark.parametrize("rel", ["thesis/case2_head_on_tension.yaml",
                                 "hopper/small/discharge_50hz.yaml"])
def test_misspelt_material_key_fails(validator, rel):
    """Materials take the installed laws' per-material keys only: a typo is flagged, in a
    complete config and in a variant; another installed law's key is accepted (which keys
    suit the chosen law is granflow validate's check)."""
    raw = load(rel)
    first = next(iter(raw.setdefault("materials", {"steel": {}})))
    raw["materials"][first] = {**(raw["materials"][first] or {}), "kn_typo": 1e6}
    assert any("kn_typo" in m for m in errors(validator, raw))
    raw["materials"][first].pop("kn_typo")
    raw["materials"][first]["youngs_modulus"] = 7e10
    assert errors(validator, raw) == []
    raw["materials"][first]["youngs_modulus"] = -1.0
    assert errors(validator, raw)


def test_variant_may_give_mappings_in_part_but_lists_whole(validator):
    variant = load("hopper/small/discharge_50hz.yaml")
    # a partial mapping: only the key that changes
    variant["integration"] = {"duration": 1.0}
    variant["materials"] = {"powder": {"friction": 0.1}}
    assert errors(validator, variant) == []
    # a list replaces the base's, so its items must be complete: a driver without its walls
    del variant["wall_drivers"][0]["walls"]
    assert errors(validator, variant)


def test_complete_config_keeps_its_nested_required_keys(validator):
    raw = load("thesis/case2_head_on_tension.yaml")
    assert errors(validator, raw) == []
    no_radius = copy.deepcopy(raw)
    del no_radius["particles"][0]["radius"]
    assert any("'radius' is a required" in m for m in errors(validator, no_radius))
    # the same partial particle is still refused in a variant: lists are replaced whole
    no_radius["extends"] = "case2_head_on_notension.yaml"
    assert any("'radius' is a required" in m for m in errors(validator, no_radius))
    # without extends a partial mapping misses a key: a contact model without its kind
    partial_law = copy.deepcopy(raw)
    partial_law["contact_model"] = {}
    assert errors(validator, partial_law)
    partial_law["extends"] = "case2_head_on_notension.yaml"
    assert errors(validator, partial_law) == []


def test_extends_must_be_a_file_name(validator):
    raw = load("hopper/small/discharge.yaml")
    raw["extends"] = 3
    assert errors(validator, raw)


def test_out_of_range_value_fails(validator):
    raw = load("thesis/case2_head_on_tension.yaml")
    raw["damping"][0]["beta_n"] = -0.3
    assert errors(validator, raw)
    raw["damping"][0]["beta_n"] = 0.3
    raw["particles"][0]["radius"] = 0.0  # radius > 0
    assert any("0.0" in m for m in errors(validator, raw))
