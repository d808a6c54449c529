"""The lid of a shear tester: a servo holding a normal stress, a shear motion and a vibration,
on one wall (the engine moves a wall by one driver, so the three parts are one driver).

The wall velocity is the sum of three parts,

    v = v_servo d + v_shear s + v_peak cos(omega (t - vib_start)) e     (m/s)

* normal servo along ``direction`` d (into the material), as the ``servo`` driver:
  v_servo = clip(gain (sigma_target - sigma), -max_speed, max_speed), sigma = -(F . d)/A;
* shear along ``shear_direction`` s, per stage either at a constant speed (``mode: velocity``,
  ``value`` in m/s) or as a second servo that holds a shear stress (``mode: stress``, ``value``
  in Pa, tau = -(F . s)/A the particles' resistance to the lid's motion along s, positive while
  shearing forward), v_shear = clip(shear_gain (value - tau), -max_speed, max_speed):
  ``value: 0`` unloads the shear force after pre-shear (the Jenike procedure reverses the
  shear until the force is back to zero);
* approach: in the first stage, while sigma is below a tenth of its target, the lid advances
  at least at ``approach_speed`` (a loose packing is far below the lid; the servo alone would
  lower it at gain sigma_target, which the stability rule keeps slow; a particle stuck to the
  lid by cohesion keeps its force off zero);
* vibration along ``vibration_direction`` e from ``vibration_start`` on (omega = 2 pi
  frequency); v_peak 0 switches it off. Give the cell's base the ``sinusoidal`` driver with the
  same frequency, v_peak and start for a whole cell vibrating in phase (thesis method B).

The stages follow each other: stage k holds for t < ``until`` of stage k (s), the last one to the
end of the run; each names its normal stress target ``stress`` (Pa). Why: the thesis' shear
test is consolidation, pre-shear to steady state at sigma_pre, unloading, then shear at a lower
normal stress to failure (docs/studies/shear-cell.md); one run holds the whole procedure.
Stability rules of the two servos: as for ``servo`` (gain < 0.5 A / (k_n n_c dt), and gain c_n
n_c / A well below 1 with a contact dashpot c_n; n_c the contacts on the lid, which the
``shear_cell`` diagnostic records). Lag: the normal servo is proportional, so while the sample
dilates (or compacts) at a rate zdot the lid follows only with sigma - stress = zdot / gain
(dilation through failure: sigma above its target). Keep that lag small by a gain near the
stability rules and a slower shear where the sample dilates; the shear tester's builder does
both (granflow.studies.shear_cell.ShearCellSpec.gain, docs/studies/shear-cell.md, "The servo").
"""
from __future__ import annotations

import math
from typing import Literal

import numpy as np
from numba import njit
from pydantic import BaseModel, ConfigDict, Field, model_validator

from granflow.engine.layout import FB_FX, FB_FY, FB_FZ
from granflow.plugin_api import FiniteFloat, PluginParams, WallDriver

(GAIN, VMAX, AREA, DX, DY, DZ, SX, SY, SZ, SGAIN, OMEGA, VPEAK, EX, EY, EZ, VSTART,
 NSTAGE, APPROACH) = range(18)
HEAD = 18
T_END, STRESS, MODE, VALUE = range(4)  # per stage, from HEAD on, 4 columns each
STAGE_W = 4
MODE_VELOCITY, MODE_STRESS = 0.0, 1.0
APPROACH_UNTIL = 0.1  # approach while sigma is below this fraction of the first target

Vec = tuple[FiniteFloat, FiniteFloat] | tuple[FiniteFloat, FiniteFloat, FiniteFloat]


class Stage(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)
    until: FiniteFloat | None = Field(None, gt=0, description="time the stage ends (s; none: the "
                                      "last stage, to the end of the run)",
                                      json_schema_extra={"unit": "s"})
    stress: FiniteFloat = Field(ge=0, description="normal stress target (compressive)",
                                json_schema_extra={"unit": "Pa"})
    mode: Literal["velocity", "stress"] = Field(
        "velocity", description="velocity: shear at `value` m/s; stress: servo the shear "
        "stress to `value` Pa")
    value: FiniteFloat = Field(0.0, description="shear speed (m/s) or shear stress target (Pa)")


class ShearLidParams(PluginParams):
    kind: Literal["shear_lid"] = "shear_lid"
    walls: list[str] = Field(min_length=1, description="wall ids or groups moved (together)")
    area: FiniteFloat = Field(gt=0, description="area the stresses act on",
                              json_schema_extra={"unit": "m^2"})
    direction: Vec = Field(description="direction the lid advances into the material "
                           "(normalised; 2 components: in the x-y plane), e.g. [0, 0, -1] in 3D")
    shear_direction: Vec = Field((1.0, 0.0), description="shear direction (normalised, normal "
                                 "to `direction`)")
    gain: FiniteFloat = Field(gt=0, description="normal servo: speed per stress error",
                              json_schema_extra={"unit": "m/(s Pa)"})
    shear_gain: FiniteFloat = Field(0.0, ge=0, description="shear servo (stages in mode "
                                    "stress): speed per stress error",
                                    json_schema_extra={"unit": "m/(s Pa)"})
    max_speed: FiniteFloat = Field(gt=0, description="largest servo speed (each servo)",
                                   json_schema_extra={"unit": "m/s"})
    approach_speed: FiniteFloat = Field(0.0, ge=0, description="in the first stage, while "
                                        "sigma is below a tenth of its target, the lid "
                                        "advances at least at this speed (0: the servo's)",
                                        json_schema_extra={"unit": "m/s"})
    frequency: FiniteFloat = Field(50.0, gt=0, description="vibration frequency",
                                   json_schema_extra={"unit": "Hz"})
    v_peak: FiniteFloat = Field(0.0, ge=0, description="vibration peak velocity (0: none)",
                                json_schema_extra={"unit": "m/s"})
    vibration_direction: Vec = Field((0.0, 1.0), description="vibration direction "
                                     "(normalised)")
    vibration_start: FiniteFloat = Field(0.0, ge=0, description="time the vibration starts",
                                         json_schema_extra={"unit": "s"})
    stages: list[Stage] = Field(min_length=1, description="the procedure, in order")

    @model_validator(mode="after")
    def _checks(self):
        for name in ("direction", "shear_direction", "vibration_direction"):
            v = getattr(self, name)
            if not math.hypot(*v) > 0.0:
                raise ValueError(f"{name} must not be the zero vector (got {list(v)})")
        d, s = _unit(self.direction), _unit(self.shear_direction)
        if abs(sum(a * b for a, b in zip(d, s, strict=True))) > 1e-9:
            raise ValueError(f"shear_direction {list(self.shear_direction)} must be normal to "
                             f"direction {list(self.direction)}")
        last = 0.0
        for k, st in enumerate(self.stages):
            final = k == len(self.stages) - 1
            if st.until is None and not final:
                raise ValueError(f"stages.{k}.until: only the last stage may leave it out")
            if st.until is not None:
                if st.until <= last:
                    raise ValueError(f"stages.{k}.until ({st.until}) must be after the previous "
                                     f"stage's end ({last})")
                last = st.until
            if st.mode == "stress" and self.shear_gain == 0.0:
                raise ValueError(f"stages.{k}: mode 'stress' needs shear_gain > 0")
        return self


@njit
def _clip(v, vmax):
    return min(max(v, -vmax), vmax)


@njit
def velocity(t, c, fb):
    n = int(c[NSTAGE])
    k = 0
    while k < n - 1 and t >= c[HEAD + STAGE_W * k + T_END]:
        k += 1
    row = HEAD + STAGE_W * k
    area = c[AREA]
    normal = -(fb[FB_FX] * c[DX] + fb[FB_FY] * c[DY] + fb[FB_FZ] * c[DZ]) / area
    vn = _clip(c[GAIN] * (c[row + STRESS] - normal), c[VMAX])
    if k == 0 and normal < APPROACH_UNTIL * c[row + STRESS]:
        vn = max(vn, c[APPROACH])
    if c[row + MODE] == MODE_STRESS:
        tau = -(fb[FB_FX] * c[SX] + fb[FB_FY] * c[SY] + fb[FB_FZ] * c[SZ]) / area
        vs = _clip(c[SGAIN] * (c[row + VALUE] - tau), c[VMAX])
    else:
        vs = c[row + VALUE]
    vv = 0.0
    if t >= c[VSTART]:
        vv = c[VPEAK] * math.cos(c[OMEGA] * (t - c[VSTART]))
    return (vn * c[DX] + vs * c[SX] + vv * c[EX], vn * c[DY] + vs * c[SY] + vv * c[EY],
            vn * c[DZ] + vs * c[SZ] + vv * c[EZ])


class ShearLid(WallDriver):
    """A shear tester's lid: normal servo, staged shear (speed or stress) and vibration."""

    name = "shear_lid"
    Params = ShearLidParams
    velocity = velocity
    feedback = True

    examples = ({"params": {"area": 1e-4, "direction": [0.0, -1.0], "gain": 1e-5,
                            "shear_gain": 1e-5, "max_speed": 0.05, "v_peak": 0.01, "vibration_start": 0.01,
                            "stages": [{"until": 0.01, "stress": 1000.0},
                                       {"until": 0.02, "stress": 1000.0, "value": 0.01},
                                       {"stress": 500.0, "mode": "stress", "value": 0.0}]}},)

    @classmethod
    def velocity_jumps(cls, p: ShearLidParams):
        edges = [s.until for s in p.stages if s.until is not None]
        if p.v_peak > 0.0:
            edges.append(p.vibration_start)
        return tuple(sorted(set(edges) | {0.0}))

    @classmethod
    def stage_of(cls, p: ShearLidParams, t: float) -> int:
        """The index of the stage in force at time t (s)."""
        for k, s in enumerate(p.stages):
            if s.until is None or t < s.until:
                return k
        return len(p.stages) - 1

    @classmethod
    def pack(cls, p: ShearLidParams):
        head = [p.gain, p.max_speed, p.area, *_unit(p.direction), *_unit(p.shear_direction),
                p.shear_gain, 2.0 * math.pi * p.frequency, p.v_peak,
                *_unit(p.vibration_direction), p.vibration_start, len(p.stages),
                p.approach_speed]
        rows = []
        for s in p.stages:
            rows += [math.inf if s.until is None else s.until, s.stress,
                     MODE_STRESS if s.mode == "stress" else MODE_VELOCITY, s.value]
        return np.array(head + rows, float)



def _unit(v) -> tuple[float, float, float]:
    """A 2- or 3-vector (2: in the x-y plane), normalised, as a 3-vector."""
    v = tuple(v) + (0.0,) * (3 - len(v))
    norm = math.hypot(*v)
    return v[0] / norm, v[1] / norm, v[2] / norm
