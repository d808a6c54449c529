"""The sub-model passes granflow's conformance suite (every check, the engine collisions in 2D
and in 3D), is found through its entry point, and both example configs (the same head-on
collision in 2D and in 3D, from this one source) run with their checks passing: restitution 1
and the overlap duration of the closed form (``model.head_on``)."""
import math
from pathlib import Path

import pytest
from granflow_linear_cohesion.model import LinearCohesion, head_on

from granflow.testing import PluginConformance

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"


class TestLinearCohesion(PluginConformance):
    plugin = LinearCohesion


def test_found_through_the_entry_point():
    from granflow.plugin_api.registry import discover

    reg = discover()
    assert reg.get("submodel", "normal.linear_cohesion") is LinearCohesion
    assert "granflow-linear-cohesion" in reg.origin[LinearCohesion]


@pytest.mark.parametrize("config", ["collision2d.yaml", "collision3d.yaml"])
def test_example_runs_and_its_checks_pass(config):
    from granflow.config import load_config
    from granflow.experiment import run_experiment

    res = run_experiment(load_config(EXAMPLES / config), None, echo=lambda *a: None,
                         progress=False)
    assert len(res.checks) == 2 and res.passed, [c.detail for c in res.checks]


def test_closed_form_limits():
    """Without cohesion the closed form is the linear spring's half period pi / w (reached at
    delta_max = v0 / w) plus the gap crossed both ways at v0; a small pull-off force lengthens
    the overlap by about 2 f0 / (kn v0)."""
    kn, m, v0, dc = 1e6, 1e-3, 0.5, 1e-4
    w = (kn / m) ** 0.5
    plain = head_on(kn, 0.0, dc, m, v0)
    assert plain["t_overlap"] == pytest.approx(math.pi / w, rel=1e-15)
    assert plain["t_c"] == pytest.approx(math.pi / w + 2 * dc / v0, rel=1e-15)
    assert plain["delta_max"] == pytest.approx(v0 / w, rel=1e-15)
    f0 = 1e-3
    sticky = head_on(kn, f0, 1e-9, m, v0)
    assert sticky["t_overlap"] - plain["t_overlap"] == pytest.approx(2 * f0 / (kn * v0), rel=1e-5)
