"""The run configuration (pydantic v2), built from the plugin registry.

Plugin sections (``contact_model``, ``damping``, ``wall_drivers``, ``diagnostics``) are unions
of the installed plugins' own ``Params`` models, discriminated by ``kind``; an unknown ``kind``
is rejected with the list of installed ones. Every model forbids unknown keys. Material
properties specific to the contact law (e.g. ``kn``, ``ks`` for Hooke) sit beside the generic
ones (``density``, ``friction``) and are checked against the law's ``MaterialParams``.

This module deliberately does not use ``from __future__ import annotations``: the models are
built inside a function whose local union types the annotations must see.
"""
import difflib
import math
from functools import lru_cache
from typing import Annotated, Any, Literal, Union

from pydantic import (
    BaseModel,
    ConfigDict,
    Field,
    PrivateAttr,
    ValidationError,
    field_validator,
    model_validator,
)

from granflow.geometry.generate import GenerateSpec
from granflow.geometry.mesh import mesh_triangles
from granflow.geometry.pack3d import PackSpec
from granflow.numbers import INTEGER_GUARD, FiniteFloat, Integer
from granflow.plugin_api.registry import Registry, get_registry, on_registry_change
from granflow.studies.hopper import HopperGeometry


class Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)


class Domain(Strict):
    periodic_x: tuple[FiniteFloat, FiniteFloat] | None = Field(
        None, description="periodic interval [xlo, xhi) in x (m); none: open")
    periodic_y: tuple[FiniteFloat, FiniteFloat] | None = Field(
        None, description="periodic interval [ylo, yhi) in y (m); none: open")
    periodic_z: tuple[FiniteFloat, FiniteFloat] | None = Field(
        None, description="periodic interval [zlo, zhi) in z (m; 3D only); none: open")
    sink_y: FiniteFloat | None = Field(
        None, description="particles whose centre falls below this height (m) are removed: "
        "frozen where they are (all velocity components fixed at 0) and out of the neighbour "
        "search, so particles that left a hopper cost nothing (flow counts still see them); "
        "their kinetic energy leaves the energy balance", json_schema_extra={"unit": "m"})
    sink_z: FiniteFloat | None = Field(
        None, description="3D: particles whose centre falls below this height (m) are removed "
        "(as sink_y in 2D)", json_schema_extra={"unit": "m"})

    @property
    def sink(self) -> float | None:
        """The sink height along the last axis (y in 2D, z in 3D), or None."""
        return self.sink_z if self.sink_z is not None else self.sink_y

    @model_validator(mode="after")
    def _ordered(self):
        for name in ("periodic_x", "periodic_y", "periodic_z"):
            iv = getattr(self, name)
            if iv is not None and not iv[1] > iv[0]:
                raise ValueError(f"{name}: upper bound {iv[1]} must exceed lower bound {iv[0]}")
        return self


class MassModel(Strict):
    kind: Literal["sphere", "disk"] = Field(
        "sphere", description="sphere: m = 4/3 pi R^3 rho, I = 2/5 m R^2 (PFC2D default); "
        "disk: m = pi R^2 t rho, I = 1/2 m R^2")
    thickness: FiniteFloat | None = Field(None, gt=0, description="disk thickness t (m), for kind disk",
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

    model_config = ConfigDict(extra="allow", frozen=True, allow_inf_nan=False)
    density: FiniteFloat | None = Field(None, gt=0, description="density (kg/m^3); needed by particles",
                                  json_schema_extra={"unit": "kg/m^3"})
    friction: FiniteFloat = Field(0.0, ge=0, description="Coulomb friction coefficient of the surface")


Fixable = Literal["vx", "vy", "vz", "spin"]
Vec3 = tuple[FiniteFloat, FiniteFloat, FiniteFloat]


class Particle(Strict):
    x: FiniteFloat = Field(description="centre x (m)")
    y: FiniteFloat = Field(description="centre y (m)")
    z: FiniteFloat = Field(0.0, description="centre z (m; 3D)")
    radius: FiniteFloat = Field(gt=0, description="radius (m)", json_schema_extra={"unit": "m"})
    material: str = Field(description="name of a material")
    vx: FiniteFloat = Field(0.0, description="initial x velocity (m/s)")
    vy: FiniteFloat = Field(0.0, description="initial y velocity (m/s)")
    vz: FiniteFloat = Field(0.0, description="initial z velocity (m/s; 3D)")
    spin: FiniteFloat | Vec3 = Field(0.0, description="initial angular velocity (rad/s): 2D a number "
                               "(counter-clockwise), 3D a vector [wx, wy, wz]")
    fix: list[Fixable] = Field(default_factory=list,
                               description="velocity components held at their initial value")


class Plane(Strict):
    point: Vec3 = Field(description="a point of the plane (m)")
    normal: Vec3 = Field(description="normal towards the particles' side (normalised)")


class Cylinder(Strict):
    point: Vec3 = Field(description="a point of the axis (m): the middle of a finite cylinder")
    axis: Vec3 = Field(description="axis direction (normalised)")
    radius: FiniteFloat = Field(gt=0, description="radius (m)", json_schema_extra={"unit": "m"})
    length: FiniteFloat | None = Field(None, gt=0, description="length along the axis (m); none: "
                                 "infinite", json_schema_extra={"unit": "m"})


class Annulus(Strict):
    centre: Vec3 = Field(description="centre (m)")
    normal: Vec3 = Field(description="normal (normalised; the annulus is two-sided)")
    inner_radius: FiniteFloat = Field(0.0, ge=0, description="radius of the hole (m): an orifice",
                                json_schema_extra={"unit": "m"})
    outer_radius: FiniteFloat = Field(gt=0, description="outer radius (m)",
                                json_schema_extra={"unit": "m"})


class Cone(Strict):
    point: Vec3 = Field(description="the centre of one end of the axis (m)")
    axis: Vec3 = Field(description="axis direction from that end to the other (normalised)")
    length: FiniteFloat = Field(gt=0, description="length along the axis (m)",
                          json_schema_extra={"unit": "m"})
    radius_start: FiniteFloat = Field(ge=0, description="radius at `point` (m; 0: an apex)",
                                json_schema_extra={"unit": "m"})
    radius_end: FiniteFloat = Field(ge=0, description="radius at the other end (m)",
                              json_schema_extra={"unit": "m"})

    @model_validator(mode="after")
    def _not_a_line(self):
        if self.radius_start == 0.0 and self.radius_end == 0.0:
            raise ValueError("a cone needs a non-zero radius at one end at least")
        return self


class Mesh(Strict):
    file: str = Field(description="a triangle mesh (STL, ASCII or binary; any format trimesh "
                      "reads); a relative path is taken from the config file's folder")
    scale: FiniteFloat = Field(1.0, gt=0, description="factor applied to the file's coordinates "
                         "(e.g. 0.001 for a mesh in mm)")
    offset: Vec3 = Field((0.0, 0.0, 0.0), description="added after scaling (m)")


WALL_SHAPES = ("points", "plane", "triangle", "cylinder", "annulus", "cone", "mesh")


class Wall(Strict):
    id: str = Field(min_length=1, description="unique wall id (a polyline of n points makes "
                    "n-1 segments sharing it)")
    points: list[tuple[FiniteFloat, FiniteFloat]] | None = Field(
        None, min_length=2, description="2D: polyline vertices (m)")
    plane: Plane | None = Field(None, description="3D: an infinite plane, one-sided")
    triangle: tuple[Vec3, Vec3, Vec3] | None = Field(None, description="3D: a triangle (m)")
    cylinder: Cylinder | None = Field(None, description="3D: a cylinder surface (two-sided)")
    annulus: Annulus | None = Field(None, description="3D: a flat ring or disk (two-sided), "
                                    "e.g. a silo floor with an orifice")
    cone: Cone | None = Field(None, description="3D: a truncated cone surface (two-sided), "
                              "e.g. a hopper")
    mesh: Mesh | None = Field(None, description="3D: the triangles of a mesh file, moving "
                              "together (two-sided)")
    material: str = Field(description="name of a material")
    groups: list[str] = Field(default_factory=list, description="group names (drivers, events "
                              "and diagnostics may name a group instead of listing wall ids)")
    velocity: tuple[FiniteFloat, FiniteFloat] | Vec3 = Field((0.0, 0.0), description="constant velocity "
                                                 "(m/s; 3 components in 3D)")
    remove_at: FiniteFloat | None = Field(None, ge=0, description="time the wall is removed (s)")

    @model_validator(mode="after")
    def _segments(self):
        given = [k for k in WALL_SHAPES if getattr(self, k) is not None]
        if len(given) != 1:
            raise ValueError(f"wall '{self.id}': give exactly one shape of {', '.join(WALL_SHAPES)}"
                             f" (got: {', '.join(given) or 'none'})")
        if self.annulus is not None and not self.annulus.outer_radius > self.annulus.inner_radius:
            raise ValueError(f"wall '{self.id}': annulus outer_radius must exceed inner_radius")
        for name in ("plane", "cylinder", "annulus", "cone"):
            shape = getattr(self, name)
            vec = getattr(shape, "normal" if name in ("plane", "annulus") else "axis", None)
            if vec is not None and not 0.0 < math.hypot(*vec) < math.inf:
                raise ValueError(f"wall '{self.id}': the {name}'s direction must be a finite, "
                                 f"non-zero vector (got {list(vec)})")
        if self.triangle is not None:
            a, b, c = (tuple(v) for v in self.triangle)
            e1 = [b[k] - a[k] for k in range(3)]
            e2 = [c[k] - a[k] for k in range(3)]
            cross = (e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2],
                     e1[0] * e2[1] - e1[1] * e2[0])
            if math.hypot(*cross) == 0.0:
                raise ValueError(f"wall '{self.id}': the triangle is degenerate (zero area)")
        for k, (a, b) in enumerate(zip((self.points or [])[:-1], (self.points or [])[1:],
                                       strict=True)):
            if math.hypot(b[0] - a[0], b[1] - a[1]) == 0.0:
                raise ValueError(f"segment {k} of wall '{self.id}' has zero length")
        return self


class Integration(Strict):
    dt: FiniteFloat | Literal["auto"] = Field("auto", description="time step (s), or auto: "
                                        "safety * t_crit with t_crit = sqrt(m_min / k_particle)")
    safety: FiniteFloat = Field(0.5, gt=0, le=1, description="safety factor on t_crit for dt: auto")
    duration: FiniteFloat | None = Field(None, gt=0, description="simulated time (s)")
    steps: Integer | None = Field(None, gt=0, description="number of steps (instead of duration)")
    skin: FiniteFloat | None = Field(None, gt=0, description="Verlet skin (m); default 0.2 * r_min")
    allow_unstable_dt: bool = Field(False, description="run a fixed dt above the stability "
                                    "limit instead of refusing it (docs/reliability.md)")
    particle_stiffness: dict[str, Annotated[FiniteFloat, Field(gt=0)]] | None = Field(
        None, description="per material, the particle stiffness k (N/m) of PFC's t_crit = min "
        "over particles of sqrt(m / k): dt: auto is then safety * t_crit (the whole-law rule, "
        "written by the short form's preset) instead of the sub-models' time-step hints")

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
    path: str | None = Field(None, description="HDF5 output file, relative to this config "
                             "file's folder (the CLI's -o overrides it)")
    progress_every: FiniteFloat = Field(1.0, gt=0, description="progress report interval (s of wall time)")
    checkpoint_every: FiniteFloat | None = Field(
        300.0, gt=0, description="wall-clock seconds between checkpoints (written beside the "
        "output as <output stem>.checkpoint.h5, and always at the end and on Ctrl-C); none: only "
        "at the end and on Ctrl-C", json_schema_extra={"unit": "s"})


class StartFrom(Strict):
    """Start from the state saved by another run (e.g. a filled and settled hopper): particles
    with their contacts and contact history, and the walls' positions. Everything else comes
    from this config; particles' materials are matched by name."""

    checkpoint: str = Field(description="checkpoint file (<output stem>.checkpoint.h5 of a "
                            "run), relative to this config file's folder")
    time: Literal["reset", "continue"] = Field(
        "reset", description="reset: this run starts at t = 0 (events and drivers count from "
        "there); continue: the saved time carries on")


class Event(Strict):
    """Something that happens at a given time (wall drivers have their own start and stop)."""

    at: FiniteFloat = Field(ge=0, description="time (s)", json_schema_extra={"unit": "s"})
    remove: list[str] = Field(min_length=1, description="wall ids or groups removed at that time")


class Check(Strict):
    label: str = Field(description="what is checked, printed beside the result")
    measured: str = Field(description="name of a measured quantity (see granflow run's report)")
    expected: str = Field(description="expression giving the expected value; may use config "
                          "values (materials.ball.friction, particles[0].vx, ...), derived values "
                          "(derived.mass[0], derived.duration, derived.dt) and granflow.analysis."
                          "analytic functions")
    rtol: FiniteFloat = Field(0.0, ge=0, description="relative tolerance")
    atol: FiniteFloat = Field(0.0, ge=0, description="absolute tolerance")


def did_you_mean(word: str, choices: list[str]) -> str:
    """``" (did you mean 'x'?)"`` for the choices close to a misspelled word, else ``""``."""
    close = difflib.get_close_matches(str(word), list(choices), n=2, cutoff=0.6)
    return f" (did you mean {' or '.join(repr(c) for c in close)}?)" if close else ""


def material_problem(name: str, e: dict, allowed: list[str], label: str) -> str:
    """One line for an error of a contact law's MaterialParams in ``materials.<name>``."""
    loc = ".".join(str(p) for p in ("materials", name, *e["loc"]))
    if e["type"] == "extra_forbidden":
        return (f"{loc}: unknown key [{label}]{did_you_mean(e['loc'][-1], allowed)}; allowed "
                f"keys: {', '.join(allowed)}")
    if e["msg"].startswith("Value error, "):
        return f"{loc}: {e['msg'].removeprefix('Value error, ')} [{label}]"
    got = "" if e["type"] == "missing" else f" (got {e.get('input')!r})"
    hint = "; allowed: a finite number" if e["type"] == "finite_number" else ""
    return f"{loc}: {e['msg']}{got}{hint} [{label}]"


PARTICLE_SOURCES = ("particles", "generate", "pack", "start_from")


def particle_source_problem(present: list[str]) -> str | None:
    """The error for a config that does not give exactly one particle source, else None."""
    if len(present) == 1:
        return None
    return ("particles: give exactly one of particles (a list), generate (2D), pack (3D) or "
            f"start_from (got: {', '.join(present) or 'none'})")


def _union(classes: list[type]):
    if not classes:
        return None
    if len(classes) == 1:
        return classes[0]
    return Annotated[Union[tuple(classes)], Field(discriminator="kind")]  # noqa: UP007


@on_registry_change
def clear_cache() -> None:
    """Forget the config models built so far (called when the process-wide registry changes)."""
    _build.cache_clear()


def config_model(registry: Registry | None = None) -> type[BaseModel]:
    """The RunConfig model for the given (default: discovered) registry."""
    return _build(registry or get_registry())


@lru_cache(maxsize=8)
def _build(registry: Registry) -> type[BaseModel]:
    law_union = _union([c.Params for c in registry.plugins["contact_model"].values()])
    slots = _contact_spec(registry)
    damping = _union([c.Params for c in registry.plugins["damping"].values()])
    drivers = _union([c.Params for c in registry.plugins["wall_driver"].values()])
    diags = _union([c.Params for c in registry.plugins["diagnostic"].values()])
    if law_union is None and slots is None:
        raise RuntimeError("no contact-model plugin is installed; see `granflow plugins`")
    Any_ = Any  # noqa: N806 - stands in for empty plugin kinds
    damping_t = list[damping] if damping is not None else list[Any_]
    drivers_t = list[drivers] if drivers is not None else list[Any_]
    diags_t = list[diags] if diags is not None else list[Any_]

    class RunConfig(Strict):
        """One experiment: bodies, walls, the contact law and plugins, integration, output."""

        schema_version: Annotated[Literal[1], INTEGER_GUARD] = 1  # not `true` (== 1)
        title: str = ""
        dimension: Literal[2, 3] = Field(2, description="2: disks in the x-y plane; 3: spheres")
        domain: Domain = Domain()
        gravity: tuple[FiniteFloat, FiniteFloat] | Vec3 = Field(
            (0.0, 0.0), description="gravity (m/s^2): 2 components in 2D, 3 in 3D")
        mass_model: MassModel = MassModel()
        materials: dict[str, Material] = Field(min_length=1)
        geometry: HopperGeometry | None = Field(
            None, description="a parametric geometry whose walls are added to `walls`")
        particles: list[Particle] = Field(default_factory=list,
                                          description="particles given one by one")
        generate: GenerateSpec | None = Field(
            None, description="particles generated in a region at a target porosity")
        pack: PackSpec | None = Field(
            None, description="3D: spheres placed at random in a box or cylinder")
        start_from: StartFrom | None = Field(None, description="particles from a saved state")
        walls: list[Wall] = Field(default_factory=list)
        events: list[Event] = Field(default_factory=list)
        contact_model: law_union | None = Field(
            None, description="a whole contact law (2D engine); or give `contact` (sub-model "
            "slots, 2D and 3D)")
        contact: slots | None = Field(
            None, description="the contact law as sub-model slots: normal, damping, tangential, "
            "rolling, twisting (the slot engine, 2D and 3D)")
        damping: damping_t = Field(default_factory=list)
        wall_drivers: drivers_t = Field(default_factory=list)
        diagnostics: diags_t = Field(default_factory=list)
        integration: Integration
        output: Output = Output()
        threads: Integer | None = Field(None, gt=0, description="numba threads (default: all cores)")
        checks: list[Check] = Field(default_factory=list)

        # a config written with the short form `contact_model:` and run as slots keeps the
        # config as written here (check expressions read it; loader.validate)
        _written_as: Any = PrivateAttr(None)

        def as_written(self):
            """The config as the user wrote it: the whole-law form of a config translated
            into slots by the ``contact_model`` preset, else this config."""
            return self._written_as if self._written_as is not None else self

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
            problems: list[str] = []
            if (self.contact_model is None) == (self.contact is None):
                raise ValueError("give exactly one of contact_model (a whole law, 2D) or contact "
                                 "(sub-model slots, 2D and 3D)")
            if self.contact is not None:
                problems += _slot_problems(self, registry)
                if problems:
                    raise ValueError("\n".join(problems))
                return self
            if self.dimension == 3:
                raise ValueError("dimension 3 needs the contact law as sub-model slots "
                                 "(`contact: {normal: ..., tangential: ...}`)")
            law = registry.get("contact_model", self.contact_model.kind)
            source = particle_source_problem([k for k in PARTICLE_SOURCES if getattr(self, k)])
            if source:
                problems.append(source)
            problems += _generate_problems(self)
            problems += _dimension_problems(self)
            for name, mat in self.materials.items():
                try:
                    law.MaterialParams.model_validate(mat.model_extra or {})
                except ValidationError as exc:
                    allowed = ["density", "friction", *law.MaterialParams.model_fields]
                    problems += [material_problem(name, e, allowed, f"contact model '{law.name}'")
                                 for e in exc.errors()]
            mats = sorted(self.materials)
            for k, p in enumerate(self.particles):
                if p.material not in self.materials:
                    problems.append(f"particles.{k}.material: unknown material '{p.material}'"
                                    f"{did_you_mean(p.material, mats)} (defined: {', '.join(mats)})")
                elif self.materials[p.material].density is None:
                    problems.append(f"materials.{p.material}.density: required, particle {k} "
                                    "uses this material")
            problems += _wall_problems(self) + driver_dimension_problems(self)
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


def _generate_problems(cfg) -> list[str]:
    """generate (2D): its material and the geometry regions it names."""
    g = cfg.generate
    if g is None:
        return []
    problems = []
    if g.material not in cfg.materials:
        problems.append(f"generate.material: unknown material '{g.material}'"
                        f"{did_you_mean(g.material, list(cfg.materials))} "
                        f"(defined: {', '.join(sorted(cfg.materials))})")
    regions = cfg.geometry.regions() if cfg.geometry else {}
    for where, r in [("region", g.region)] + [(f"exclude.{k}", e)
                                             for k, e in enumerate(g.exclude)]:
        if isinstance(r, str) and r not in regions:
            problems.append(f"generate.{where}: unknown region '{r}' (the geometry "
                            f"defines: {', '.join(regions) or 'none'}; or give "
                            "polygon points)")
    return problems


def _wall_problems(cfg) -> list[str]:
    """Every wall (a geometry builder's, then the config's own): its material, unique ids,
    groups not named like a wall outside them, each wall driven by one driver at most."""
    problems = []
    mats = sorted(cfg.materials)
    ids = set()
    n_built = len(cfg.geometry.walls()) if cfg.geometry else 0
    for k, w in enumerate(cfg.all_walls()):
        where = f"walls.{k - n_built}" if k >= n_built else f"geometry (wall '{w.id}')"
        if w.material not in cfg.materials:
            problems.append(f"{where}.material: unknown material '{w.material}'"
                            f"{did_you_mean(w.material, mats)} (defined: {', '.join(mats)})")
        if w.id in ids:
            problems.append(f"{where}.id: duplicate wall id '{w.id}'")
        ids.add(w.id)
    for g, members in cfg.wall_groups().items():
        if g in ids and g not in members:
            problems.append(f"wall group '{g}' has the name of wall '{g}', which is not "
                            "in it; rename one")
    driven: dict[str, int] = {}
    for k, d in enumerate(cfg.wall_drivers):
        try:
            resolved = cfg.resolve_walls(d.walls)
        except ValueError as exc:
            problems.append(f"wall_drivers.{k}.walls: {exc}")
            continue
        for wid in resolved:
            if wid in driven:
                problems.append(f"wall_drivers.{k}.walls: wall '{wid}' is already driven "
                                f"by wall_drivers.{driven[wid]}")
            driven[wid] = k
    return problems


class _SlotOptions(Strict):
    """Engine-level options of a contact law given as slots (the slots' own parameters are in
    their sections)."""

    fn_crit: Literal["total", "elastic", "total_positive"] = Field(
        "total", description="the normal force the Coulomb-type limits use: total (|elastic + "
        "damping|, LAMMPS), elastic (max(spring, 0), PFC) or total_positive (max(elastic + "
        "damping, 0): PFC with its Coulomb limit on the total force); a normal slot may set "
        "its own")
    lever_arm: Literal["radius", "contact_point"] = Field(
        "radius", description="distance from a centre to the contact point used for contact "
        "velocities and torques: radius (R, PFC and the thesis) or contact_point (R - delta/2, "
        "LAMMPS GRANULAR)")
    friction_rule: Literal["min", "harmonic", "geometric"] = Field(
        "min", description="how two surfaces' friction coefficients combine; PFC uses the "
        "minimum")


def _contact_spec(registry: Registry):
    """The ``contact:`` model (one optional section per slot) for the installed sub-models;
    None if no sub-model is installed."""
    from pydantic import create_model

    from granflow.abi import SLOTS

    subs = list(registry.plugins.get("submodel", {}).values())
    if not subs:
        return None
    fields: dict[str, Any] = {}
    for slot in SLOTS:
        classes = [c.Params for c in subs if c.slots()[0] == slot]
        if not classes:
            continue
        required = slot in ("normal",)
        fields[slot] = ((_union(classes) if required else _union(classes) | None),
                        Field(... if required else None,
                              description=f"the {slot} sub-model (kind: "
                              f"{', '.join(sorted(c.name for c in subs if c.slots()[0] == slot))})"))
    return create_model("ContactSlots", __base__=_SlotOptions, **fields)


def _slot_problems(cfg, registry: Registry) -> list[str]:
    """Cross-checks of a config whose law is given as slots."""
    from granflow.abi import SLOTS

    problems: list[str] = []
    spec = cfg.contact
    chosen: dict[str, type] = {}
    for slot in SLOTS:
        p = getattr(spec, slot, None)
        if p is None:
            continue
        cls = registry.get("submodel", f"{slot}.{p.kind}")
        for s in cls.slots():
            if s in chosen and s != slot:
                problems.append(f"contact.{s}: filled by the composite '{cls.name}' of "
                                f"contact.{slot}; leave it out")
            chosen[s] = cls
    if "tangential" not in chosen:
        problems.append("contact.tangential: required (e.g. {kind: linear_history})")
    if "twisting" in chosen and cfg.dimension == 2:
        problems.append("contact.twisting: twisting resistance exists only in 3D")
    provides = set().union(*[c.provides for c in chosen.values()])
    for slot, cls in chosen.items():
        missing = set(cls.requires) - provides - {"contact_radius"}
        if missing:
            problems.append(f"contact.{slot}: '{cls.name}' needs {', '.join(sorted(missing))}, "
                            "which no chosen sub-model provides")
    keys: dict[str, type] = {}
    for cls in dict.fromkeys(chosen.values()):
        if cls.MaterialParams is not None:
            for k in cls.MaterialParams.model_fields:
                keys[k] = cls
    allowed = ", ".join(["density", "friction", *keys])
    for name, mat in cfg.materials.items():
        extra = mat.model_extra or {}
        for k in extra:
            if k not in keys:
                problems.append(f"materials.{name}.{k}: unknown key for the chosen sub-models"
                                f"{did_you_mean(k, ['density', 'friction', *keys])}; allowed "
                                f"keys: {allowed}")
        for cls in dict.fromkeys(chosen.values()):
            mp = cls.MaterialParams
            if mp is None:
                continue
            try:
                mp.model_validate({k: v for k, v in extra.items() if k in mp.model_fields})
            except ValidationError as exc:
                label = f"{'/'.join(cls.slots())} sub-model '{cls.name}'"
                problems += [material_problem(name, e, [], label) for e in exc.errors()]
    mats = sorted(cfg.materials)
    for k, p in enumerate(cfg.particles):
        if p.material not in cfg.materials:
            problems.append(f"particles.{k}.material: unknown material '{p.material}'"
                            f"{did_you_mean(p.material, mats)} (defined: {', '.join(mats)})")
        elif cfg.materials[p.material].density is None:
            problems.append(f"materials.{p.material}.density: required, particle {k} uses it")
    problems += _wall_problems(cfg)
    source = particle_source_problem([k for k in PARTICLE_SOURCES if getattr(cfg, k)])
    if source:
        problems.append(source)
    if cfg.dimension != 2:
        if cfg.generate is not None:
            problems.append("generate: 2D only (in 3D use pack)")
        if cfg.geometry is not None:
            problems.append(f"geometry: the '{cfg.geometry.kind}' builder makes 2D walls; in "
                            "3D give the walls (plane, cylinder, annulus, cone, mesh, ...)")
    else:
        problems += _generate_problems(cfg)
    if cfg.pack is not None:
        if cfg.dimension != 3:
            problems.append("pack: 3D only (in 2D use generate)")
        if cfg.pack.material not in cfg.materials:
            problems.append(f"pack.material: unknown material '{cfg.pack.material}'"
                            f"{did_you_mean(cfg.pack.material, list(cfg.materials))} "
                            f"(defined: {', '.join(sorted(cfg.materials))})")
        elif cfg.materials[cfg.pack.material].density is None:
            problems.append(f"materials.{cfg.pack.material}.density: required, pack uses it")
    shapes = {w.id: w for w in cfg.walls}
    for k, d in enumerate(cfg.wall_drivers):
        cls = registry.get("wall_driver", d.kind)
        if not getattr(cls, "feedback", False) or getattr(d, "area", None) is not None:
            continue
        try:
            driven = cfg.resolve_walls(d.walls)
        except ValueError:
            continue  # reported with the driver's walls
        unbounded = [w for w in driven if w in shapes and (
            shapes[w].plane is not None
            or shapes[w].cylinder is not None and shapes[w].cylinder.length is None)]
        if unbounded:
            problems.append(f"wall_drivers.{k}.area: required: '{d.kind}' divides the force on "
                            f"its walls by their area, and {', '.join(unbounded)} (a plane or "
                            "an infinite cylinder) has none")
    if len(cfg.wall_drivers) > MAX_SLOT_DRIVERS:
        problems.append(f"wall_drivers: at most {MAX_SLOT_DRIVERS} drivers with `contact` slots "
                        f"(got {len(cfg.wall_drivers)})")
    for k, d in enumerate(cfg.damping):
        cls = registry.get("damping", d.kind)
        if cls.scope != "particle":
            problems.append(f"damping.{k}: '{d.kind}' is a contact dashpot of the whole-law "
                            "engine; with slots put the dashpot in contact.damping (e.g. "
                            "{kind: viscous, beta_n: 0.3})")
    for k, e in enumerate(cfg.events):
        try:
            cfg.resolve_walls(e.remove)
        except ValueError as exc:
            problems.append(f"events.{k}.remove: {exc}")
    problems += _dimension_problems(cfg) + driver_dimension_problems(cfg)
    return problems


def driver_dimension_problems(cfg) -> list[str]:
    """Wall drivers given a z component in a 2D run."""
    problems = []
    for k, d in enumerate(cfg.wall_drivers):
        for name in ("direction", "velocity"):
            vec = getattr(d, name, None)
            if cfg.dimension == 2 and vec is not None and len(vec) == 3 and vec[2]:
                problems.append(f"wall_drivers.{k}.{name}: a z component in a 2D run "
                                f"(got {list(vec)}); give two components")
    return problems


MAX_SLOT_DRIVERS = 4  # driver places in a fused cycle (granflow.engine.fuse)


def _dimension_problems(cfg) -> list[str]:
    """What in a config does not fit its dimension."""
    problems: list[str] = []
    dim = cfg.dimension
    if len(cfg.gravity) != dim:
        problems.append(f"gravity: {dim} components in {dim}D (got {len(cfg.gravity)})")
    if dim == 2:
        if cfg.domain.periodic_z is not None:
            problems.append("domain.periodic_z: only in 3D")
        if cfg.domain.sink_z is not None:
            problems.append("domain.sink_z: only in 3D (2D: sink_y)")
    else:
        if cfg.domain.sink_y is not None:
            problems.append("domain.sink_y: 2D only; in 3D use sink_z (removal below a height "
                            "in z)")
        if cfg.mass_model.kind == "disk":
            problems.append("mass_model.kind: 'disk' only exists in 2D")
    for k, p in enumerate(cfg.particles):
        if dim == 2:
            if p.z != 0.0 or p.vz != 0.0:
                problems.append(f"particles.{k}: z and vz exist only in 3D")
            if isinstance(p.spin, tuple):
                problems.append(f"particles.{k}.spin: a number (rad/s about z) in 2D")
            if "vz" in p.fix:
                problems.append(f"particles.{k}.fix: 'vz' exists only in 3D")
        elif not isinstance(p.spin, tuple) and p.spin != 0.0:
            problems.append(f"particles.{k}.spin: a vector [wx, wy, wz] in 3D")
    for k, w in enumerate(cfg.walls):
        if dim == 2 and w.points is None:
            problems.append(f"walls.{k} ('{w.id}'): 2D walls are polylines (points)")
        if dim == 3 and w.points is not None:
            problems.append(f"walls.{k} ('{w.id}'): points (polylines) are 2D walls; in 3D use "
                            "plane, triangle, cylinder, annulus, cone or mesh")
        if w.mesh is not None and dim == 3:
            try:
                mesh_triangles(w.mesh)
            except ValueError as exc:
                problems.append(f"walls.{k}.mesh.file: {exc}")
        if len(w.velocity) != dim and any(w.velocity):
            problems.append(f"walls.{k}.velocity: {dim} components in {dim}D")
    return problems
