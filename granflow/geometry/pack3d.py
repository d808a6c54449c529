"""Random loose packings of spheres in a box or a cylinder (3D), for pours that then settle.

Random sequential addition: radii are drawn from the distribution, largest first, and each
sphere is placed at a uniformly random position inside the region where it overlaps no sphere
placed before (a cell grid makes each test local). Such packings reach solid fractions of
about 0.3 quickly; a denser bed comes from letting them settle under gravity (the thesis' and
PFC's "generate, then cycle"). Reproducible from the seed. Units: m.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, model_validator

from granflow.geometry.generate import GenerationError, RadiusDistribution
from granflow.numbers import FiniteFloat, Integer

Vec3 = tuple[FiniteFloat, FiniteFloat, FiniteFloat]


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)


class BoxRegion(_Strict):
    kind: Literal["box"] = "box"
    lo: Vec3 = Field(description="lower corner (m)")
    hi: Vec3 = Field(description="upper corner (m)")

    @model_validator(mode="after")
    def _ordered(self):
        if not all(h > lo for lo, h in zip(self.lo, self.hi, strict=True)):
            raise ValueError(f"box: hi {list(self.hi)} must exceed lo {list(self.lo)} in x, y and z")
        return self

    def volume(self) -> float:
        return math.prod(h - lo for lo, h in zip(self.lo, self.hi, strict=True))


class CylinderRegion(_Strict):
    kind: Literal["cylinder"] = "cylinder"
    base: Vec3 = Field(description="centre of the bottom face (m); the axis is along z")
    radius: FiniteFloat = Field(gt=0, description="radius (m)", json_schema_extra={"unit": "m"})
    height: FiniteFloat = Field(gt=0, description="height (m)", json_schema_extra={"unit": "m"})

    def volume(self) -> float:
        return math.pi * self.radius**2 * self.height


class PackSpec(_Strict):
    """Spheres placed at random, without overlaps, in a box or a vertical cylinder."""

    region: BoxRegion | CylinderRegion = Field(discriminator="kind",
                                               description="where the spheres go")
    radius: RadiusDistribution = Field(description="distribution of the radii")
    count: Integer | None = Field(None, gt=0, description="number of spheres; none: from "
                              "solid_fraction")
    solid_fraction: FiniteFloat = Field(0.25, gt=0, le=0.35, description="target solid fraction "
                                  "when count is not given (random addition jams near 0.38)")
    seed: Integer = Field(0, ge=0, description="random seed (radii and positions)")
    material: str = Field(min_length=1, description="name of a material")
    velocity: Vec3 = Field((0.0, 0.0, 0.0), description="initial velocity of every sphere (m/s)")
    max_attempts: Integer = Field(5000, gt=0, description="placement attempts per sphere")


@dataclass(frozen=True, eq=False)
class PackResult:
    pos: np.ndarray  # (N, 3) m
    rad: np.ndarray  # (N,) m
    solid_fraction: float
    attempts: int

    def summary(self) -> str:
        return (f"{len(self.rad)} spheres packed at random, solid fraction "
                f"{self.solid_fraction:.3f} ({self.attempts} trial positions)")


def _sample(region, rng, r):
    if isinstance(region, BoxRegion):
        lo = np.add(region.lo, r)
        hi = np.subtract(region.hi, r)
        return rng.uniform(lo, hi)
    rr = region.radius - r
    while True:
        x, y = rng.uniform(-rr, rr, 2)
        if x * x + y * y <= rr * rr:
            break
    z = rng.uniform(region.base[2] + r, region.base[2] + region.height - r)
    return np.array([region.base[0] + x, region.base[1] + y, z])


def planned_count(spec: PackSpec) -> int:
    """The number of spheres ``pack(spec)`` places (cheap: nothing is placed): ``count``, or
    the solid fraction's worth of the region's volume at the radius distribution's mean r^3."""
    if spec.count is not None:
        return spec.count
    mean_r3 = np.mean(spec.radius.draw(np.random.default_rng(spec.seed + 1), 20000) ** 3)
    return int(spec.solid_fraction * spec.region.volume() / (4.0 / 3.0 * math.pi * mean_r3))


def pack(spec: PackSpec) -> PackResult:
    """Place the spheres; GenerationError if one cannot be placed in max_attempts."""
    rng = np.random.default_rng(spec.seed)
    volume = spec.region.volume()
    count = planned_count(spec)
    radii = np.sort(spec.radius.draw(rng, count))[::-1]
    r_max = float(radii[0])
    if isinstance(spec.region, BoxRegion):
        room = min(h - lo for lo, h in zip(spec.region.lo, spec.region.hi, strict=True))
    else:
        room = min(2 * spec.region.radius, spec.region.height)
    if 2 * r_max >= room:
        raise GenerationError(f"pack: the largest sphere (radius {r_max:.4g} m) does not fit in "
                              "the region")
    h = 2.0 * r_max
    grid: dict[tuple[int, int, int], list[int]] = {}
    pos = np.zeros((count, 3))
    tries = 0
    for k, r in enumerate(radii):
        for _attempt in range(spec.max_attempts):
            tries += 1
            p = _sample(spec.region, rng, r)
            c = tuple(np.floor(p / h).astype(int))
            near = [j for dx in (-1, 0, 1) for dy in (-1, 0, 1) for dz in (-1, 0, 1)
                    for j in grid.get((c[0] + dx, c[1] + dy, c[2] + dz), ())]
            if near:
                d = np.linalg.norm(pos[near] - p, axis=1)
                if np.any(d < radii[near] + r):
                    continue
            pos[k] = p
            grid.setdefault(c, []).append(k)
            break
        else:
            raise GenerationError(
                f"pack: sphere {k} of {count} (radius {r:.4g} m) found no free place in "
                f"{spec.max_attempts} attempts; ask for fewer spheres or a lower solid_fraction")
    order = np.lexsort((pos[:, 0], pos[:, 1], pos[:, 2]))
    solid = float(np.sum(4.0 / 3.0 * math.pi * radii**3) / volume)
    return PackResult(pos=pos[order], rad=radii[order].copy(), solid_fraction=solid, attempts=tries)
