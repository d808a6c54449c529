"""Each deliberately broken plugin fails the conformance suite, and the message names the law
it breaks (tests/testing_plugin/broken.py: whole laws, whose direct checks still run when
selected one by one; broken_slot.py: sub-models). A third-party whole law as a whole, and a
sub-model written for another ABI version, are refused by name."""
from __future__ import annotations

import pytest

from granflow.abi import ABI_VERSION
from granflow.testing import Target, run_checks
from tests.testing_plugin import broken, broken_slot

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
    frame invariant, the schema plugin compiles. (C1 refuses every third-party whole law.)"""
    ok = _results(broken.Lopsided, ["C2_", "C4_", "C5_", "C7_", "C8_", "C9_", "C10_"])
    assert all(r.status == "passed" for r in ok.values()), {k: r.message for k, r in ok.items()
                                                            if r.status != "passed"}
    dep = _results(broken.Uncompilable, ["C4_", "C5_", "C6_"])
    assert dep.pop("C4_compiles").status == "failed"
    assert all(r.status == "skipped" and "C4_compiles" in r.message for r in dep.values())


def test_a_third_party_whole_law_is_refused_by_name_with_how_to_port():
    """No engine runs a whole law any more: the contract check refuses it, naming it and
    saying how to port it to slots, and every other check is skipped as refused."""
    results = _results(broken.Lopsided, None)
    c1 = results.pop("C1_contract")
    assert c1.status == "failed", c1.message
    for w in ("'lopsided'", "tests.testing_plugin.broken.Lopsided", "whole-law contact model",
              "SubModel", "slot = 'normal'", "abi_version", "--slot normal", "contact:"):
        assert w in c1.message, (w, c1.message)
    assert results and all(r.status == "skipped" and "refused" in r.message
                           for r in results.values()), results


def test_the_engine_checks_refuse_a_third_party_whole_law():
    """Run on its own, an engine check of a third-party whole law cannot build a run."""
    r = _results(broken.CreatesEnergy, ["C11_"], engine=True)["C11_no_energy_created_in_collisions"]
    assert r.status == "failed" and "'creates_energy'" in r.message, r.message
    assert "is not a built-in whole law" in r.message and "SubModel" in r.message


def test_energy_creation_is_caught_in_a_slot_engine_collision():
    """A sub-model stiffer on unloading than on loading: the 2D collision through the slot
    engine (S8) sees the kinetic energy grow."""
    r = _results(broken_slot.CreatesEnergyNormal, ["S8_"], engine=True)["S8_engine_2d"]
    assert r.status == "failed", r.message
    assert "no energy created" in r.message and "kinetic energy" in r.message


def test_a_sub_model_for_another_abi_version_is_refused_by_name():
    """The contract check names the plugin's ABI version and granflow's; every check after it
    is skipped (the registry refuses such a plugin at discovery: tests/slots/test_abi.py)."""
    results = _results(broken_slot.OldAbiNormal, None)
    c1 = results.pop("C1_contract")
    assert c1.status == "failed" and c1.plugin == "submodel.normal.old_abi", c1
    assert f"written for granflow ABI version {ABI_VERSION - 1}" in c1.message, c1.message
    assert f"this granflow speaks ABI version {ABI_VERSION}" in c1.message, c1.message
    assert all(r.status == "skipped" and "C1_contract" in r.message
               for k, r in results.items() if not k.startswith(("C2", "C4", "S5"))), results


def test_declared_expected_failure_is_reported_as_xfail():
    t = Target.from_class(broken.Lopsided, xfail={"C6_equal_and_opposite": "known asymmetry"})
    (r,) = run_checks([t], select=["C6_"])
    assert r.status == "xfailed" and "known asymmetry" in r.message and r.ok
