"""The run configuration (pydantic v2), built from the plugin registry.

Plugin sections (``contact_model``, ``damping``, ``wall_drivers``, ``diagnostics``) are unions
of the installed plugins' own ``Params`` models, discriminated by ``kind``; an unknown ``kind``
is rejected with the list of installed ones. Every model forbids unknown keys. Material
properties specific to the contact law (e.g. ``kn``, ``ks`` for Hooke) sit beside the generic
ones (``density``, ``friction``) and are checked against the law's ``MaterialParams``.

This module deliberately does not use ``from __future__ import annotations``: the models are
built inside a function whose local union types the annotations must see.
"""
import math
from functools import lru_cache
from typing import Annotated, Any, Literal, Union

from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator, model_validator

from granflow.geometry.generate import GenerateSpec
from granflow.geometry.hopper import HopperGeometry
from granflow.plugin_api.registry import Registry, get_registry


class Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class Domain(Strict):
    periodic_x: tuple[float, float] | None = Field(
        None, description="periodic interval [xlo, xhi) in x (m); none: open")
    periodic_y: tuple[float, float] | None = Field(
        None, description="periodic interval [ylo, yhi) in y (m); none: open")
    sink_y: float | None = Field(
        None, description="particles whose centre falls below this height (m) are removed: "
        "frozen where they are (all velocity components fixed at 0) and out of the neighbour "
        "search, so particles that left a hopper cost nothing (flow counts still see them); "
        "their kinetic energy leaves the energy balance", json_schema_extra={"unit": "m"})

    @model_validator(mode="after")
    def _ordered(self):
        for name in ("periodic_x", "periodic_y"):
            iv = getattr(self, name)
            if iv is not None and not iv[1] > iv[0]:
                raise ValueError(f"{name}: upper bound {iv[1]} must exceed lower bound {iv[0]}")
        return self


class MassModel(Strict):
    kind: Literal["sphere", "disk"] = Field(
        "sphere", description="sphere: m = 4/3 pi R^3 rho, I = 2/5 m R^2 (PFC2D default); "
        "disk: m = pi R^2 t rho, I = 1/2 m R^2")
    thickness: float | None = Field(None, gt=0, description="disk thickness t (m), for kind disk",
                                    json_schema_extra={"unit": "m"})

    @model_validator(mode="after")
    def _thickness(self):
        if self.kind == "disk" and self.thickness is None:
            raise ValueError("mass model 'disk' needs a thickness (m)")
        if self.kind == "sphere" and self.thickness is not None:
            raise ValueError("thickness is only used by mass model 'disk'")
        return self


class Material(BaseModel):
    """Generic surface and bulk properties; the contact law's own keys are allowed here and
    validated against its MaterialParams by the run config."""

    model_config = ConfigDict(extra="allow", frozen=True)
    density: float | None = Field(None, gt=0, description="density (kg/m^3); needed by particles",
                                  json_schema_extra={"unit": "kg/m^3"})
    friction: float = Field(0.0, ge=0, description="Coulomb friction coefficient of the surface")


Fixable = Literal["vx", "vy", "spin"]


class Particle(Strict):
    x: float = Field(description="centre x (m)")
    y: float = Field(description="centre y (m)")
    radius: float = Field(gt=0, description="radius (m)", json_schema_extra={"unit": "m"})
    material: str = Field(description="name of a material")
    vx: float = Field(0.0, description="initial x velocity (m/s)")
    vy: float = Field(0.0, description="initial y velocity (m/s)")
    spin: float = Field(0.0, description="initial angular velocity (rad/s, counter-clockwise)")
    fix: list[Fixable] = Field(default_factory=list,
                               description="velocity components held at their initial value")


class Wall(Strict):
    id: str = Field(min_length=1, description="unique wall id (a polyline of n points makes "
                    "n-1 segments sharing it)")
    points: list[tuple[float, float]] = Field(min_length=2, description="polyline vertices (m)")
    material: str = Field(description="name of a material")
    groups: list[str] = Field(default_factory=list, description="group names (drivers, events "
                              "and diagnostics may name a group instead of listing wall ids)")
    velocity: tuple[float, float] = Field((0.0, 0.0), description="constant velocity (m/s)")
    remove_at: float | None = Field(None, ge=0, description="time the wall is removed (s)")

    @model_validator(mode="after")
    def _segments(self):
        for k, (a, b) in enumerate(zip(self.points[:-1], self.points[1:], strict=True)):
            if math.hypot(b[0] - a[0], b[1] - a[1]) == 0.0:
                raise ValueError(f"segment {k} of wall '{self.id}' has zero length")
        return self


class Integration(Strict):
    dt: float | Literal["auto"] = Field("auto", description="time step (s), or auto: "
                                        "safety * t_crit with t_crit = sqrt(m_min / k_particle)")
    safety: float = Field(0.5, gt=0, le=1, description="safety factor on t_crit for dt: auto")
    duration: float | None = Field(None, gt=0, description="simulated time (s)")
    steps: int | None = Field(None, gt=0, description="number of steps (instead of duration)")
    skin: float | None = Field(None, gt=0, description="Verlet skin (m); default 0.2 * r_min")

    @field_validator("dt")
    @classmethod
    def _positive(cls, dt):
        if isinstance(dt, float) and not dt > 0:
            raise ValueError(f"dt must be > 0 s or 'auto' (got {dt})")
        return dt

    @model_validator(mode="after")
    def _length(self):
        if (self.duration is None) == (self.steps is None):
            raise ValueError("give exactly one of integration.duration or integration.steps")
        return self


class Output(Strict):
    path: str | None = Field(None, description="HDF5 output file (the CLI's -o overrides it)")
    progress_every: float = Field(1.0, gt=0, description="progress report interval (s of wall time)")
    checkpoint_every: float | None = Field(
        600.0, gt=0, description="wall-clock seconds between checkpoints (written beside the "
        "output as <output stem>.checkpoint.h5, and always at the end and on Ctrl-C); none: only "
        "at the end and on Ctrl-C", json_schema_extra={"unit": "s"})


class StartFrom(Strict):
    """Start from the state saved by another run (e.g. a filled and settled hopper): particles
    with their contacts and contact history, and the walls' positions. Everything else comes
    from this config; particles' materials are matched by name."""

    checkpoint: str = Field(description="checkpoint file (<output stem>.checkpoint.h5 of a run)")
    time: Literal["reset", "continue"] = Field(
        "reset", description="reset: this run starts at t = 0 (events and drivers count from "
        "there); continue: the saved time carries on")


class Event(Strict):
    """Something that happens at a given time (wall drivers have their own start and stop)."""

    at: float = Field(ge=0, description="time (s)", json_schema_extra={"unit": "s"})
    remove: list[str] = Field(min_length=1, description="wall ids or groups removed at that time")


class Check(Strict):
    label: str = Field(description="what is checked, printed beside the result")
    measured: str = Field(description="name of a measured quantity (see granflow run's report)")
    expected: str = Field(description="expression giving the expected value; may use config "
                          "values (materials.ball.friction, particles[0].vx, ...), derived values "
                          "(derived.mass[0], derived.duration, derived.dt) and granflow.analysis."
                          "analytic functions")
    rtol: float = Field(0.0, ge=0, description="relative tolerance")
    atol: float = Field(0.0, ge=0, description="absolute tolerance")


PARTICLE_SOURCES = ("particles", "generate", "start_from")


def particle_source_problem(present: list[str]) -> str | None:
    """The error for a config that does not give exactly one particle source, else None."""
    if len(present) == 1:
        return None
    return ("particles: give exactly one of particles (a list), generate or start_from "
            f"(got: {', '.join(present) or 'none'})")


def _union(classes: list[type]):
    if not classes:
        return None
    if len(classes) == 1:
        return classes[0]
    return Annotated[Union[tuple(classes)], Field(discriminator="kind")]  # noqa: UP007


def clear_cache() -> None:
    _build.cache_clear()


def config_model(registry: Registry | None = None) -> type[BaseModel]:
    """The RunConfig model for the given (default: discovered) registry."""
    return _build(registry or get_registry())


@lru_cache(maxsize=8)
def _build(registry: Registry) -> type[BaseModel]:
    contact = _union([c.Params for c in registry.plugins["contact_model"].values()])
    damping = _union([c.Params for c in registry.plugins["damping"].values()])
    drivers = _union([c.Params for c in registry.plugins["wall_driver"].values()])
    diags = _union([c.Params for c in registry.plugins["diagnostic"].values()])
    if contact is None:
        raise RuntimeError("no contact-model plugin is installed; see `granflow plugins`")
    Any_ = Any  # noqa: N806 - stands in for empty plugin kinds
    damping_t = list[damping] if damping is not None else list[Any_]
    drivers_t = list[drivers] if drivers is not None else list[Any_]
    diags_t = list[diags] if diags is not None else list[Any_]

    class RunConfig(Strict):
        """One experiment: bodies, walls, the contact law and plugins, integration, output."""

        schema_version: Literal[1] = 1
        title: str = ""
        dimension: Literal[2] = Field(2, description="2: disks (3D spheres are planned)")
        domain: Domain = Domain()
        gravity: tuple[float, float] = Field((0.0, 0.0), description="gravity (m/s^2)")
        mass_model: MassModel = MassModel()
        materials: dict[str, Material] = Field(min_length=1)
        geometry: HopperGeometry | None = Field(
            None, description="a parametric geometry whose walls are added to `walls`")
        particles: list[Particle] = Field(default_factory=list,
                                          description="particles given one by one")
        generate: GenerateSpec | None = Field(
            None, description="particles generated in a region at a target porosity")
        start_from: StartFrom | None = Field(None, description="particles from a saved state")
        walls: list[Wall] = Field(default_factory=list)
        events: list[Event] = Field(default_factory=list)
        contact_model: contact
        damping: damping_t = Field(default_factory=list)
        wall_drivers: drivers_t = Field(default_factory=list)
        diagnostics: diags_t = Field(default_factory=list)
        integration: Integration
        output: Output = Output()
        threads: int | None = Field(None, gt=0, description="numba threads (default: all cores)")
        checks: list[Check] = Field(default_factory=list)

        def all_walls(self) -> list[Wall]:
            """The geometry builder's walls, then the config's own."""
            built = [Wall(**w) for w in self.geometry.walls()] if self.geometry else []
            return built + list(self.walls)

        def wall_groups(self) -> dict[str, list[str]]:
            """Wall ids by group name."""
            out: dict[str, list[str]] = {}
            for w in self.all_walls():
                for g in w.groups:
                    out.setdefault(g, []).append(w.id)
            return out

        def resolve_walls(self, names: list[str]) -> list[str]:
            """Wall ids for a list of wall ids and group names (ValueError if unknown); a
            group may carry the name of one of its walls, and then means the whole group."""
            ids = [w.id for w in self.all_walls()]
            groups = self.wall_groups()
            out: list[str] = []
            for n in names:
                found = groups.get(n) or ([n] if n in ids else None)
                if found is None:
                    raise ValueError(f"unknown wall or group '{n}' (walls: "
                                     f"{', '.join(ids) or 'none'}; groups: "
                                     f"{', '.join(sorted(groups)) or 'none'})")
                out += [w for w in found if w not in out]
            return out

        @model_validator(mode="after")
        def _cross_references(self):
            law = registry.get("contact_model", self.contact_model.kind)
            problems: list[str] = []
            source = particle_source_problem([k for k in PARTICLE_SOURCES if getattr(self, k)])
            if source:
                problems.append(source)
            if self.generate is not None:
                g = self.generate
                if g.material not in self.materials:
                    problems.append(f"generate.material: unknown material '{g.material}' "
                                    f"(defined: {', '.join(sorted(self.materials))})")
                regions = self.geometry.regions() if self.geometry else {}
                for where, r in [("region", g.region)] + [(f"exclude.{k}", e)
                                                         for k, e in enumerate(g.exclude)]:
                    if isinstance(r, str) and r not in regions:
                        problems.append(f"generate.{where}: unknown region '{r}' (the geometry "
                                        f"defines: {', '.join(regions) or 'none'}; or give "
                                        "polygon points)")
            for name, mat in self.materials.items():
                try:
                    law.MaterialParams.model_validate(mat.model_extra or {})
                except ValidationError as exc:
                    for e in exc.errors():
                        loc = ".".join(str(p) for p in ("materials", name, *e["loc"]))
                        allowed = ", ".join(["density", "friction", *law.MaterialParams.model_fields])
                        got = "" if e["type"] == "missing" else f" (got {e.get('input')!r})"
                        hint = f"; allowed keys: {allowed}" if e["type"] == "extra_forbidden" else ""
                        msg = "unknown key" if e["type"] == "extra_forbidden" else e["msg"] + got
                        problems.append(f"{loc}: {msg} [contact model '{law.name}']{hint}")
            mats = sorted(self.materials)
            for k, p in enumerate(self.particles):
                if p.material not in self.materials:
                    problems.append(f"particles.{k}.material: unknown material '{p.material}' "
                                    f"(defined: {', '.join(mats)})")
                elif self.materials[p.material].density is None:
                    problems.append(f"materials.{p.material}.density: required, particle {k} "
                                    "uses this material")
            ids = set()
            n_built = len(self.geometry.walls()) if self.geometry else 0
            for k, w in enumerate(self.all_walls()):
                where = f"walls.{k - n_built}" if k >= n_built else f"geometry (wall '{w.id}')"
                if w.material not in self.materials:
                    problems.append(f"{where}.material: unknown material '{w.material}' "
                                    f"(defined: {', '.join(mats)})")
                if w.id in ids:
                    problems.append(f"{where}.id: duplicate wall id '{w.id}'")
                ids.add(w.id)
            groups = self.wall_groups()
            for g, members in groups.items():
                if g in ids and g not in members:
                    problems.append(f"wall group '{g}' has the name of wall '{g}', which is not "
                                    "in it; rename one")
            driven: dict[str, int] = {}
            for k, d in enumerate(self.wall_drivers):
                try:
                    resolved = self.resolve_walls(d.walls)
                except ValueError as exc:
                    problems.append(f"wall_drivers.{k}.walls: {exc}")
                    continue
                for wid in resolved:
                    if wid in driven:
                        problems.append(f"wall_drivers.{k}.walls: wall '{wid}' is already driven "
                                        f"by wall_drivers.{driven[wid]}")
                    driven[wid] = k
            for k, e in enumerate(self.events):
                try:
                    self.resolve_walls(e.remove)
                except ValueError as exc:
                    problems.append(f"events.{k}.remove: {exc}")
            if self.mass_model.kind == "disk" and self.dimension != 2:
                problems.append("mass_model.kind: 'disk' only exists in 2D")
            if problems:
                raise ValueError("\n".join(problems))
            return self

    return RunConfig
