"""Time series of named quantities at an interval (like PFC's ``history``).

Quantities: ``particle.<index>.<x|y|vx|vy|spin|fx|fy|torque>`` (3D also ``z|vz|fz``),
``wall.<id>.<x|y|vx|vy>`` (first point and velocity (m, m/s) of the wall's first segment, or
in the slot engine of its first primitive: a plane's or triangle's first point, a cylinder's,
annulus' or cone's axis point; the slot engine also has ``z|vz`` and ``fx|fy|fz``, the
particles' force on all the wall's primitives (N)), ``kinetic_energy``, ``contacts`` (active
ball-ball contacts), ``wall_contacts``. Velocities are the half-step values of the
leapfrog scheme (PFC reports the same).
"""
from __future__ import annotations

from typing import Literal

import numpy as np
from granflow_plugins.diagnostics._interval import IntervalParams
from pydantic import Field, field_validator

from granflow.engine.constants import I_NCONTACTS, I_NWCONTACTS
from granflow.plugin_api import Diagnostic

_PARTICLE = {"x": ("pos", 0), "y": ("pos", 1), "vx": ("vel", 0), "vy": ("vel", 1),
             "spin": ("omg", None), "fx": ("frc", 0), "fy": ("frc", 1), "torque": ("trq", None),
             "z": ("pos", 2), "vz": ("vel", 2), "fz": ("frc", 2)}  # z, vz, fz: 3D
# the slot engine's walls (bundle W): geometry row's first point, velocity, force on the wall
_SLOT_WALL = {"x": ("geo", 0), "y": ("geo", 1), "z": ("geo", 2), "vx": ("vel", 0),
              "vy": ("vel", 1), "vz": ("vel", 2), "fx": ("frc", 0), "fy": ("frc", 1),
              "fz": ("frc", 2)}
_GLOBAL = ("kinetic_energy", "contacts", "wall_contacts")


class TimeSeriesParams(IntervalParams):
    kind: Literal["timeseries"] = "timeseries"
    name: str = Field("history", description="dataset name in the output")
    quantities: list[str] = Field(min_length=1, description="quantities to record (see docs)")

    @field_validator("quantities")
    @classmethod
    def _known(cls, qs):
        for q in qs:
            parts = q.split(".")
            ok = (q in _GLOBAL
                  or (len(parts) == 3 and parts[0] == "particle" and parts[1].isdigit()
                      and parts[2] in _PARTICLE)
                  or (len(parts) == 3 and parts[0] == "wall" and parts[2] in _SLOT_WALL))
            if not ok:
                raise ValueError(
                    f"unknown quantity '{q}'; allowed: {', '.join(_GLOBAL)}, "
                    f"particle.<index>.<{'|'.join(_PARTICLE)}>, wall.<id>.<{'|'.join(_SLOT_WALL)}>")
        return qs


class TimeSeries(Diagnostic):
    """Record chosen quantities every interval."""

    name = "timeseries"
    Params = TimeSeriesParams
    state_attrs = ("t", "rows")
    examples = ({"params": {"every_steps": 7,
                            "quantities": ["kinetic_energy", "contacts", "particle.0.x"]}},)

    def __init__(self, params, sim):
        super().__init__(params, sim)
        self.interval_steps = params.steps(sim.dt, max(1, sim.n_steps // 1000))
        self.getters = [self._getter(q, sim) for q in params.quantities]
        self.t: list[float] = []
        self.rows: list[list[float]] = []

    @staticmethod
    def _getter(q, sim):
        parts = q.split(".")
        st = sim.state
        if q == "kinetic_energy":
            return sim.kinetic_energy
        if q == "contacts":
            return lambda: float(st.sim_i[I_NCONTACTS])
        if q == "wall_contacts":
            return lambda: float(st.sim_i[I_NWCONTACTS])
        if parts[0] == "particle":
            idx = int(parts[1])
            if idx >= len(st.pos):
                raise ValueError(f"timeseries quantity '{q}': particle index {idx} out of range "
                                 f"(0..{len(st.pos) - 1})")
            arr, col = _PARTICLE[parts[2]]
            width = getattr(st, arr).shape[1] if getattr(st, arr).ndim > 1 else 1
            if (col or 0) >= width or col is None and width > 1:
                raise ValueError(f"timeseries quantity '{q}': not defined in this run's "
                                 f"dimension (particle '{arr}' has {width} component(s))")
            if col is None and getattr(st, arr).ndim > 1:
                col = 0  # the slot engine's 2D spin and torque: arrays of one column
            if col is None:
                return lambda: float(getattr(st, arr)[sim.slot(idx)])
            return lambda: float(getattr(st, arr)[sim.slot(idx), col])
        wid = parts[1]
        return TimeSeries._slot_wall_getter(q, sim, wid, parts[2])

    @staticmethod
    def _slot_wall_getter(q, sim, wid, what):
        if wid not in sim.wall_ids:
            raise ValueError(f"timeseries quantity '{q}': unknown wall '{wid}' (walls: "
                             f"{', '.join(dict.fromkeys(sim.wall_ids)) or 'none'})")
        rows = [k for k, own in enumerate(sim.wall_ids) if own == wid]
        arr, col = _SLOT_WALL[what]
        if col >= sim.state.dim:
            raise ValueError(f"timeseries quantity '{q}': not defined in 2D")
        st = sim.state
        if arr == "frc":  # summed over the wall's primitives (a polyline's segments, a mesh)
            return lambda: float(sum(st.W.frc[k, col] for k in rows))
        return lambda: float(getattr(st.W, arr)[rows[0], col])

    def start(self, sim):
        self.sample(sim)

    def sample(self, sim):
        self.t.append(sim.time)
        self.rows.append([g() for g in self.getters])

    def write(self, sim, out):
        if out is not None:
            a = np.array(self.rows, float).reshape(len(self.rows), len(self.getters))
            out.timeseries(self.params.name, {"t": np.array(self.t),
                           **{q: a[:, k] for k, q in enumerate(self.params.quantities)}},
                           units="SI", description=__doc__)

    def measured(self):
        if not self.rows:
            return {}
        return {f"{self.params.name}.{q}": v
                for q, v in zip(self.params.quantities, self.rows[-1], strict=True)}
