"""Shear-tester read-out: the stresses on a lid, its dilation, and each stage's summary.

At every sample, from the particles' force F on all the primitives of the lid (a wall id or
group, its ``shear_lid`` driver found in the config) and the driver's area A:

    sigma = -(F . d) / A     normal stress (Pa), d the driver's ``direction``
    tau   = -(F . s) / A     shear stress (Pa): the particles' resistance to the lid's motion
                             along the shear direction s (positive while shearing forward)
    z     = the lid's displacement along -d since the start (m; rising = dilation > 0)
    x     = the lid's displacement along s since the start (m)
    stage = the driver's stage in force
    v_top, v_base, v_lid = the mean velocity along s of the particles within ``layer`` of the
                           lid and of the base, and the lid's (m/s)
    contacts = the number of particle contacts on the lid (the servo's stability rule counts
               them: plugins/walls/shear_lid.py)

Measured (``<name>.<key>``, Pa, m, kg/m^3; usable in ``checks`` and sweep ``outputs``):
``sigma_pre``, ``tau_pre`` (means over the last ``steady_fraction`` of the pre-shear stage:
the steady state), ``sigma_pre_drift``, ``tau_pre_drift`` (their change across that window, by
a straight-line fit, over their mean: near 0 at steady state), ``contacts_pre`` (mean lid
contacts there), ``sigma_pre_target``, ``sigma``, ``tau_peak`` (largest tau in the shear
stage), ``tau_end`` (mean over its last ``steady_fraction``), ``sigma_target``,
``slip_lid``, ``slip_base`` (the share of the lid's velocity along s, the base being still along s, that
the layers next to the lid and the base take up by slip, in pre-shear's steady window: near 0
when the walls hold, the layer moving with them; 1/2 each when it all slips at the walls),
``gap_pre`` (lid-base gap at the end of pre-shear), ``rho_b``, ``porosity`` (bulk density and
porosity from the particles' mass and volume over A times the mean gap during pre-shear's
steady window plus ``gap_offset``). Why: a Jenike trial gives one pre-shear point (sigma_pre,
tau_pre) and one shear point (sigma, tau_peak); ``granflow.studies.shear_cell.trial_table``
writes them in the yield-locus table layout that ``granflow shear`` reads.
"""
from __future__ import annotations

import math
from typing import Literal

import numpy as np
from granflow_plugins.diagnostics._interval import IntervalParams
from pydantic import Field

from granflow.engine.layout import FB_CONTACTS
from granflow.plugin_api import Diagnostic, FiniteFloat, Integer

COLUMNS = ("sigma", "tau", "z", "x", "gap", "stage", "v_top", "v_base", "v_lid", "contacts")


class ShearCellParams(IntervalParams):
    kind: Literal["shear_cell"] = "shear_cell"
    name: str = Field("shear_cell", description="dataset name and prefix of the measured names")
    lid: str = Field(description="the lid's wall id or group (moved by a shear_lid driver)")
    base: str = Field(description="the base's wall id or group")
    preshear_stage: Integer = Field(1, ge=0, description="index of the pre-shear stage")
    shear_stage: Integer = Field(3, ge=0, description="index of the shear stage")
    steady_fraction: FiniteFloat = Field(0.3, gt=0, le=1, description="last fraction of a stage "
                                         "averaged for its steady values")
    layer: FiniteFloat = Field(1.0e-3, gt=0, description="thickness of the layers next to the "
                               "walls whose velocity is recorded (m; about a diameter)",
                               json_schema_extra={"unit": "m"})
    gap_offset: FiniteFloat = Field(0.0, description="added to the distance between the lid's "
                                    "and the base's first vertices to give the sample height "
                                    "(m; corrugated walls: from ridge crest to mean level)",
                                    json_schema_extra={"unit": "m"})


def _drift(t: np.ndarray, y: np.ndarray) -> float:
    """The change of y across the window t (a least-squares line's slope times the window's
    length) over y's mean; 0 for fewer than three samples or a zero mean."""
    mean = float(y.mean()) if len(y) else 0.0
    if len(y) < 3 or mean == 0.0 or t[-1] == t[0]:
        return 0.0
    slope = float(np.polyfit(t - t[0], y, 1)[0])
    return slope * float(t[-1] - t[0]) / mean


class ShearCell(Diagnostic):
    """Normal and shear stress on a shear tester's lid, its dilation, per-stage summaries."""

    name = "shear_cell"
    Params = ShearCellParams
    state_attrs = ("t", "rows")

    def __init__(self, params, sim):
        super().__init__(params, sim)
        cfg = sim.cfg
        self.interval_steps = params.steps(sim.dt, max(1, sim.n_steps // 2000))
        lid_ids = cfg.resolve_walls([params.lid])
        drivers = [d for d in cfg.wall_drivers if d.kind == "shear_lid"
                   and set(cfg.resolve_walls(d.walls)) == set(lid_ids)]
        if len(drivers) != 1:
            raise ValueError(f"shear_cell: lid '{params.lid}' needs exactly one shear_lid driver "
                             f"moving exactly its walls (found {len(drivers)})")
        self.driver = drivers[0]
        for key in ("preshear_stage", "shear_stage"):
            k = getattr(params, key)
            if k >= len(self.driver.stages):
                raise ValueError(f"shear_cell: {key} {k} does not exist (the driver has "
                                 f"{len(self.driver.stages)} stages)")
        base_ids = cfg.resolve_walls([params.base])
        self.lid_rows = np.array([k for k, w in enumerate(sim.wall_ids) if w in lid_ids])
        self.base_rows = np.array([k for k, w in enumerate(sim.wall_ids) if w in base_ids])
        d = np.asarray(self.driver.direction, float)
        s = np.asarray(self.driver.shear_direction, float)
        self.d, self.s = d / np.linalg.norm(d), s / np.linalg.norm(s)
        W = sim.state.W
        self.lid0 = W.geo[self.lid_rows[0], :3].copy()
        self.lid_fb = int(W.drow[self.lid_rows[0]])  # the lid driver's feedback row
        P = sim.state.P
        self.solid_mass = float(P.mass.sum())
        self.solid_volume = float((4.0 / 3.0 * math.pi * P.rad**3).sum())
        self.t: list[float] = []
        self.rows: list[list[float]] = []

    def _stage(self, t: float) -> int:
        for k, s in enumerate(self.driver.stages):
            if s.until is None or t < s.until:
                return k
        return len(self.driver.stages) - 1

    def sample(self, sim):
        W = sim.state.W
        f = W.frc[self.lid_rows].sum(axis=0)
        area = self.driver.area
        u = W.geo[self.lid_rows[0], :3] - self.lid0
        lid = W.geo[self.lid_rows[0], :3]
        base = W.geo[self.base_rows[0], :3]
        gap = float(np.dot(lid - base, -self.d))
        P = sim.state.P
        h = (P.pos - base) @ -self.d  # height above the base
        vs = P.vel @ self.s
        top, bot = h > gap - self.params.layer, h < self.params.layer
        t = sim.time - sim.dt  # the forces belong to the last force evaluation
        self.t.append(t)
        self.rows.append([-float(f @ self.d) / area, -float(f @ self.s) / area,
                          -float(u @ self.d), float(u @ self.s), gap, float(self._stage(t)),
                          float(vs[top].mean()) if top.any() else 0.0,
                          float(vs[bot].mean()) if bot.any() else 0.0,
                          float(W.vel[self.lid_rows[0]] @ self.s),
                          float(sim.state.tab.drvfb[self.lid_fb, FB_CONTACTS])])

    def table(self) -> dict[str, np.ndarray]:
        a = np.array(self.rows, float).reshape(len(self.rows), len(COLUMNS))
        return {"t": np.array(self.t, float), **{c: a[:, k] for k, c in enumerate(COLUMNS)}}

    def write(self, sim, out):
        if out is not None:
            out.timeseries(self.params.name, self.table(), units="SI", description=__doc__)

    def _window(self, tab, stage):
        """Samples of the stage and of its steady (last) part."""
        sel = np.flatnonzero(tab["stage"] == stage)
        if len(sel) == 0:
            return sel, sel
        n = max(1, int(round(self.params.steady_fraction * len(sel))))
        return sel, sel[-n:]

    def measured(self):
        if not self.rows:
            return {}
        tab = self.table()
        p = self.params
        out = {"sigma_pre_target": self.driver.stages[p.preshear_stage].stress,
               "sigma_target": self.driver.stages[p.shear_stage].stress}
        pre, pre_end = self._window(tab, p.preshear_stage)
        if len(pre):
            out["sigma_pre"] = float(tab["sigma"][pre_end].mean())
            out["tau_pre"] = float(tab["tau"][pre_end].mean())
            for key in ("sigma", "tau"):
                out[f"{key}_pre_drift"] = _drift(tab["t"][pre_end], tab[key][pre_end])
            out["contacts_pre"] = float(tab["contacts"][pre_end].mean())
            gap = float(tab["gap"][pre_end].mean()) + p.gap_offset
            out["gap_pre"] = gap
            volume = self.driver.area * gap
            out["rho_b"] = self.solid_mass / volume
            out["porosity"] = 1.0 - self.solid_volume / volume
            dv = float(tab["v_lid"][pre_end].mean())  # the base does not move along s
            if dv != 0.0:
                # the share of the imposed velocity jump taken up by slip at each wall
                out["slip_lid"] = float((tab["v_lid"][pre_end] - tab["v_top"][pre_end]).mean()) / dv
                out["slip_base"] = float(tab["v_base"][pre_end].mean()) / dv
        sh, sh_end = self._window(tab, p.shear_stage)
        if len(sh):
            out["sigma"] = float(tab["sigma"][sh].mean())
            out["tau_peak"] = float(tab["tau"][sh].max())
            out["tau_end"] = float(tab["tau"][sh_end].mean())
        return {f"{p.name}.{k}": v for k, v in out.items()}

    def report(self):
        m = self.measured()
        n = self.params.name
        lines = []
        if f"{n}.tau_pre" in m:
            lines.append(f"shear cell: pre-shear sigma {m[n + '.sigma_pre']:.1f} Pa (target "
                         f"{m[n + '.sigma_pre_target']:.1f}), tau {m[n + '.tau_pre']:.1f} Pa, "
                         f"porosity {m[n + '.porosity']:.3f}; drift over its steady window: "
                         f"sigma {m[n + '.sigma_pre_drift']:+.1%}, tau "
                         f"{m[n + '.tau_pre_drift']:+.1%}")
        if f"{n}.slip_lid" in m:
            lines.append(f"shear cell: wall slip in pre-shear: lid {m[n + '.slip_lid']:.2f}, base "
                         f"{m[n + '.slip_base']:.2f} (of the lid's velocity)")
        if f"{n}.tau_peak" in m:
            lines.append(f"shear cell: shear sigma {m[n + '.sigma']:.1f} Pa (target "
                         f"{m[n + '.sigma_target']:.1f}), tau peak {m[n + '.tau_peak']:.1f} Pa, "
                         f"end {m[n + '.tau_end']:.1f} Pa")
        return lines
