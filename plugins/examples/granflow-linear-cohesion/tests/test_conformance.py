"""The model passes granflow's conformance suite and runs a config end to end."""
from pathlib import Path

from granflow_linear_cohesion.model import LinearCohesion
from granflow_linear_cohesion.slot_model import LinearCohesionNormal

from granflow.testing import ContactModelConformance, PluginConformance

EXAMPLE = Path(__file__).resolve().parent.parent / "examples" / "collision.yaml"


class TestLinearCohesion(ContactModelConformance):
    plugin = LinearCohesion


def test_found_through_the_entry_point():
    from granflow.plugin_api.registry import discover

    reg = discover()
    assert reg.get("contact_model", "linear_cohesion") is LinearCohesion
    assert "granflow-linear-cohesion" in reg.origin[LinearCohesion]


def test_example_config_runs_and_its_checks_pass():
    from granflow.config import load_config
    from granflow.experiment import run_experiment

    res = run_experiment(load_config(EXAMPLE), None, echo=lambda *a: None, progress=False)
    assert res.checks and res.passed, [c.detail for c in res.checks]


class TestLinearCohesionSlot(PluginConformance):
    """The sub-model form: every check, the engine collisions in 2D and in 3D."""

    plugin = LinearCohesionNormal


def test_slot_form_found_and_runs_in_3d():
    from granflow.config import load_config
    from granflow.experiment import run_experiment
    from granflow.plugin_api.registry import discover

    assert discover().get("submodel", "normal.linear_cohesion") is LinearCohesionNormal
    res = run_experiment(load_config(EXAMPLE.with_name("collision3d.yaml")), None,
                         echo=lambda *a: None, progress=False)
    assert res.checks and res.passed, [c.detail for c in res.checks]
