"""Particle snapshots at an interval (positions, velocities, spins, radii, materials), written
to the output as they are taken so a crash loses nothing already recorded; the output's XDMF
sidecar lets ParaView open them directly."""
from __future__ import annotations

from typing import Literal

from granflow_plugins.diagnostics._interval import IntervalParams

from granflow.plugin_api import Diagnostic


class SnapshotParams(IntervalParams):
    kind: Literal["snapshots"] = "snapshots"


class Snapshots(Diagnostic):
    name = "snapshots"
    Params = SnapshotParams
    state_attrs = ("count",)

    def __init__(self, params, sim):
        super().__init__(params, sim)
        self.interval_steps = params.steps(sim.dt, max(1, sim.n_steps // 100))
        self.count = 0

    def start(self, sim):
        self.sample(sim)

    def sample(self, sim):
        if sim.out is None:
            return
        st = sim.state
        order = sim.in_config_order
        sim.out.snapshot(sim.time, {"position": order(st.pos), "velocity": order(st.vel),
                                    "spin": order(st.omg), "radius": order(st.rad),
                                    "material": order(st.mat), "force": order(st.frc)})
        self.count += 1

    def report(self):
        return [f"snapshots: {self.count} written"] if self.count else []
