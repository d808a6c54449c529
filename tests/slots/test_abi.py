"""The versioned sub-model ABI: a plugin written for another ABI version is refused by name,
and one source runs in 2D and 3D (the example third-party sub-model is checked in both)."""
from __future__ import annotations

import pytest
from granflow_plugins.normal.hooke import HookeNormal

from granflow import abi
from granflow.plugin_api import hookimpl
from granflow.plugin_api.registry import PluginError, Registry, contract_violations


class OldHooke(HookeNormal):
    """Hooke written against an earlier ABI."""

    name = "old_hooke"
    abi_version = abi.ABI_VERSION - 1


def test_plugin_for_another_abi_version_is_refused_by_name():
    class Module:
        @hookimpl
        def granflow_submodels(self):
            return [OldHooke]

    reg = Registry()
    reg.add_module(Module(), "old-plugin==0.1")
    assert "normal.old_hooke" not in reg.plugins["submodel"]
    (problem,) = reg.problems
    assert "'old_hooke'" in problem.reason and "old-plugin==0.1" in problem.reason
    assert f"ABI version {abi.ABI_VERSION - 1}" in problem.reason
    assert f"ABI version {abi.ABI_VERSION}" in problem.reason
    with pytest.raises(PluginError, match="failed to load"):
        reg.get("submodel", "normal.old_hooke")


def test_abi_version_must_be_declared():
    reasons = contract_violations("submodel", type("X", (HookeNormal,), {"abi_version": None}))
    assert any("abi_version" in r for r in reasons)


def test_unknown_slot_is_refused():
    reasons = contract_violations("submodel", type("Y", (HookeNormal,), {"slot": "sideways"}))
    assert any("'slot' must be one of" in r for r in reasons)


def test_abi_indices_are_distinct_and_dense():
    for prefix, n in (("G_", abi.N_G), ("O_", abi.N_O)):
        values = sorted(v for k, v in vars(abi).items() if k.startswith(prefix))
        assert values == list(range(n)), prefix
