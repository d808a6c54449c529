"""Servo (stress-controlled) wall, as PFC's servo: it moves along ``direction`` (into the
material) at

    v = clip(gain (stress - sigma), -max_speed, max_speed),   sigma = -(F . d) / (L depth)

with F the total force of the particles on its walls and L their length (the engine's feedback
row), so it holds the target normal stress (Pa) on a lid, e.g. a Janssen pressure on a partly
filled silo. At rest sigma equals the target exactly. In 2D a stress needs a depth: the force
per unit wall length is stress x depth (depth = 1 m: the stress is N/m of wall).

Stability: each step changes sigma by about gain k_n n_c dt / (L depth) times the error (k_n
the wall contact stiffness, n_c the number of contacts on the wall); keep that factor below
about 0.5 (PFC's rule), i.e. gain < 0.5 L depth / (k_n n_c dt).
"""
from __future__ import annotations

import math
from typing import Literal

import numpy as np
from granflow_plugins.walls._motion import (
    check_direction_and_window,
    unit_direction,
    window_jumps,
)
from numba import njit
from pydantic import Field, model_validator

from granflow.engine.layout import FB_FX, FB_FY, FB_LENGTH
from granflow.plugin_api import PluginParams, WallDriver

STRESS, DEPTH, GAIN, VMAX, DX, DY, START, STOP = range(8)


class ServoParams(PluginParams):
    kind: Literal["servo"] = "servo"
    walls: list[str] = Field(min_length=1, description="wall ids or groups moved (together)")
    stress: float = Field(ge=0, description="target normal stress on the walls (compressive)",
                          json_schema_extra={"unit": "Pa"})
    depth: float = Field(1.0, gt=0, description="out-of-plane depth the stress acts over",
                         json_schema_extra={"unit": "m"})
    direction: tuple[float, float] = Field(description="direction the wall advances into the "
                                           "material (normalised), e.g. [0, -1] for a lid")
    gain: float = Field(gt=0, description="speed per stress error (see the stability rule)",
                        json_schema_extra={"unit": "m/(s Pa)"})
    max_speed: float = Field(gt=0, description="largest wall speed",
                             json_schema_extra={"unit": "m/s"})
    start: float = Field(0.0, ge=0, description="time the servo starts", json_schema_extra={"unit": "s"})
    stop: float | None = Field(None, gt=0, description="time it stops (none: never)",
                               json_schema_extra={"unit": "s"})

    @model_validator(mode="after")
    def _checks(self):
        check_direction_and_window(self)
        return self


@njit
def velocity(t, c, fb):
    if t < c[START] or t >= c[STOP] or fb[FB_LENGTH] <= 0.0:
        return 0.0, 0.0
    normal = -(fb[FB_FX] * c[DX] + fb[FB_FY] * c[DY])
    sigma = normal / (fb[FB_LENGTH] * c[DEPTH])
    v = c[GAIN] * (c[STRESS] - sigma)
    if v > c[VMAX]:
        v = c[VMAX]
    elif v < -c[VMAX]:
        v = -c[VMAX]
    return v * c[DX], v * c[DY]


class Servo(WallDriver):
    """Walls that move to hold a target normal stress."""

    name = "servo"
    Params = ServoParams
    velocity = velocity
    feedback = True

    examples = ({"params": {"stress": 1000.0, "direction": [0.0, -1.0], "gain": 1e-4,
                            "max_speed": 0.05}},)

    @classmethod
    def velocity_jumps(cls, p: ServoParams):
        return window_jumps(p)

    @classmethod
    def pack(cls, p: ServoParams):
        dx, dy, _ = unit_direction(p)
        return np.array([p.stress, p.depth, p.gain, p.max_speed, dx, dy, p.start,
                         math.inf if p.stop is None else p.stop])
