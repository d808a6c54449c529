"""Base classes of the four plugin kinds, and the contract each one states.

Every plugin class declares ``name`` (the ``kind`` tag used in configs), a pydantic ``Params``
model (its own parameter schema: units in ``json_schema_extra={"unit": ...}``, bounds as
pydantic constraints) and, for the kinds that run inside the cycle, module-level
``@njit`` functions with the fixed signatures below. The engine imports those functions by
module and name into one generated kernel per combination, so they must be plain module-level
numba dispatchers, never closures. Use ``@njit`` *without* ``cache=True``: the fused kernel is
cached on disk under a hash of every plugin package's sources, whereas numba's own per-function
cache does not notice edits to helpers in other files and would link stale machine code.

Sign conventions (2D, SI units): the unit normal n points from particle j (or the wall) to
particle i; the overlap is ``delta = R_i + R_j - |r_i - r_j|`` (m) and ``ddelta = d(delta)/dt``
(m/s, > 0 while approaching); the tangent is t = (-n_y, n_x) and ``vt`` is the tangential
contact velocity of i relative to j (m/s, Eq. 4.49 of the thesis). A positive normal force
pushes the particles apart; the tangential force acts on i along +t. Full statement of the
conventions: docs/physics.md.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from granflow.numbers import FiniteFloat


class PluginParams(BaseModel):
    """Base of every plugin's parameter model: strict (unknown keys rejected) and frozen."""

    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)


class Conformance:
    """Optional declarations read by the conformance suite (``granflow.testing``), shared by
    all plugin kinds. Nothing here is used by the engine.

    ``examples``: parameter sets the suite runs the plugin with, each a dict. Contact models:
    ``{"params": {...model-wide options...}, "materials": [{...MaterialParams...}, {...}]}``
    (two different materials make the label-swap checks meaningful) and optionally
    ``"radius"`` (m), ``"density"`` (kg/m^3), ``"speed"`` (m/s), ``"friction"`` to set the
    scale of the test collisions; the other kinds: ``{"params": {...}}``. Without examples the
    suite derives one from the schema (defaults, then typical values by unit).
    ``conformance_xfail``: ``{check id: reason}`` for checks the plugin knowingly fails; they
    are reported as expected failures (and flagged when they unexpectedly pass).
    """

    examples: ClassVar[tuple[dict, ...]] = ()
    conformance_xfail: ClassVar[dict[str, str]] = {}


class ContactModelParams(PluginParams):
    """Model-wide options shared by all contact models (the per-material values live in
    ``materials`` and are checked against the model's ``MaterialParams``)."""

    friction_rule: Literal["min", "harmonic", "geometric"] = Field(
        "min",
        description="How two surfaces' friction coefficients combine; PFC uses the minimum.",
    )
    rolling_friction: FiniteFloat = Field(
        0.0, ge=0, description="rolling-resistance coefficient mu_r (0: off). The engine adds "
        "an elastic-plastic rolling torque (Ai et al. 2011): M_r += -k_r (w_i - w_j) dt, "
        "|M_r| <= mu_r R_r f_n, k_r = 2.25 k_n mu_r^2 R_r^2, R_r the reduced radius",
        json_schema_extra={"unit": "1"})


@dataclass(frozen=True)
class HistoryField:
    """One float64 column of per-contact history owned by a contact model.

    ``initial`` is the value of a fresh contact; the engine resets the column to it when the
    contact ends, so a new contact between the same pair starts clean. In 2D all history is
    stored in the contact's local frame (normal, tangent), so it is frame-consistent by
    construction; ``kind`` says what it holds ("scalar" or "tangential": a tangential force
    component, which 3D will store as a vector rotated with the contact frame).
    """

    name: str
    description: str
    unit: str
    initial: float = 0.0
    kind: Literal["scalar", "tangential"] = "scalar"


class ContactModel(Conformance):
    """A contact law: normal force, tangential force and their stiffnesses.

    Required njit functions (module level, attributes of the class):

    ``normal_force(delta, ddelta, r_eff, m_eff, c, h) -> (fn, kn, ks, fn_friction, energy)``
        ``fn`` elastic normal force (N, may be < 0 only within the declared interaction range);
        ``kn`` current normal contact stiffness (N/m, used by dashpots and time-step
        estimates); ``ks`` tangential contact stiffness (N/m); ``fn_friction`` the normal force
        the Coulomb limit is taken of (N); ``energy`` elastic energy stored in the normal
        spring (J). ``r_eff = R_i R_j/(R_i+R_j)`` (ball-wall: ``R_i``) in m, ``m_eff`` reduced
        mass (kg), ``c`` this material pair's packed coefficients, ``h`` the contact's history
        row (writable; the model owns its columns).

    ``tangential_force(vt, dt, ks, mu, fn_friction, fn_damp, ft_damp, c, h)
    -> (ft, ft_damp, energy, slip)``
        ``ft`` elastic tangential force (N), ``ft_damp`` the tangential dashpot force the model
        lets act (N; e.g. PFC switches it off while sliding), ``energy`` elastic energy of the
        shear spring (J), ``slip`` energy dissipated by sliding in this step (J, >= 0).
    """

    kind: ClassVar[str] = "contact_model"
    name: ClassVar[str]
    Params: ClassVar[type[ContactModelParams]]
    MaterialParams: ClassVar[type[BaseModel]]
    history: ClassVar[tuple[HistoryField, ...]] = ()
    elastic: ClassVar[bool] = False  # True: conserves energy without damping
    cohesive: ClassVar[bool] = False  # True: may pull (fn < 0) within its interaction range
    normal_force: ClassVar[Any]
    tangential_force: ClassVar[Any]

    @classmethod
    def pack(cls, params, mat_i, mat_j, wall: bool) -> np.ndarray:
        """Coefficient vector (float64, same length for every pair) for a pair of materials;
        ``wall`` is True for a ball-wall pair (``mat_j`` is then the wall's material)."""
        raise NotImplementedError

    @classmethod
    def interaction_range(cls, coeff: np.ndarray) -> float:
        """Largest separation (m, >= 0) beyond touching at which the model still acts."""
        return 0.0

    @classmethod
    def particle_stiffness(cls, material) -> float:
        """The particle stiffness (N/m) that PFC's t_crit = sqrt(m_min / k) uses."""
        raise NotImplementedError

    @classmethod
    def linear_stiffness(cls, coeff: np.ndarray) -> tuple[float, float] | None:
        """(kn, ks) contact stiffnesses if the law is linear, else None (used for the
        pre-run table of expected restitution and contact time)."""
        return None

    @classmethod
    def analytic_collision(cls, coeff: np.ndarray, m_eff: float, r_eff: float,
                           speed: float) -> dict[str, float] | None:
        """Declared analytic properties of a head-on, frictionless collision under this law
        alone (no damping) at approach speed ``speed`` (m/s), for reduced mass ``m_eff`` (kg)
        and effective radius ``r_eff`` (m): any of ``"e_n"`` (normal restitution, velocities
        taken outside the interaction range), ``"t_c"`` (time with overlap > 0, s),
        ``"delta_max"`` (largest overlap, m), and ``"rtol"`` (tolerance, default 0.01).
        None: nothing declared (the conformance suite then derives e_n, t_c and delta_max for
        elastic linear laws from ``linear_stiffness``)."""
        return None


class DampingScheme(Conformance):
    """Energy dissipation. ``scope`` is "contact" (a dashpot, evaluated per contact after the
    normal force) or "particle" (a body damping on each particle's resultant force).

    contact: ``dashpot(fn, ddelta, vt, kn, ks, m_eff, c) -> (fn_damp, ft_damp)`` with ``fn``
    the elastic normal force so far (N), returning the normal and tangential damping forces (N).

    particle: ``damp(f, v, c) -> f_damp``: per particle and per component (x, y, rotation),
    ``f`` the resultant force or moment, ``v`` the current (half-step) velocity or spin;
    returns the damping force or moment that is added to ``f``.
    """

    kind: ClassVar[str] = "damping"
    name: ClassVar[str]
    Params: ClassVar[type[PluginParams]]
    scope: ClassVar[Literal["contact", "particle"]]
    dashpot: ClassVar[Any] = None
    damp: ClassVar[Any] = None

    @classmethod
    def pack(cls, params) -> np.ndarray:
        raise NotImplementedError

    @classmethod
    def linear_collision(cls, params, kn: float, m_eff: float) -> dict[str, float] | None:
        """Analytic central collision of a linear spring kn (N/m) and reduced mass m_eff (kg)
        under this scheme alone: {"e_n": ..., "t_c": ...}, or None if unknown."""
        return None


class WallDriver(Conformance):
    """Prescribed wall motion: ``velocity(t, c) -> (vx, vy)`` or ``(vx, vy, vz)`` (m/s) at time
    t (s). A 2D run takes the first two components; in 3D a 2-tuple moves the wall in the x-y
    plane. ``displacement`` (optional) returns as many components as ``velocity``.

    ``Params`` must have a ``walls`` field: the wall ids or wall groups the driver moves (all
    their segments move together). A driver with ``feedback = True`` (e.g. a servo holding a
    stress) is called as ``velocity(t, c, fb)`` where ``fb`` is its row of the engine's feedback
    array at the latest force evaluation: ``fb[FB_FX], fb[FB_FY]`` the total force of the
    particles on its walls (N), ``fb[FB_LENGTH]`` their total length (m), ``fb[FB_CONTACTS]``
    the number of particle contacts on them (``granflow.engine.layout``).
    """

    kind: ClassVar[str] = "wall_driver"
    name: ClassVar[str]
    Params: ClassVar[type[PluginParams]]
    velocity: ClassVar[Any]
    feedback: ClassVar[bool] = False

    @classmethod
    def pack(cls, params) -> np.ndarray:
        raise NotImplementedError

    @classmethod
    def displacement(cls, params, t: float) -> tuple[float, float] | None:
        """Optional declared formula: the wall's displacement (m) at time t (s) from its
        position at t = 0, i.e. the integral of ``velocity`` (checked by the conformance suite
        against the velocity and against a run). None: not declared."""
        return None

    @classmethod
    def velocity_jumps(cls, params) -> tuple[float, ...] | None:
        """Optional: the times (s) at which the velocity may jump; everywhere else it claims
        to be continuous (checked by the conformance suite). None: no claim made."""
        return None


class DiagnosticError(RuntimeError):
    """A diagnostic failed during a run (e.g. a user's hook raised); the message names the
    diagnostic and the simulated time. ``granflow run`` reports it without a traceback (exit
    code 3) and keeps the output and the last checkpoint."""


class Diagnostic(Conformance):
    """An observer, called at Python level between kernel chunks (never inside the cycle).

    ``requires`` lists engine capabilities compiled into the kernel for it: "energy" (energy
    bookkeeping every step), "contact_events" (contact creation/deletion records) and
    "contact_forces" (each contact's force kept for ``sim.contact_network()``); a diagnostic
    whose needs depend on its parameters overrides ``capabilities(params)``.
    The engine calls ``start`` once, ``sample`` every ``interval_steps`` steps (when it is not
    None), ``on_events`` with each drained batch of contact events, ``write`` with the output
    writer at each checkpoint (what was gathered so far), then ``finish`` at the end.
    ``measured`` gives named scalars for config checks, ``report`` text lines.

    ``state_attrs`` names the instance attributes that hold what the diagnostic has gathered
    (plain data: lists, tuples, dicts, numbers, strings, numpy arrays; see
    ``granflow.io.plain``). A checkpoint saves exactly these (through ``save_state``) and a
    resumed run restores them (``restore_state``) instead of calling ``start`` again, so a
    diagnostic must keep no other state. One holding an object of its own overrides the two
    to convert it to plain data and back: checkpoints store no pickles, so loading one cannot
    run code. A diagnostic may end the run early with ``sim.request_stop(reason)``.
    """

    kind: ClassVar[str] = "diagnostic"
    name: ClassVar[str]
    Params: ClassVar[type[PluginParams]]
    requires: ClassVar[frozenset[str]] = frozenset()
    state_attrs: ClassVar[tuple[str, ...]] = ()

    @classmethod
    def capabilities(cls, params) -> frozenset[str]:
        """The engine capabilities this diagnostic needs with these parameters (default:
        ``requires``)."""
        return frozenset(cls.requires)

    def __init__(self, params, sim) -> None:
        self.params = params
        self.interval_steps: int | None = None

    def start(self, sim) -> None:
        pass

    def sample(self, sim) -> None:
        pass

    def on_events(self, sim, events: np.ndarray) -> None:
        pass

    def write(self, sim, out) -> None:
        """Write what has been gathered so far (time series, tables) to ``out``. Called at
        every checkpoint, so that a run killed later keeps them, and by ``finish`` at the end;
        the runner removes the previous partial datasets before each call, so it may simply
        write everything again. ``out`` may be None (a run without an output file)."""

    def finish(self, sim, out) -> None:
        """The end of the run: by default ``write``; a diagnostic with closing work (an
        animation, a user's on_finish) does it here."""
        self.write(sim, out)

    def measured(self) -> dict[str, float]:
        return {}

    @classmethod
    def measured_prefix(cls, params) -> str | None:
        """The first dotted part of every name ``measured`` gives (``flow.total``: ``flow``),
        so that config checks and sweep outputs naming a quantity no diagnostic of the run
        measures are refused before the run. Default: the ``name`` parameter if the plugin
        has one, else the plugin's name. Return None to leave the names unchecked."""
        name = getattr(params, "name", None)
        return name if isinstance(name, str) else cls.name

    def report(self) -> list[str]:
        return []

    def save_state(self) -> dict:
        """What a checkpoint stores: ``state_attrs`` by name, as plain data."""
        return {n: getattr(self, n) for n in self.state_attrs}

    def restore_state(self, state: dict) -> None:
        """Take back what ``save_state`` gave (a resumed run)."""
        for k, v in state.items():
            setattr(self, k, v)
