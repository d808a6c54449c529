"""Plugin discovery through entry points, contract checks, and `granflow plugins`."""
from __future__ import annotations

import importlib.metadata
import types
from typing import Literal

import numpy as np
from numba import njit
from pydantic import Field

from granflow.cli import main
from granflow.plugin_api import ContactModel, ContactModelParams, DampingScheme, PluginParams
from granflow.plugin_api.registry import Registry, discover


def test_builtins_found_through_the_entry_point():
    reg = discover()
    assert {"hooke"} <= set(reg.names("contact_model"))
    assert {"viscous", "local"} <= set(reg.names("damping"))
    assert {"sinusoidal", "constant"} <= set(reg.names("wall_driver"))
    assert {"energy", "collisions", "timeseries", "snapshots"} <= set(reg.names("diagnostic"))
    assert not reg.problems
    origin = reg.origin[reg.get("contact_model", "hooke")]
    assert "entry point 'builtin'" in origin


def test_granflow_plugins_lists_parameters(capsys):
    assert main(["plugins"]) == 0
    out = capsys.readouterr().out
    for text in ("hooke", "viscous", "local", "kn (float, N/m; required", "beta_n", "alpha",
                 "notension", "per-material parameters"):
        assert text in out, text


def test_failing_import_is_reported_by_name(monkeypatch):
    bad = importlib.metadata.EntryPoint("acme", "acme_missing_module_xyz", "granflow")
    real = importlib.metadata.entry_points

    def fake(**kw):
        return [*real(**kw), bad] if kw.get("group") == "granflow" else real(**kw)

    monkeypatch.setattr(importlib.metadata, "entry_points", fake)
    reg = discover()
    assert "hooke" in reg.names("contact_model")  # the others still load
    (problem,) = reg.problems
    assert "acme" in problem.source and "failed to import" in problem.reason
    assert "acme_missing_module_xyz" in problem.reason


class _Params(ContactModelParams):
    kind: str = "broken"


def _not_jitted(delta, ddelta, r_eff, m_eff, c, h):
    return 0.0, 0.0, 0.0, 0.0, 0.0


class BrokenLaw(ContactModel):
    name = "broken"
    Params = _Params  # kind is not a Literal
    normal_force = staticmethod(_not_jitted)  # not an njit function
    # tangential_force missing, MaterialParams missing


class _DampParams(PluginParams):
    pass


class NoScope(DampingScheme):
    name = "noscope"
    Params = _DampParams


def test_contract_violations_name_plugin_and_reason():
    plugin = types.SimpleNamespace()
    from granflow.plugin_api import hookimpl

    @hookimpl
    def granflow_contact_models():
        return [BrokenLaw]

    @hookimpl
    def granflow_damping_schemes():
        return [NoScope]

    plugin.granflow_contact_models = granflow_contact_models
    plugin.granflow_damping_schemes = granflow_damping_schemes
    reg = Registry()
    reg.add_module(plugin, "acme==1.0")
    text = "\n".join(p.reason for p in reg.problems)
    assert "contact_model plugin 'broken' from acme==1.0 breaks the contract" in text
    assert "kind: Literal['broken']" in text
    assert "'normal_force' must be a module-level numba @njit function" in text
    assert "missing njit function 'tangential_force'" in text
    assert "'MaterialParams' must be a pydantic model" in text
    assert "damping plugin 'noscope'" in text and "'scope' must be" in text
    assert "'Params' needs a field kind" in text
    assert not reg.plugins["contact_model"]


@njit
def _ok_dashpot(fn, ddelta, vt, kn, ks, m_eff, c):
    return 0.0, 0.0


class DupParams(PluginParams):
    kind: Literal["viscous"] = "viscous"
    x: float = Field(0.0)


class DuplicateViscous(DampingScheme):
    name = "viscous"
    Params = DupParams
    scope = "contact"
    dashpot = _ok_dashpot

    @classmethod
    def pack(cls, p):
        return np.zeros(1)


def test_name_clash_is_reported_not_silently_replaced():
    reg = discover()
    original = reg.get("damping", "viscous")
    reg.add_class("damping", DuplicateViscous, "other==2.0")
    assert reg.get("damping", "viscous") is original
    assert any("clashes" in p.reason for p in reg.problems)
