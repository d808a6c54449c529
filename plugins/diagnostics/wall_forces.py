"""Resultant force exerted by the particles on walls (or wall groups), like a load cell.

For each name in ``walls`` (a wall id or a wall group), at every sample:

    <name>.fx, <name>.fy   sum over the name's segments (3D: primitives) of the force BY the
    (3D: <name>.fz)        particles ON them at the last force evaluation (N; contact spring
                           + dashpot forces, the reaction of the forces on the particles)
    <name>.f               the magnitude of that sum (N)

A disk of mass m resting on a floor under gravity g gives floor.fy = -m g. The time column is
the time of that force evaluation (the sample's time minus one dt). Default interval: n_steps /
1000.
"""
from __future__ import annotations

from typing import Literal

import numpy as np
from granflow_plugins.diagnostics._interval import IntervalParams
from pydantic import Field

from granflow.plugin_api import Diagnostic

PARTS = {2: ("fx", "fy", "f"), 3: ("fx", "fy", "fz", "f")}


def resolve_segments(sim, name: str, who: str) -> np.ndarray:
    """Segment indices of a wall id or group; ValueError naming the diagnostic otherwise."""
    try:
        return np.asarray(sim.segments_of(name), np.int64)
    except ValueError as exc:
        raise ValueError(f"{who}: {exc}") from None


class WallForcesParams(IntervalParams):
    kind: Literal["wall_forces"] = "wall_forces"
    walls: list[str] = Field(min_length=1, description="wall ids or wall groups whose summed "
                             "force is recorded", json_schema_extra={"unit": "-"})


class WallForces(Diagnostic):
    """Summed force of the particles on chosen walls, every interval."""

    name = "wall_forces"
    Params = WallForcesParams
    state_attrs = ("t", "rows")
    examples = ({"params": {"walls": ["floor"], "every_steps": 50}},
                {"params": {"walls": ["floor", "moving"], "every_steps": 100}})

    def __init__(self, params, sim):
        super().__init__(params, sim)
        self.interval_steps = params.steps(sim.dt, max(1, sim.n_steps // 1000))
        if len(set(params.walls)) != len(params.walls):
            raise ValueError(f"wall_forces: walls {params.walls}: a name is given twice")
        self.segments = [resolve_segments(sim, w, "wall_forces: walls")
                         for w in params.walls]
        self.dim = sim.state.pos.shape[1]
        self.t: list[float] = []
        self.rows: list[list[float]] = []

    def columns(self) -> list[str]:
        return [f"{w}.{p}" for w in self.params.walls for p in PARTS[self.dim]]

    def sample(self, sim):
        wf = sim.wall_forces()
        row = []
        for segs in self.segments:
            f = wf[segs].sum(axis=0) if len(segs) else np.zeros(self.dim)
            row += [float(v) for v in f] + [float(np.sqrt(np.sum(f * f)))]
        self.t.append(sim.time - sim.dt)  # the forces belong to the last force evaluation
        self.rows.append(row)

    def _table(self) -> np.ndarray:
        return np.array(self.rows) if self.rows else np.zeros((0, len(self.columns())))

    def write(self, sim, out):
        if out is None:
            return
        a = self._table()
        out.timeseries("wall_forces", {"t": np.array(self.t, float),
                                       **{c: a[:, k] for k, c in enumerate(self.columns())}},
                       units="t: s, forces: N", description=__doc__)

    def measured(self):
        if not self.rows:
            return {}
        a = self._table()
        out = {}
        for k, c in enumerate(self.columns()):
            out[f"wall_forces.{c}"] = float(a[-1, k])
            out[f"wall_forces.{c}_mean"] = float(a[:, k].mean())
        return out

    def report(self):
        if not self.rows:
            return []
        last = dict(zip(self.columns(), self.rows[-1], strict=True))
        parts = [f"{w} (" + ", ".join(f"{last[f'{w}.{p}']:.4g}" for p in PARTS[self.dim][:-1])
                 + ") N" for w in self.params.walls]
        return [f"wall forces at t = {self.t[-1]:.6g} s: " + ", ".join(parts)]
