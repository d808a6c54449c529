"""Unbalanced-force ratio (PFC's SOLVE criterion): how far the assembly is from static
equilibrium.

    mode "mean":  ratio = mean_i |F_i| / mean_c |f_c|
    mode "max":   ratio = max_i  |F_i| / mean_c |f_c|

F_i is the resultant force on free particle i at the last force evaluation (contacts plus
gravity, the free components only: a fixed velocity component does not count; particles with
both components fixed are left out), f_c the force of each active contact (ball-ball and
ball-wall, spring plus dashpot, N). A settled bed has ratio -> 0; usual limits in PFC are
1e-2 for the max form and 1e-5 for the mean form. With ``stop_below`` the run ends at the first
sample after ``min_time`` (s) where ratio < stop_below. Without contacts the ratio is inf (nan
when there are no free particles either). Default interval: n_steps / 1000. Time column: the
time of the force evaluation (the sample's time minus one dt).
"""
from __future__ import annotations

import math
from typing import Literal

import numpy as np
from granflow_plugins.diagnostics._interval import IntervalParams
from pydantic import Field

from granflow.engine.constants import FIX_REMOVED, FIX_VX, FIX_VY, FIX_VZ
from granflow.plugin_api import Diagnostic, FiniteFloat

COLUMNS = ("ratio", "mean_unbalanced", "max_unbalanced", "mean_contact_force",
           "max_contact_force", "contacts")
UNITS = "t: s, ratio: 1, forces: N, contacts: 1"


def contact_forces(sim) -> np.ndarray:
    """|f| (N) of every active ball-ball and ball-wall contact at the last force evaluation."""
    c = sim.contact_network()
    fb, fw = c["force"], c["wall_force"]
    return np.concatenate([np.sqrt(np.sum(fb * fb, axis=1)), np.sqrt(np.sum(fw * fw, axis=1))])


def unbalanced_forces(st) -> np.ndarray:
    """|F_i| (N) of the free particles (fixed components zeroed; particles with every
    component fixed, and those removed by the sink, left out)."""
    f = st.frc.copy()
    fix = st.fix
    bits = (FIX_VX, FIX_VY, FIX_VZ)[: f.shape[1]]
    for a, b in enumerate(bits):
        f[(fix & b) != 0, a] = 0.0
    every = sum(bits)
    free = ((fix & every) != every) & ((fix & FIX_REMOVED) == 0)
    return np.sqrt(np.sum(f[free] ** 2, axis=1))


def ratio_of(unbalanced: np.ndarray, contact: np.ndarray, mode: str) -> float:
    if len(unbalanced) == 0:
        return math.nan
    top = float(unbalanced.mean() if mode == "mean" else unbalanced.max())
    mean_c = float(contact.mean()) if len(contact) else 0.0
    if mean_c > 0.0:
        return top / mean_c
    return math.inf if top > 0.0 else math.nan


class UnbalancedParams(IntervalParams):
    kind: Literal["unbalanced"] = "unbalanced"
    mode: Literal["mean", "max"] = Field(
        "mean", description="mean: mean |F_i| over the mean contact force; max: max |F_i| "
        "over the mean contact force", json_schema_extra={"unit": "-"})
    stop_below: FiniteFloat | None = Field(
        None, gt=0, description="end the run when the ratio falls below this (default: never)",
        json_schema_extra={"unit": "1"})
    min_time: FiniteFloat = Field(0.0, ge=0, description="never stop before this simulated time",
                            json_schema_extra={"unit": "s"})


class UnbalancedForce(Diagnostic):
    """Unbalanced-force ratio every interval; optionally stops the run once it is settled."""

    name = "unbalanced"
    requires = frozenset({"contact_forces"})
    Params = UnbalancedParams
    state_attrs = ("t", "rows", "met_at", "last_step")
    examples = ({"params": {"every_steps": 100}},
                {"params": {"mode": "max", "every_steps": 50, "stop_below": 1e-12,
                            "min_time": 1.0}})

    def __init__(self, params, sim):
        super().__init__(params, sim)
        self.interval_steps = params.steps(sim.dt, max(1, sim.n_steps // 1000))
        self.t: list[float] = []
        self.rows: list[list[float]] = []
        self.met_at: float | None = None  # time the criterion was met (None: not met)
        self.last_step = 0  # step of the latest sample
        self.n_steps = sim.n_steps

    def sample(self, sim):
        st = sim.state
        fu = unbalanced_forces(st)
        fc = contact_forces(sim)
        r = ratio_of(fu, fc, self.params.mode)
        t = sim.time - sim.dt  # the forces belong to the last force evaluation
        self.last_step = sim.step
        self.t.append(t)
        self.rows.append([r, float(fu.mean()) if len(fu) else 0.0,
                          float(fu.max()) if len(fu) else 0.0,
                          float(fc.mean()) if len(fc) else 0.0,
                          float(fc.max()) if len(fc) else 0.0, float(len(fc))])
        lim = self.params.stop_below
        if (lim is not None and self.met_at is None and sim.time >= self.params.min_time
                and r < lim):
            self.met_at = t
            sim.request_stop(f"unbalanced: {self.params.mode} force ratio {r:.3g} < {lim:g} "
                             f"at t = {t:.6g} s")

    def write(self, sim, out):
        if out is None:
            return
        a = np.array(self.rows) if self.rows else np.zeros((0, len(COLUMNS)))
        out.timeseries("unbalanced", {"t": np.array(self.t, float),
                                      **{c: a[:, k] for k, c in enumerate(COLUMNS)}},
                       units=UNITS, description=__doc__)

    def measured(self):
        if not self.rows:
            return {}
        last = dict(zip(COLUMNS, self.rows[-1], strict=True))
        return {"unbalanced.ratio": last["ratio"],
                "unbalanced.mean_contact_force": last["mean_contact_force"],
                "unbalanced.max_contact_force": last["max_contact_force"],
                "unbalanced.contacts": last["contacts"],
                "unbalanced.met": 1.0 if self.met_at is not None else 0.0,
                "unbalanced.time": self.t[-1]}

    def report(self):
        if not self.rows:
            return []
        r = self.rows[-1][0]
        what = f"{self.params.mode} unbalanced-force ratio"
        lim = self.params.stop_below
        if lim is None:
            return [f"unbalanced: final {what} {r:.3g} at t = {self.t[-1]:.6g} s"]
        if self.met_at is not None:
            return [f"unbalanced: criterion met ({what} {r:.3g} < {lim:g} at "
                    f"t = {self.met_at:.6g} s): run stopped early"]
        why = ("time limit reached" if self.last_step + self.interval_steps > self.n_steps
               else "the run ended (stopped by something else)")
        return [f"unbalanced: criterion NOT met ({what} < {lim:g}): {why} at "
                f"t = {self.t[-1]:.6g} s with ratio {r:.3g}"]
