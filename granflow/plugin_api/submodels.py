"""Contact sub-models: one slot of a contact law each (normal, damping, tangential, rolling,
twisting), evaluated by the engine in that fixed order with the ABI of ``granflow.abi``.

A sub-model is a small class with:

- ``slot`` (one of ``granflow.abi.SLOTS``) and ``name`` (its ``kind`` tag in configs:
  ``contact: {normal: {kind: hertz}}``); a **composite** that really couples several slots
  (e.g. a law whose tangential limit depends on its own normal history) sets ``slot`` to the
  tuple of the slots it fills, and its kernel then does all of them;
- ``abi_version``: the ``granflow.abi.ABI_VERSION`` it was written against (refused otherwise);
- ``Params`` (pydantic, derived from ``PluginParams``): the slot's model-wide options;
  ``MaterialParams`` (pydantic or None): the per-material keys it reads from ``materials``;
- ``history``: its columns of the per-contact history row (``HistoryColumn``; a contact-plane
  vector is two columns made by ``plane_vector``);
- ``kernel``: a module-level ``@njit`` function ``kernel(g, c, h, out)`` (see granflow.abi);
- ``pack(params, mat_i, mat_j, wall)``: the coefficient vector for a pair of materials (same
  length for every pair; ``wall`` True for a ball-wall pair, ``mat_j`` the wall's material);
- optional: ``interaction_range``, ``timestep_hint``, ``analytic_collision``, ``provides`` /
  ``requires`` capability names ("contact_radius"), ``flags`` ("cohesive": may pull;
  "elastic": conserves energy by itself), ``references`` (citations printed in docs and runs).

Plugins import only ``granflow.abi``, ``granflow.plugin_api`` and ``granflow.laws`` (the njit
building blocks), never the engine. Conventions: docs/physics.md.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np
from pydantic import BaseModel

from granflow.plugin_api.kinds import Conformance, PluginParams


@dataclass(frozen=True)
class HistoryColumn:
    """One float64 column of per-contact history owned by a sub-model.

    ``initial``: the value of a fresh contact (the engine resets the column when the contact
    ends). ``on_swap``: the factor applied when the engine swaps the contact's labels i <-> j
    (+1 for scalars and for the t1 component of a vector acting on i, -1 for its t2 component:
    n and t1 both flip, t2 = n x t1 does not).
    """

    name: str
    description: str
    unit: str
    initial: float = 0.0
    on_swap: float = 1.0


def plane_vector(name: str, description: str, unit: str) -> tuple[HistoryColumn, HistoryColumn]:
    """Two columns holding a contact-plane vector of particle i (a force, a displacement of i
    relative to j, a torque on i) as its (t1, t2) components; the engine turns them with the
    contact frame."""
    return (HistoryColumn(f"{name}_t1", f"{description} (t1 component)", unit, 0.0, 1.0),
            HistoryColumn(f"{name}_t2", f"{description} (t2 component)", unit, 0.0, -1.0))


class SubModel(Conformance):
    """Base of every contact sub-model (see the module docstring for the contract)."""

    kind: ClassVar[str] = "submodel"
    slot: ClassVar[str | tuple[str, ...]]
    name: ClassVar[str]
    abi_version: ClassVar[int]
    Params: ClassVar[type[PluginParams]]
    MaterialParams: ClassVar[type[BaseModel] | None] = None
    history: ClassVar[tuple[HistoryColumn, ...]] = ()
    provides: ClassVar[frozenset[str]] = frozenset()
    requires: ClassVar[frozenset[str]] = frozenset()
    flags: ClassVar[frozenset[str]] = frozenset()
    references: ClassVar[tuple[str, ...]] = ()
    kernel: ClassVar[Any]

    @classmethod
    def slots(cls) -> tuple[str, ...]:
        """The slots this sub-model fills (one, or several for a composite)."""
        return (cls.slot,) if isinstance(cls.slot, str) else tuple(cls.slot)

    @classmethod
    def key(cls) -> str:
        """Registry key: ``<first slot>.<name>`` (e.g. ``normal.hertz``)."""
        return f"{cls.slots()[0]}.{cls.name}"

    @classmethod
    def pack(cls, params, mat_i, mat_j, wall: bool) -> np.ndarray:
        return np.zeros(0)

    @classmethod
    def interaction_range(cls, coeff: np.ndarray) -> float:
        """Largest separation (m, >= 0) beyond touching at which the sub-model still acts."""
        return 0.0

    @classmethod
    def timestep_hint(cls, coeff: np.ndarray, m_eff: float, r_eff: float) -> float | None:
        """A stable, accurate time step (s) for a contact of reduced mass m_eff (kg) and
        effective radius r_eff (m) under this sub-model, or None (no constraint)."""
        return None

    @classmethod
    def analytic_collision(cls, coeff: np.ndarray, m_eff: float, r_eff: float,
                           speed: float) -> dict[str, float] | None:
        """Declared head-on collision properties at approach speed ``speed`` (m/s) for this
        normal law alone: ``e_n``, ``t_c`` (s), ``delta_max`` (m), ``rtol``; None: none."""
        return None


def has_range(cls) -> bool:
    """Whether a sub-model class may act beyond touch (it defines ``interaction_range``): the
    fused cycle tests separations against the ranges only when one does."""
    return cls.interaction_range.__func__ is not SubModel.interaction_range.__func__
