"""Discharge state of an outlet (2D): flowing or blocked by an arch, with the arch found in the
contact network (the cohesive hopper, issue 16).

Every sample (default every 5e-3 s) the particles that started above ``line_y`` and are now
below it (within ``x_range`` when given) are counted, each once, as the ``flow`` diagnostic
counts them. The outlet is **blocked** when fewer than ``rate_threshold`` particles per second
crossed over the last ``window`` seconds (checked from t = window on). On each change from
flowing to blocked the contact network is built from positions, radii and the wall segments
(granflow/analysis/contact_network.py: no engine internals) and, for every pair of
``abutments``, the lowest chain of touching disks between them is searched
(granflow/analysis/arches.py); the chain with the lowest base is the arch, provided it is at
rest (the mean speed of its disks below ``rest_speed``: a bed still falling towards the outlet
has not arched); until then the outlet is not counted as blocked and the search is repeated
at the next sample. The arch's disks, span (distance between its abutment contact points),
height and mean speed are kept. The arch **breaks** when the rate over the window rises to the
threshold again. A slow outlet without a chain at rest between the abutments (an empty
hopper, a bed that is still flowing slowly) is not an arch.

With ``pictures: true`` a force-chain picture of the outlet region is written when an arch
forms and when it breaks (``<output stem>_arches/arch_<k>_formed.png`` / ``_broken.png``): the
disks in grey, the arch's disks in red, and a line between the centres of every pair in
contact, of width proportional to the contact force from the engine's ``contact_network()``
accessor (``pictures: true`` asks for the "contact_forces" capability, as the
``pictures`` diagnostic's force chains do), or to the overlap where an engine keeps no
contact forces (the picture's title says which).

Time series ``<name>`` per sample: ``t`` (s), ``cumulative`` (1), ``mass_cumulative`` (kg),
``rate`` (1/s over the window), ``blocked`` (0/1), ``arch_particles`` (1), ``arch_span`` (m).
Measured: ``arched`` (1 if an arch formed), ``arches`` (how many formed), ``t_first_arch`` (s,
the start of the window in which the first blockage began: the time of the last crossing
before it), ``t_break`` (s, when the first arch broke; nan if never), ``time_to_break`` (s),
``blocked_at_end`` (0/1), ``blocked_fraction`` (of the time from t = window on), ``discharged``
(1), ``mass_discharged`` (kg), ``span``, ``height`` (m), ``particles`` (1) and ``supported``
of the first arch.
"""
from __future__ import annotations

import math
from pathlib import Path
from typing import Literal

import numpy as np
from granflow_plugins.diagnostics._interval import IntervalParams, ordered_x_range
from pydantic import Field, field_validator

from granflow.engine.constants import FIX_REMOVED, FIX_VX, FIX_VY
from granflow.plugin_api import Diagnostic, FiniteFloat

DEFAULT_EVERY = 5e-3  # s
COLUMNS = ("cumulative", "mass_cumulative", "rate", "blocked", "arch_particles", "arch_span")
UNITS = {"t": "s", "cumulative": "1", "mass_cumulative": "kg", "rate": "1/s", "blocked": "1",
         "arch_particles": "1", "arch_span": "m"}


class ArchingParams(IntervalParams):
    kind: Literal["arching"] = "arching"
    name: str = Field("arching", min_length=1, description="name of the time series and prefix "
                      "of the measured values (several arching diagnostics need different "
                      "names)", json_schema_extra={"unit": "-"})
    line_y: FiniteFloat = Field(description="height of the outlet line: a particle is counted "
                                "the first time its centre is below it", json_schema_extra={"unit": "m"})
    x_range: tuple[FiniteFloat, FiniteFloat] | None = Field(
        None, description="[x_min, x_max]: count only particles found below the line within it "
        "(default: any x)", json_schema_extra={"unit": "m"})
    rate_threshold: FiniteFloat = Field(
        gt=0, description="the outlet is blocked while fewer particles than this per second "
        "cross the line, averaged over the window", json_schema_extra={"unit": "1/s"})
    window: FiniteFloat = Field(gt=0, description="averaging window of the rate (and the "
                                "shortest blockage detected)", json_schema_extra={"unit": "s"})
    abutments: list[tuple[str, str]] = Field(
        min_length=1, description="pairs of walls (ids or groups) an arch may span, e.g. "
        "[[left, baffle], [baffle, right]]", json_schema_extra={"unit": "-"})
    rest_speed: FiniteFloat = Field(
        0.02, gt=0, description="a chain is an arch only while the mean speed of its disks is "
        "below this (a bed still falling towards the outlet is not blocked; raise it when the "
        "walls that hold the arch vibrate faster)", json_schema_extra={"unit": "m/s"})
    search_height: FiniteFloat | None = Field(
        None, gt=0, description="only disks whose centre lies below line_y + search_height take "
        "part in an arch (default: all above the line)", json_schema_extra={"unit": "m"})
    pictures: bool = Field(False, description="write a force-chain picture of the outlet when "
                           "an arch forms and when it breaks", json_schema_extra={"unit": "-"})
    picture_limits: tuple[FiniteFloat, FiniteFloat, FiniteFloat, FiniteFloat] | None = Field(
        None, description="[x_min, x_max, y_min, y_max] of the pictures (default: the arch's "
        "abutments' extent and search_height above the line)", json_schema_extra={"unit": "m"})

    _ordered = field_validator("x_range")(classmethod(lambda cls, v: ordered_x_range(v)))

    @field_validator("picture_limits")
    @classmethod
    def _limits(cls, v):
        if v is not None and not (v[0] < v[1] and v[2] < v[3]):
            raise ValueError(f"picture_limits {list(v)}: must be [x_min, x_max, y_min, y_max] "
                             "with x_min < x_max and y_min < y_max")
        return v


class Arching(Diagnostic):
    """Flowing or blocked, with the arch from the contact network (see the module docstring)."""

    name = "arching"
    Params = ArchingParams
    state_attrs = ("countable", "counted", "t_last_cross", "rows", "blocked", "arches",
                   "pictures_written", "t0")
    examples = ({"params": {"line_y": -0.05, "rate_threshold": 10.0, "window": 1e-4,
                            "abutments": [["floor", "moving"]], "every_steps": 100}},)

    @classmethod
    def capabilities(cls, params) -> frozenset[str]:
        """The pictures draw the engine's contact forces."""
        return frozenset({"contact_forces"}) if params.pictures else frozenset()

    def __init__(self, params, sim):
        super().__init__(params, sim)
        self.interval_steps = params.steps(sim.dt, max(1, round(DEFAULT_EVERY / sim.dt)))
        if sim.state.pos.shape[1] != 2:
            raise ValueError("arching: 2D runs only")
        groups = sim.cfg.wall_groups()
        known = set(getattr(sim, "segment_wall", None) or getattr(sim, "wall_ids", [])) | set(groups)
        bad = sorted({w for pair in params.abutments for w in pair} - known)
        if bad:
            raise ValueError(f"arching: abutments name unknown walls {bad} (walls and groups: "
                             f"{', '.join(sorted(known))})")
        n = len(sim.state.pos)
        self.countable = np.zeros(n, bool)   # config order
        self.counted = np.zeros(n, bool)
        self.t_last_cross = 0.0
        self.rows: list[list[float]] = []    # t, then COLUMNS
        self.blocked = False
        self.arches: list[dict] = []         # one per arch: t_form, t_detected, t_break, arch
        self.pictures_written: list[str] = []
        self.t0 = 0.0

    # -- sampling -------------------------------------------------------------------------
    def start(self, sim):
        st = sim.state
        y = sim.in_config_order(st.pos[:, 1])
        fix = sim.in_config_order(st.fix)
        immobile = (fix & (FIX_VX | FIX_VY)) == (FIX_VX | FIX_VY)
        self.countable = (y > self.params.line_y) & ~immobile
        self.t0 = self.t_last_cross = sim.time
        self.rows.append([sim.time, 0.0, 0.0, math.nan, 0.0, 0.0, math.nan])

    def sample(self, sim):
        p = self.params
        st = sim.state
        pos = sim.in_config_order(st.pos)
        new = self.countable & ~self.counted & (pos[:, 1] < p.line_y)
        if p.x_range is not None:
            new &= (pos[:, 0] >= p.x_range[0]) & (pos[:, 0] <= p.x_range[1])
        t = sim.time
        self.counted |= new
        if new.any():
            self.t_last_cross = t
        prev = self.rows[-1]
        cum = prev[1] + float(new.sum())
        mass = prev[2] + float(sim.in_config_order(st.mass)[new].sum())
        rate = self._window_rate(t, cum)
        if math.isfinite(rate):
            if not self.blocked and rate < p.rate_threshold:
                arch = self.find(sim)
                if arch is not None and arch["speed"] < p.rest_speed:
                    self._form(sim, arch)
            elif self.blocked and rate >= p.rate_threshold:
                self._break(sim)
        arch = self.arches[-1]["arch"] if self.blocked and self.arches else None
        self.rows.append([t, cum, mass, rate, float(self.blocked),
                          float(len(arch["particles"])) if arch else 0.0,
                          arch["span"] if arch else math.nan])

    def _window_rate(self, t: float, cum: float) -> float:
        """Crossings per second over the last window (nan before one window has passed)."""
        w = self.params.window
        if t - self.t0 < w * (1 - 1e-9):
            return math.nan
        times = np.array([r[0] for r in self.rows])
        k = int(np.searchsorted(times, t - w * (1 + 1e-9), side="right")) - 1
        k = max(k, 0)
        return (cum - self.rows[k][1]) / (t - self.rows[k][0])

    def _form(self, sim, arch: dict):
        self.blocked = True
        event = {"t_form": float(self.t_last_cross), "t_detected": float(sim.time),
                 "t_break": math.nan, "arch": arch}
        self.arches.append(event)
        if self.params.pictures:
            self._picture(sim, arch, f"arch_{len(self.arches) - 1}_formed",
                          f"arch formed (t = {sim.time:.4g} s)")

    def _break(self, sim):
        self.blocked = False
        event = self.arches[-1]
        event["t_break"] = float(sim.time)
        if self.params.pictures:
            self._picture(sim, event["arch"], f"arch_{len(self.arches) - 1}_broken",
                          f"arch broken (t = {sim.time:.4g} s)")

    # -- the arch -------------------------------------------------------------------------
    def find(self, sim) -> dict | None:
        """The lowest chain over all abutment pairs now (plain data, particle ids in config
        order), or None."""
        from granflow.analysis.arches import find_arch
        from granflow.analysis.contact_network import contact_network, state_walls

        st = sim.state
        walls = state_walls(sim)
        net = contact_network(st.pos, st.rad, walls)
        eligible = (st.fix & FIX_REMOVED) == 0
        best = None
        for a, b in self.params.abutments:
            arch = find_arch(st.pos, st.rad, net, walls, sim.cfg.resolve_walls([a]),
                             sim.cfg.resolve_walls([b]), self.params.line_y,
                             self.params.search_height, eligible, names=(a, b))
            if arch is not None and (best is None or arch.base < best.base):
                best = arch
        if best is None:
            return None
        out = best.as_dict()
        out["particles"] = [int(sim.ids[k]) for k in best.particles]  # config order
        out["speed"] = float(np.hypot(*st.vel[best.particles].T).mean())  # m/s
        return out

    def _picture(self, sim, arch: dict, stem: str, title: str) -> None:
        from granflow.analysis.contact_network import contact_network, state_walls
        from granflow.viz.frames import render_frame

        st = sim.state
        walls = state_walls(sim)
        net = contact_network(st.pos, st.rad, walls)
        segs, mags, what = _chains(sim, net)
        colours = np.tile([0.72, 0.72, 0.72, 1.0], (len(st.pos), 1))
        slot_of = np.empty(len(sim.ids), np.int64)
        slot_of[sim.ids] = np.arange(len(sim.ids))
        colours[slot_of[arch["particles"]]] = [0.85, 0.1, 0.1, 1.0]
        removed = (st.fix & FIX_REMOVED) != 0
        colours[removed, 3] = 0.0
        directory = self._directory(sim)
        directory.mkdir(parents=True, exist_ok=True)
        path = directory / f"{stem}.png"
        render_frame(path, st.pos, st.rad, colours, np.stack([walls.a, walls.b], axis=1),
                     forces=(segs, mags), limits=self._limits(arch),
                     title=f"{title}: {len(arch['particles'])} disks, span "
                     f"{arch['span'] * 1e3:.0f} mm; line width ~ {what}", size_px=700)
        self.pictures_written.append(str(path))

    def _directory(self, sim) -> Path:
        out = getattr(sim, "out", None)
        if out is None or getattr(out, "path", None) is None:
            import tempfile

            return Path(tempfile.gettempdir()) / "granflow-arches"
        p = Path(out.path)
        return p.parent / f"{p.stem}_arches"

    def _limits(self, arch: dict):
        if self.params.picture_limits is not None:
            return tuple(self.params.picture_limits)
        ends = np.array(arch["ends"])
        width = max(float(np.ptp(ends[:, 0])), 0.05)
        top = self.params.search_height or max(arch["height"] * 2.0, width)
        return (float(ends[:, 0].min()) - 0.3 * width, float(ends[:, 0].max()) + 0.3 * width,
                self.params.line_y - 0.15 * top, self.params.line_y + top)

    # -- results --------------------------------------------------------------------------
    def write(self, sim, out):
        if out is None:
            return
        a = np.array(self.rows) if self.rows else np.zeros((0, 1 + len(COLUMNS)))
        out.timeseries(self.params.name, {"t": a[:, 0], **{c: a[:, k + 1] for k, c in
                                                            enumerate(COLUMNS)}},
                       units=", ".join(f"{k}: {u}" for k, u in UNITS.items()),
                       description=__doc__)

    def measured(self):
        first = self.arches[0] if self.arches else None
        arch = first["arch"] if first else None
        rows = np.array(self.rows) if self.rows else np.zeros((0, 7))
        judged = rows[np.isfinite(rows[:, 3])] if len(rows) else rows
        formed = self.arches
        values = {
            "arched": float(bool(formed)),
            "arches": float(len(formed)),
            "t_first_arch": formed[0]["t_form"] if formed else math.nan,
            "t_break": formed[0]["t_break"] if formed else math.nan,
            "time_to_break": (formed[0]["t_break"] - formed[0]["t_form"]) if formed else math.nan,
            "blocked_at_end": float(self.blocked),
            "blocked_fraction": float(judged[:, 4].mean()) if len(judged) else math.nan,
            "discharged": float(self.counted.sum()),
            "mass_discharged": float(rows[-1, 2]) if len(rows) else 0.0,
            "span": arch["span"] if arch else math.nan,
            "height": arch["height"] if arch else math.nan,
            "particles": float(len(arch["particles"])) if arch else math.nan,
            "supported": arch["supported"] if arch else math.nan,
        }
        return {f"{self.params.name}.{k}": float(v) for k, v in values.items()}

    def report(self):
        m = {k.split(".", 1)[1]: v for k, v in self.measured().items()}
        n = self.params.name
        lines = [f"{n}: {int(m['discharged'])} particles ({m['mass_discharged']:.4g} kg) crossed "
                 f"y = {self.params.line_y:g} m"]
        for k, e in enumerate(self.arches):
            a = e["arch"]
            what = (f"arch {a['abutments'][0]}-{a['abutments'][1]}, {len(a['particles'])} "
                    f"disks, span {a['span']:.4g} m, top {a['height']:.4g} m above the line, "
                    f"{a['supported']:.0%} resting on disks below")
            end = (f"broke at t = {e['t_break']:.4g} s" if math.isfinite(e["t_break"])
                   else "still blocked at the end")
            lines.append(f"{n}: [{k}] flow stopped at t = {e['t_form']:.4g} s (detected "
                         f"{e['t_detected']:.4g} s): {what}; {end}")
        if not self.arches:
            lines.append(f"{n}: no blockage (rate stayed >= {self.params.rate_threshold:g} 1/s "
                         f"over every {self.params.window:g} s window)")
        lines += [f"{n}: picture {p}" for p in self.pictures_written]
        return lines


def _chains(sim, net):
    """Force-chain segments and widths: the contact forces of the engine's accessor
    ``sim.contact_network()`` (kept because ``pictures: true`` asks for the
    "contact_forces" capability), else the overlaps (m) of the geometric network."""
    try:
        from granflow_plugins.diagnostics.pictures import Pictures

        segs, mags = Pictures.force_chains(sim)
        return segs, mags, "|f|"
    except (AttributeError, RuntimeError):  # an engine without stored contact forces
        st = sim.state
        segs = np.concatenate([np.stack([st.pos[net.i], st.pos[net.j]], axis=1),
                               np.stack([st.pos[net.wi], net.wpoint], axis=1)])
        return segs, np.concatenate([net.overlap, net.woverlap]), "overlap"
