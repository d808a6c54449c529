"""Six contact laws with one classic mistake each, all derived from a linear spring.

``creates_energy``   stiffer on unloading than on loading: gives back more than it took
``lopsided``         pack(i, j) uses only particle i's stiffness: not equal and opposite
``bad_schema``       a default outside its own bound and a parameter without description
``sticky``           keeps its state in the shared coefficient vector, not in declared history
``uncompilable``     calls a plain Python helper from njit code
``handed``           tangential spring driven by |vt|: depends on the handedness of the frame
"""
from __future__ import annotations

from typing import Literal

import numpy as np
from numba import njit
from pydantic import BaseModel, ConfigDict, Field

from granflow.laws.mixing import series
from granflow.laws.shear_spring import incremental_coulomb
from granflow.plugin_api import ContactModel, ContactModelParams, HistoryField

KN, KS = 0, 1


class Material(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)
    kn: float = Field(gt=0, description="normal stiffness", json_schema_extra={"unit": "N/m"})
    ks: float = Field(ge=0, description="shear stiffness", json_schema_extra={"unit": "N/m"})


EXAMPLES = ({"materials": [{"kn": 1e6, "ks": 1e6}, {"kn": 2e6, "ks": 1.5e6}]},)
SHEAR = (HistoryField("fs", "shear force", "N", kind="tangential"),)


def _linear(name):
    class P(ContactModelParams):
        kind: Literal[name] = name  # type: ignore[valid-type]

    P.__name__ = f"{name.title()}Params"
    return P


class _Base(ContactModel):
    """A linear spring with one deliberate mistake (see the module docstring)."""

    MaterialParams = Material
    history = SHEAR
    examples = EXAMPLES

    @classmethod
    def pack(cls, params, mat_i, mat_j, wall):
        return np.array([series(mat_i.kn, mat_j.kn), series(mat_i.ks, mat_j.ks)])

    @classmethod
    def particle_stiffness(cls, material):
        return max(material.kn, material.ks)


@njit
def good_normal(delta, ddelta, r_eff, m_eff, c, h):
    fn = c[KN] * delta if delta > 0.0 else 0.0
    return fn, c[KN], c[KS], fn, 0.5 * fn * fn / c[KN]


@njit
def good_tangential(vt, dt, ks, mu, fn_friction, fn_damp, ft_damp, c, h):
    return incremental_coulomb(vt, dt, ks, mu, fn_friction, ft_damp, h, 0, False)


# -- creates energy ---------------------------------------------------------------------------
@njit
def creating_normal(delta, ddelta, r_eff, m_eff, c, h):
    if delta <= 0.0:
        return 0.0, c[KN], c[KS], 0.0, 0.0
    k = c[KN] if ddelta >= 0.0 else 1.3 * c[KN]  # stiffer while the particles separate
    fn = k * delta
    return fn, k, c[KS], fn, 0.5 * c[KN] * delta * delta


class CreatesEnergy(_Base):
    name = "creates_energy"
    Params = _linear("creates_energy")
    normal_force = creating_normal
    tangential_force = good_tangential


# -- not equal and opposite -------------------------------------------------------------------
class Lopsided(_Base):
    name = "lopsided"
    Params = _linear("lopsided")
    elastic = True
    normal_force = good_normal
    tangential_force = good_tangential

    @classmethod
    def pack(cls, params, mat_i, mat_j, wall):
        return np.array([0.5 * mat_i.kn, 0.5 * mat_i.ks])  # forgets particle j


# -- invalid schema ---------------------------------------------------------------------------
class BadSchemaParams(ContactModelParams):
    kind: Literal["bad_schema"] = "bad_schema"
    softening: float = Field(-0.5, ge=0, le=1, description="softening factor")
    cutoff: float = Field(1.0, json_schema_extra={"unit": "m"})  # no description


class BadSchema(_Base):
    name = "bad_schema"
    Params = BadSchemaParams
    normal_force = good_normal
    tangential_force = good_tangential


# -- keeps history after separation ------------------------------------------------------------
@njit
def sticky_normal(delta, ddelta, r_eff, m_eff, c, h):
    if delta > c[2]:
        c[2] = delta  # "largest overlap so far", kept in the shared coefficients
    k = c[KN] * (1.0 + c[2] / 1e-4)  # stiffening with the largest overlap ever seen
    fn = k * delta if delta > 0.0 else 0.0
    return fn, k, c[KS], fn, 0.5 * fn * delta


class Sticky(_Base):
    name = "sticky"
    Params = _linear("sticky")
    normal_force = sticky_normal
    tangential_force = good_tangential

    @classmethod
    def pack(cls, params, mat_i, mat_j, wall):
        return np.array([series(mat_i.kn, mat_j.kn), series(mat_i.ks, mat_j.ks), 0.0])


# -- does not compile --------------------------------------------------------------------------
def _python_helper(delta):
    return max(delta, 0.0)


@njit
def uncompilable_normal(delta, ddelta, r_eff, m_eff, c, h):
    fn = c[KN] * _python_helper(delta)
    return fn, c[KN], c[KS], fn, 0.5 * fn * fn / c[KN]


class Uncompilable(_Base):
    name = "uncompilable"
    Params = _linear("uncompilable")
    normal_force = uncompilable_normal
    tangential_force = good_tangential


# -- depends on the handedness of the frame -----------------------------------------------------
@njit
def handed_tangential(vt, dt, ks, mu, fn_friction, fn_damp, ft_damp, c, h):
    return incremental_coulomb(abs(vt), dt, ks, mu, fn_friction, ft_damp, h, 0, False)


class Handed(_Base):
    name = "handed"
    Params = _linear("handed")
    normal_force = good_normal
    tangential_force = handed_tangential


ALL = (CreatesEnergy, Lopsided, BadSchema, Sticky, Uncompilable, Handed)
