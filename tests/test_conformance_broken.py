"""Each deliberately broken plugin fails the conformance suite, and the message names the law
it breaks (tests/testing_plugin/broken.py)."""
from __future__ import annotations

import pytest

from granflow.testing import Target, run_checks
from tests.testing_plugin import broken

# plugin, check that must fail, words the message must contain
CASES = [
    (broken.CreatesEnergy, "C9_no_work_created", ["no energy created", "gave back"]),
    (broken.Lopsided, "C6_equal_and_opposite", ["equal and opposite forces", "pack(a,b)="]),
    (broken.BadSchema, "C2_schema", ["parameter schema valid", "softening", "own constraint"]),
    (broken.Sticky, "C8_history_and_state", ["history returns to its initial state",
                                             "c[2] changed"]),
    (broken.Uncompilable, "C4_compiles", ["compile in nopython mode", "_python_helper",
                                          "float64[::1]"]),
    (broken.Handed, "C7_frame_invariance", ["invariance under rotation/reflection", "mirror"]),
]


def _results(cls, select, engine=False):
    return {r.check: r for r in run_checks([Target.from_class(cls)], select=select,
                                           engine=engine)}


@pytest.mark.parametrize("cls, check_id, words", CASES, ids=[c[0].name for c in CASES])
def test_broken_plugin_fails_naming_the_law(cls, check_id, words):
    r = _results(cls, [check_id.split("_")[0] + "_"])[check_id]
    assert r.status == "failed", (r.status, r.message)
    for w in words:
        assert w in r.message, (w, r.message)
    assert "inputs:" in r.message or "File" in r.message  # says with which inputs / where


def test_the_broken_plugins_are_otherwise_sound():
    """Each mistake is caught by its own law: e.g. the lopsided law conserves energy and is
    frame invariant, the schema plugin compiles."""
    ok = _results(broken.Lopsided, ["C1_", "C2_", "C4_", "C5_", "C7_", "C8_", "C9_", "C10_"])
    assert all(r.status == "passed" for r in ok.values()), {k: r.message for k, r in ok.items()
                                                            if r.status != "passed"}
    dep = _results(broken.Uncompilable, ["C4_", "C5_", "C6_"])
    assert dep.pop("C4_compiles").status == "failed"
    assert all(r.status == "skipped" and "C4_compiles" in r.message for r in dep.values())


def test_energy_creation_is_caught_in_engine_collisions():
    """The randomized collisions, run through the engine's fused kernel, see the energy."""
    r = _results(broken.CreatesEnergy, ["C11_"], engine=True)["C11_no_energy_created_in_collisions"]
    assert r.status == "failed", r.message
    assert "no energy created in collisions" in r.message
    assert "impact_parameter=" in r.message and "density_ratio=" in r.message


def test_declared_expected_failure_is_reported_as_xfail():
    t = Target.from_class(broken.Lopsided, xfail={"C6_equal_and_opposite": "known asymmetry"})
    (r,) = run_checks([t], select=["C6_"])
    assert r.status == "xfailed" and "known asymmetry" in r.message and r.ok
