"""Particle snapshots at an interval, written to the output as they are taken so a crash loses
nothing already recorded; the output's XDMF sidecar lets ParaView open them directly.

Each snapshot holds, in config order (row k is particle k of the config): position, velocity,
spin, radius, material, force, the particle ``id`` (its config index) and ``removed`` (1 once it
fell below the sink and was frozen), and the walls present at that time, drawn as cells
(``wall_points``, ``wall_cells``, ``wall_row``: see granflow/io/wall_mesh.py). Positions and
vectors are stored with three components (z = 0 in 2D) so that VTK-based readers see them as
vectors and H5MD readers a 3D box. They are appended to the H5MD elements of
``/particles/all`` (granflow/io/h5md.py), with the box (periodic or open per axis) written at
the first one. With ``contacts: true`` each snapshot also stores the contact network (pair
ids, normal and tangential force, branch vector; wall contacts), asking the engine for the
"contact_forces" capability (granflow/io/contacts.py). Layout: docs/output-format.md.
"""
from __future__ import annotations

from typing import Literal

import numpy as np
from granflow_plugins.diagnostics._interval import IntervalParams
from pydantic import Field

from granflow.engine.constants import FIX_REMOVED
from granflow.io import contacts, h5md, wall_mesh
from granflow.plugin_api import Diagnostic


class SnapshotParams(IntervalParams):
    kind: Literal["snapshots"] = "snapshots"
    contacts: bool = Field(False, description="also store each snapshot's contact network "
                           "(pair ids, normal and tangential force, branch vector, wall "
                           "contacts: /contacts, docs/output-format.md); compiles the kernel "
                           "that keeps contact forces")


class Snapshots(Diagnostic):
    name = "snapshots"
    Params = SnapshotParams
    state_attrs = ("count", "wall_extent")

    @classmethod
    def capabilities(cls, params) -> frozenset[str]:
        """The contact network needs the engine's stored contact forces."""
        return frozenset({"contact_forces"}) if params.contacts else frozenset()

    def __init__(self, params, sim):
        super().__init__(params, sim)
        self.interval_steps = params.steps(sim.dt, max(1, sim.n_steps // 100))
        self.count = 0
        # (centre, half-width) where infinite 3D walls are drawn: fixed at the first snapshot
        self.wall_extent = None

    def start(self, sim):
        if sim.out is not None and self.count == 0:
            sim.out.box(*self.box(sim))
        self.sample(sim)

    def box(self, sim):
        """(boundary, edges, lower, run dimension) of the H5MD box (3D, z = 0 in 2D runs): a
        periodic axis is its interval (m), an open one the extent of the particles and walls
        now."""
        st = sim.state
        dim = st.pos.shape[1]
        periodic = [getattr(sim.cfg.domain, f"periodic_{axis}") if a < dim else None
                    for a, axis in enumerate("xyz")]
        return (*h5md.box_of(periodic, h5md.as_three(st.pos), st.rad, self.walls(sim)[0]), dim)

    def walls(self, sim):
        """(points, cells, row) of the walls present now (see granflow/io/wall_mesh.py)."""
        st = sim.state
        W = st.W
        dim = st.pos.shape[1]
        if dim == 3 and self.wall_extent is None:
            centre, half = wall_mesh.drawing_extent(
                st.pos, st.rad, [wall_mesh.finite_wall_points(W.kind, W.geo)])
            self.wall_extent = (centre.tolist(), half)
        centre, half = self.wall_extent if dim == 3 else (None, 1.0)
        return wall_mesh.shape_cells(W.kind, W.geo, W.act, dim, centre, half)

    def sample(self, sim):
        if sim.out is None:
            return
        st = sim.state
        order = sim.in_config_order
        n, dim = st.pos.shape
        spin = order(st.omg)
        spin = spin.reshape(n) if dim == 2 else spin
        points, cells, row = self.walls(sim)
        sim.out.snapshot(sim.time, {
            "position": h5md.as_three(order(st.pos)), "velocity": h5md.as_three(order(st.vel)),
            "spin": spin, "radius": order(st.rad), "material": order(st.mat),
            "force": h5md.as_three(order(st.frc)), "id": np.arange(n, dtype=np.int64),
            "removed": ((order(st.fix) & FIX_REMOVED) != 0).astype(np.int8)},
            step=sim.step, walls=(points, cells, row))
        if self.params.contacts:
            self.store_contacts(sim)
        self.count += 1

    @staticmethod
    def store_contacts(sim):
        """The contact network now (``sim.contact_network()``, by slot) with particles named
        by their ids (config indices), written beside the snapshot just taken."""
        net = sim.contact_network()
        n = len(sim.state.pos)
        id_of_slot = np.empty(n, np.int64)
        id_of_slot[sim.slot_of] = np.arange(n)
        sim.out.contacts(contacts.split_pairs(net, sim.state.pos, id_of_slot),
                         contacts.wall_rows(net, id_of_slot))

    def report(self):
        return [f"snapshots: {self.count} written"] if self.count else []
