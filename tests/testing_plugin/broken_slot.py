"""Deliberately broken sub-models (slot plugins): each one must fail the conformance suite
with a message that names the law it breaks (tests/test_conformance_broken.py).

``creates_energy``  a normal spring stiffer on unloading than on loading: gives back more
                    energy than it took, which the engine collision (S8) sees
``old_abi``         a correct linear spring declaring an ABI version other than granflow's
"""
from __future__ import annotations

import math
from typing import Literal

import numpy as np
from numba import njit
from pydantic import BaseModel, ConfigDict, Field

from granflow import abi
from granflow.laws.mixing import series
from granflow.plugin_api import PluginParams, SubModel


class Material(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)
    kn: float = Field(gt=0, description="normal stiffness", json_schema_extra={"unit": "N/m"})


class CreatesEnergyParams(PluginParams):
    kind: Literal["creates_energy"] = "creates_energy"


class OldAbiParams(PluginParams):
    kind: Literal["old_abi"] = "old_abi"


@njit
def unloading_stiffer(g, c, h, out):
    d = g[abi.G_DELTA]
    kn = c[0] if g[abi.G_VN] > 0.0 else 1.5 * c[0]  # approaching: kn; separating: 1.5 kn
    out[abi.O_KN] = kn
    if d > 0.0:
        out[abi.O_FN] = kn * d
        out[abi.O_U] += 0.5 * kn * d * d


@njit
def linear(g, c, h, out):
    d = g[abi.G_DELTA]
    out[abi.O_KN] = c[0]
    if d > 0.0:
        out[abi.O_FN] = c[0] * d
        out[abi.O_U] += 0.5 * c[0] * d * d


class _Base(SubModel):
    """A linear normal spring with one deliberate mistake (see the module docstring)."""

    slot = "normal"
    abi_version = abi.ABI_VERSION
    MaterialParams = Material
    examples = ({"materials": [{"kn": 1e6}, {"kn": 2e6}]},)

    @classmethod
    def pack(cls, params, mat_i, mat_j, wall):
        return np.array([series(mat_i.kn, mat_j.kn)])

    @classmethod
    def timestep_hint(cls, coeff, m_eff, r_eff):
        return 0.1 * math.pi * math.sqrt(m_eff / (1.5 * coeff[0]))


class CreatesEnergyNormal(_Base):
    name = "creates_energy"
    Params = CreatesEnergyParams
    kernel = unloading_stiffer


class OldAbiNormal(_Base):
    name = "old_abi"
    abi_version = abi.ABI_VERSION - 1
    Params = OldAbiParams
    kernel = linear
