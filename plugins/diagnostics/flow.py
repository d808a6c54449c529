"""Number and mass flow through an outlet line (2D) or plane (3D: the height is z; thesis:
particles counted below the outlet every 1e-3 s).

At every sample (default every 1e-3 s of simulated time) each particle that started above the
line ``y = line_y`` and is not yet counted is counted when its centre is below the line (and,
with ``x_range``, its x within the range). The flag is kept per particle in config order, so a
particle is counted once, the first time it is seen below, even if it bounces back up.
Particles that start on or below the line, and particles with both velocity components fixed,
are never counted. ``stop_when_empty`` ends the run once all countable particles are counted,
``stop_when_idle`` once none has been counted for that long (the flow stopped).

Per interval (dt_s: the time since the previous sample):

    count        particles counted at this sample (1)
    cumulative   all counted so far (1)
    rate         count / dt_s (1/s)
    mass         their mass (kg),  mass_cumulative (kg),  mass_rate = mass / dt_s (kg/s)

A particle's crossing time is the time of the sample that counted it, so t_50, t_90 and t_all
(the times by which 50 %, 90 %, all of the countable particles had crossed) are resolved to the
sampling interval. ``mean_rate`` = total / (t_last - t_first), with t_first the start of the
first interval that counted a particle and t_last the end of the last one.
"""
from __future__ import annotations

import math
from typing import Literal

import numpy as np
from granflow_plugins.diagnostics._interval import IntervalParams, ordered_x_range
from pydantic import Field, field_validator

from granflow.engine.constants import FIX_VX, FIX_VY
from granflow.plugin_api import Diagnostic, FiniteFloat

COLUMNS = ("count", "cumulative", "rate", "mass", "mass_cumulative", "mass_rate")
UNITS = {"t": "s", "count": "1", "cumulative": "1", "rate": "1/s", "mass": "kg",
         "mass_cumulative": "kg", "mass_rate": "kg/s"}
DEFAULT_EVERY = 1e-3  # s, the thesis' counting interval


class FlowParams(IntervalParams):
    kind: Literal["flow"] = "flow"
    name: str = Field("flow", min_length=1, description="name of the time series in the output "
                      "and prefix of the measured values (several flow diagnostics need "
                      "different names)", json_schema_extra={"unit": "-"})
    line_y: FiniteFloat = Field(description="height of the outlet line (2D: y; 3D: the plane z = "
                          "line_y): a particle is counted the first time its centre is below "
                          "it", json_schema_extra={"unit": "m"})
    x_range: tuple[FiniteFloat, FiniteFloat] | None = Field(
        None, description="[x_min, x_max]: only count particles whose centre is within it when "
        "found below the line (default: any x)", json_schema_extra={"unit": "m"})
    stop_when_empty: bool = Field(
        False, description="end the run once every countable particle has been counted",
        json_schema_extra={"unit": "-"})
    stop_when_idle: FiniteFloat | None = Field(
        None, gt=0, description="end the run when no particle has been counted for this long "
        "(since the last crossing, or the start): the flow has stopped, e.g. an arch formed or "
        "only stagnant particles are left (default: never)", json_schema_extra={"unit": "s"})

    _ordered = field_validator("x_range")(classmethod(lambda cls, v: ordered_x_range(v)))


class Flow(Diagnostic):
    """Particles (and mass) crossing below an outlet line, per sampling interval."""

    name = "flow"
    Params = FlowParams
    state_attrs = ("countable", "counted", "t_cross", "t_last", "rows", "stop_requested")
    examples = ({"params": {"line_y": -0.05, "every_steps": 100}},
                {"params": {"line_y": -0.05, "x_range": [0.0, 0.2], "every_steps": 50,
                            "stop_when_empty": True}})

    def __init__(self, params, sim):
        super().__init__(params, sim)
        self.interval_steps = params.steps(sim.dt, max(1, round(DEFAULT_EVERY / sim.dt)))
        n = len(sim.state.pos)
        self.axis = "z" if sim.state.pos.shape[1] == 3 else "y"  # the line's axis, for reports
        self.countable = np.zeros(n, bool)  # config order
        self.counted = np.zeros(n, bool)
        self.t_cross = np.full(n, np.nan)
        self.t_last = 0.0
        self.rows: list[list[float]] = []  # t, then COLUMNS
        self.stop_requested = False

    def start(self, sim):
        st = sim.state
        y = sim.in_config_order(st.pos[:, -1])  # the vertical axis: y in 2D, z in 3D
        fix = sim.in_config_order(st.fix)
        immobile = (fix & (FIX_VX | FIX_VY)) == (FIX_VX | FIX_VY)
        self.countable = (y > self.params.line_y) & ~immobile
        self.t_last = sim.time
        self.rows.append([sim.time, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0])

    def sample(self, sim):
        st = sim.state
        pos = sim.in_config_order(st.pos)
        new = self.countable & ~self.counted & (pos[:, -1] < self.params.line_y)
        if self.params.x_range is not None:
            lo, hi = self.params.x_range
            new &= (pos[:, 0] >= lo) & (pos[:, 0] <= hi)
        t = sim.time
        self.counted |= new
        self.t_cross[new] = t
        count = int(new.sum())
        mass = float(sim.in_config_order(st.mass)[new].sum())
        span = t - self.t_last
        prev = self.rows[-1] if self.rows else [t, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
        cumulative = prev[2] + count
        mass_cumulative = prev[5] + mass
        rate = count / span if span > 0 else 0.0
        mass_rate = mass / span if span > 0 else 0.0
        self.rows.append([t, float(count), float(cumulative), rate, mass, mass_cumulative,
                          mass_rate])
        self.t_last = t
        if self.stop_requested:
            return
        if (self.params.stop_when_empty and self.countable.any()
                and self.counted[self.countable].all()):
            self.stop_requested = True
            sim.request_stop(f"{self.params.name}: all {int(self.countable.sum())} particles "
                             f"that started above {self.axis} = {self.params.line_y:g} m have "
                             "crossed it "
                             f"(t = {t:.6g} s)")
        elif self.params.stop_when_idle is not None:
            crossed = self.t_cross[self.counted]
            last = float(crossed.max()) if len(crossed) else self.rows[0][0]
            if t - last >= self.params.stop_when_idle * (1 - 1e-12):
                self.stop_requested = True
                sim.request_stop(f"{self.params.name}: no particle crossed y = "
                                 f"{self.params.line_y:g} m for {t - last:.6g} s "
                                 f"({int(self.counted.sum())} of {int(self.countable.sum())} "
                                 f"crossed; t = {t:.6g} s)")

    # -- results --------------------------------------------------------------------------
    def _table(self) -> np.ndarray:
        return np.array(self.rows) if self.rows else np.zeros((0, 1 + len(COLUMNS)))

    def _time_of_fraction(self, frac: float) -> float:
        n = int(self.countable.sum())
        times = np.sort(self.t_cross[self.countable & self.counted])
        need = math.ceil(frac * n - 1e-9)
        if n == 0 or need > len(times):
            return math.nan
        return float(times[max(need, 1) - 1])

    def _discharge_span(self) -> tuple[float, float] | None:
        a = self._table()
        if len(a) < 2:
            return None
        hit = np.nonzero(a[1:, 1] > 0)[0] + 1
        if len(hit) == 0:
            return None
        return float(a[hit[0] - 1, 0]), float(a[hit[-1], 0])

    def write(self, sim, out):
        if out is None:
            return
        a = self._table()
        out.timeseries(self.params.name, {"t": a[:, 0], **{c: a[:, k + 1] for k, c in enumerate(COLUMNS)}},
                       units=", ".join(f"{k}: {u}" for k, u in UNITS.items()),
                       description=__doc__)

    def measured(self):
        total = float(self.counted.sum())
        mass_total = float(self.rows[-1][5]) if self.rows else 0.0
        span = self._discharge_span()
        dur = span[1] - span[0] if span else 0.0
        values = {
            "total": total,
            "mass_total": mass_total,
            "countable": float(self.countable.sum()),
            "mean_rate": total / dur if dur > 0 else math.nan,
            "mean_mass_rate": mass_total / dur if dur > 0 else math.nan,
            "t_50": self._time_of_fraction(0.5),
            "t_90": self._time_of_fraction(0.9),
            "t_all": self._time_of_fraction(1.0),
        }
        return {f"{self.params.name}.{k}": v for k, v in values.items()}

    def report(self):
        m = {k.split(".", 1)[1]: v for k, v in self.measured().items()}
        line = (f"{self.params.name}: {int(m['total'])} of {int(m['countable'])} particles "
                f"({m['mass_total']:.4g} kg) crossed {self.axis} = {self.params.line_y:g} m")
        if m["total"] > 0:
            line += f"; mean rate {m['mean_rate']:.4g} 1/s ({m['mean_mass_rate']:.4g} kg/s)"
        times = [f"{k} {m[k]:.4g} s" for k in ("t_50", "t_90", "t_all") if math.isfinite(m[k])]
        if times:
            line += "; " + ", ".join(times)
        return [line]
