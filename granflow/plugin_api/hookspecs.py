"""pluggy hook specifications of granflow (project name ``"granflow"``).

Hooks run at Python level when the registry is built, never per contact or per step: a plugin
hands the engine njit-compiled functions, and the engine fuses them into one kernel.

A plugin is any module or object exposing ``@hookimpl`` functions, published through the
``granflow`` entry-point group (the built-in plugins in ``plugins/`` are published the same way).
"""
from __future__ import annotations

import pluggy

PROJECT = "granflow"
ENTRY_POINT_GROUP = "granflow"

hookspec = pluggy.HookspecMarker(PROJECT)
hookimpl = pluggy.HookimplMarker(PROJECT)


class GranflowSpec:
    """The hooks a granflow plugin may implement (each returns a list of plugin classes)."""

    @hookspec
    def granflow_contact_models(self) -> list[type]:
        """Contact-model classes (subclasses of :class:`granflow.plugin_api.ContactModel`)."""

    @hookspec
    def granflow_damping_schemes(self) -> list[type]:
        """Damping schemes: contact dashpots or per-particle (body) damping."""

    @hookspec
    def granflow_wall_drivers(self) -> list[type]:
        """Prescribed wall kinematics (subclasses of :class:`granflow.plugin_api.WallDriver`)."""

    @hookspec
    def granflow_diagnostics(self) -> list[type]:
        """Observers that record quantities during a run (:class:`granflow.plugin_api.Diagnostic`)."""

    @hookspec
    def granflow_submodels(self) -> list[type]:
        """Contact sub-models, one slot each (:class:`granflow.plugin_api.SubModel`)."""
