"""The Python interface: load a config, build a simulation, run it in steps, look at it.

```python
from granflow._version import __version__

cfg = granflow.load_config("configs/bed3d/pour.yaml", set=["pack.count=200"])
sim = granflow.Simulation(cfg)
sim.run(until=0.01)            # s of simulated time; run again to go on
z = sim.positions[:, 2]        # m, read-only, in the config's particle order
res = sim.results()            # time series and tables as dicts of numpy columns
```

A thin layer over what ``granflow run`` uses: the engine is picked as there
(``granflow.experiment.build_simulation``: the slot engine for a config with ``contact:``),
the run loop is the engine's own, and the measured quantities and checks are computed by
``granflow.experiment``. Nothing is written to disk: diagnostics write into memory
(``granflow.io.memory.MemoryOutput``). For a run with an HDF5 output and checkpoints, use
``granflow run`` or `granflow.experiment.run_experiment`. See docs/python-api.md.
"""
from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from granflow.config import loader
from granflow.engine import constants as K
from granflow.experiment import (
    CheckResult,
    Progress,
    build_simulation,
    evaluate_checks,
    measured_quantities,
)
from granflow.io.memory import MemoryOutput

__all__ = ["Results", "Simulation", "load_config"]


def load_config(source: str | Path | Mapping[str, Any], set: list[str] | None = None):
    """A validated run config from a YAML file or from a mapping (a dict as the YAML would
    read), with ``set`` overrides applied first (``["damping.0.beta_n=0.3"]``, as the
    CLI's ``--set``). Raises `granflow.config.ConfigError` listing every problem, each
    with its key path and what is allowed.

    Relative paths in a file are taken from that file's folder; in a mapping, from the
    current folder."""
    overrides = list(set or [])
    if isinstance(source, Mapping):
        raw = loader.apply_overrides(dict(source), overrides)
        return loader.validate(raw, "config")
    if isinstance(source, str | Path):
        return loader.load_config(source, overrides)
    raise TypeError(f"load_config: expected a file name or a mapping, got "
                    f"{type(source).__name__}")


def _read_only(a: np.ndarray) -> np.ndarray:
    a.flags.writeable = False
    return a


@dataclass
class Results:
    """What the diagnostics gathered, as plain numpy columns (``pandas.DataFrame(columns)``
    reads each table as it is).

    ``timeseries``: ``{name: {"t": s, quantity: values}}`` (e.g. a ``timeseries``
    diagnostic's ``history``, ``energy``, ``flow``); ``tables``: ``{name: {column: values}}``
    (e.g. ``collisions``); ``units`` and ``descriptions`` by name; ``snapshots``: one
    ``{"time": s, "position": (N, D) m, "velocity": (N, 3) m/s, ...}`` per snapshot taken
    (the layout of docs/output-format.md); ``measured``: the quantities config checks name
    (``final.*``, ``run.*`` and each diagnostic's)."""

    timeseries: dict[str, dict[str, np.ndarray]] = field(default_factory=dict)
    tables: dict[str, dict[str, np.ndarray]] = field(default_factory=dict)
    units: dict[str, str] = field(default_factory=dict)
    descriptions: dict[str, str] = field(default_factory=dict)
    snapshots: list[dict[str, Any]] = field(default_factory=list)
    measured: dict[str, float] = field(default_factory=dict)


class Simulation:
    """One experiment, built from a config and run from Python in as many steps as wanted.

    ``config``: a config from `load_config` (a file name or a mapping is loaded with
    it). The state is read through properties that return read-only arrays in the config's
    particle order (index ``k`` is ``particles.k`` of the config, or the k-th packed
    particle), whatever order the engine keeps them in; each read is a fresh copy taken at
    the current step, so keep a reference only as a record of that moment."""

    def __init__(self, config):
        cfg = config if hasattr(config, "model_dump") else load_config(config)
        self.config = cfg
        self.engine = build_simulation(cfg)
        self._out = MemoryOutput()
        self.engine.out = self._out
        self._finished = False

    # -- the run ------------------------------------------------------------------------------
    @property
    def time(self) -> float:
        """Simulated time (s)."""
        return self.engine.time

    @property
    def step(self) -> int:
        """Steps done."""
        return self.engine.step

    @property
    def dt(self) -> float:
        """The time step (s)."""
        return self.engine.dt

    @property
    def end_time(self) -> float:
        """The config's end (``integration.duration`` or ``steps`` x dt, s): where ``run()``
        without ``until`` stops."""
        return self.engine.n_steps * self.engine.dt

    @property
    def stop_reason(self) -> str | None:
        """Why the run ended before its time, when a diagnostic stopped it (e.g. settled)."""
        return self.engine.stop_reason

    def compile(self) -> float:
        """Compile the kernel now (or load it from the cache); ``run`` does it otherwise.
        Returns the seconds it took."""
        return self.engine.compile()

    def run(self, until: float | None = None, *, steps: int | None = None,
            callback: Callable[[Simulation], bool | None] | None = None,
            every: float | None = None, progress: bool = False) -> Simulation:
        """Run to the simulated time ``until`` (s; default the config's end, which ``until``
        may pass), or ``steps`` more steps; a later call continues from there, exactly as one
        long run would.

        ``callback(sim)`` is called between kernel chunks: every ``every`` s of simulated
        time when given (at whole steps), else after each chunk (a few per wall-clock
        second); it may read anything here, and returning ``False`` pauses the run (the
        state is complete: ``run`` again continues). ``progress`` prints a progress line to
        stderr every second. Ctrl-C (a notebook's interrupt) stops between two chunks with
        ``granflow.engine.run_loop.RunInterrupted``; the state is then complete too.
        Returns the simulation, so calls chain."""
        if self._finished:
            raise RuntimeError("this simulation is finished (finish() was called); build a new "
                               "one to run again")
        end = self._end_step(until, steps)
        bar = Progress() if progress else None
        try:
            if every is None:
                self._run_chunks(end, callback, bar)
            else:
                self._run_every(end, callback, every, bar)
        finally:
            if bar:
                bar.close()
        return self

    def _end_step(self, until: float | None, steps: int | None) -> int:
        if until is not None and steps is not None:
            raise ValueError("run: give until (s) or steps, not both")
        if steps is not None:
            if int(steps) != steps or steps < 0:
                raise ValueError(f"run: steps = {steps!r}; give a whole number >= 0")
            return self.step + int(steps)
        if until is None:
            return self.engine.n_steps
        if not math.isfinite(until):
            raise ValueError(f"run: until = {until!r} s; give a finite time")
        end = round(until / self.dt)
        if end < self.step:
            raise ValueError(f"run: until = {until:g} s is before the current time "
                             f"{self.time:g} s (step {self.step})")
        return end

    def _run_chunks(self, end: int, callback, bar) -> None:
        if callback is None:
            self.engine.run(progress=bar, until_step=end)
            return

        def after_chunk(_engine):
            if bar:
                bar(_engine)
            if callback(self) is False:
                raise _Paused

        try:
            self.engine.run(progress=after_chunk, progress_every=0.0, until_step=end)
        except _Paused:
            self.engine.drain_events()

    def _run_every(self, end: int, callback, every: float, bar) -> None:
        if not (math.isfinite(every) and every > 0):
            raise ValueError(f"run: every = {every!r} s; give a time > 0")
        n = max(1, round(every / self.dt))
        while self.step < end and self.stop_reason is None:
            self.engine.run(progress=bar, until_step=min(end, self.step + n))
            if callback is not None and callback(self) is False:
                return

    def finish(self) -> Results:
        """End the run: the diagnostics' closing work (a user hook's ``on_finish``, the
        pictures' animation) is done once, and the results are final. ``run`` is refused
        afterwards. Returns `results`."""
        if not self._finished:
            self.engine.start_diagnostics()  # a run that was never started still samples t = 0
            self._out.clear_gathered()
            for d in self.engine.diagnostics:
                d.finish(self.engine, self._out)
            self._finished = True
        return self._results()

    def results(self) -> Results:
        """The time series, tables, snapshots and measured quantities gathered so far (each
        call gathers them anew; the arrays are copies)."""
        if self._finished:
            return self._results()
        self.engine.start_diagnostics()
        self._out.clear_gathered()
        for d in self.engine.diagnostics:
            d.write(self.engine, self._out)
        return self._results()

    def _results(self) -> Results:
        o = self._out
        return Results(timeseries={k: dict(v) for k, v in o.timeseries_columns.items()},
                       tables={k: dict(v) for k, v in o.table_columns.items()},
                       units=dict(o.units), descriptions=dict(o.descriptions),
                       snapshots=list(o.snapshots), measured=self.measured())

    def measured(self) -> dict[str, float]:
        """The measured quantities now (the names config ``checks`` use)."""
        return measured_quantities(self.engine)

    def checks(self) -> list[CheckResult]:
        """The config's ``checks`` evaluated now: label, measured, expected, passed, detail."""
        return evaluate_checks(self.engine, self.measured())

    # -- the state ----------------------------------------------------------------------------
    @property
    def dimension(self) -> int:
        """2 (disks in the x-y plane) or 3 (spheres)."""
        return int(self.engine.state.pos.shape[1])

    @property
    def material_names(self) -> list[str]:
        """Material names; `materials` holds indices into this list."""
        return list(self.engine.material_names)

    def _particles(self, name: str) -> np.ndarray:
        return _read_only(self.engine.in_config_order(getattr(self.engine.state, name)))

    @property
    def positions(self) -> np.ndarray:
        """Particle centres (N, D), m."""
        return self._particles("pos")

    @property
    def velocities(self) -> np.ndarray:
        """Velocities (N, D), m/s: the leapfrog's half-step values (as PFC reports them)."""
        return self._particles("vel")

    @property
    def spins(self) -> np.ndarray:
        """Angular velocities, rad/s: (N,) about z in 2D, (N, 3) in 3D."""
        w = self.engine.in_config_order(self.engine.state.omg)
        return _read_only(w.reshape(len(w)) if self.dimension == 2 else w)

    @property
    def forces(self) -> np.ndarray:
        """Total force on each particle at the last force evaluation (N, D), N."""
        return self._particles("frc")

    @property
    def radii(self) -> np.ndarray:
        """Radii (N,), m."""
        return self._particles("rad")

    @property
    def masses(self) -> np.ndarray:
        """Masses (N,), kg."""
        return self._particles("mass")

    @property
    def materials(self) -> np.ndarray:
        """Material index of each particle (N,), into `material_names`."""
        return self._particles("mat")

    @property
    def removed(self) -> np.ndarray:
        """True for particles taken out of the run (fallen below ``domain.sink_y``/``sink_z``)."""
        return _read_only((self.engine.in_config_order(self.engine.state.fix)
                           & K.FIX_REMOVED) != 0)

    def kinetic_energy(self) -> float:
        """Kinetic energy, translational and rotational, from the half-step velocities (J)."""
        return self.engine.kinetic_energy()

    def energies(self) -> dict[str, float]:
        """The energy balance's terms (J; docs/physics.md). Needs an ``energy`` diagnostic in
        the config (else the terms stay 0)."""
        return self.engine.energies()

    # -- contacts and walls --------------------------------------------------------------------
    @property
    def wall_ids(self) -> list[str]:
        """The wall id of each wall primitive (a polyline has a segment per pair of points,
        a mesh a triangle per face), in the engine's order."""
        return list(self.engine.wall_ids)

    def contacts(self) -> dict[str, np.ndarray]:
        """The ball-ball contacts active at the last force evaluation, as columns: ``i``,
        ``j`` (particle indices in config order, i < j in the engine's order), ``shift``
        (K, D) m, the periodic image offset of j (j's centre seen from i is
        ``positions[j] + shift``); ``normal`` (K, 3), unit, from j to i (docs/physics.md), when the run keeps
        it (energy bookkeeping or contact events on); ``force`` (K, D) N, the force on i
        from j, when the engine keeps per-pair forces (the parallel cycle, threads > 1, or a
        diagnostic that needs them, e.g. ``unbalanced``; the one-thread cycle otherwise adds
        them directly and keeps none)."""
        st = self.engine.state
        p = st.pairs
        n = int(st.S.i[K.I_NPAIRS])
        on = np.flatnonzero(p.act[:n])
        ids = self.engine.ids
        out = {"i": ids[p.i[on]], "j": ids[p.j[on]], "shift": p.sh[on]}
        if p.cf.shape[1]:
            out["normal"] = p.cf[on, K.CF_N:K.CF_N + 3]
        if p.pf.shape[1] >= self.dimension:
            out["force"] = p.pf[st.idx.jrow[on], :self.dimension]  # rows in j's order
        elif self.engine.selection.forces:
            out["force"] = p.cf[on, K.CF_F:K.CF_F + self.dimension]
        return {k: _read_only(np.array(v)) for k, v in out.items()}

    def wall_contacts(self) -> dict[str, np.ndarray]:
        """The ball-wall contacts active at the last force evaluation, as columns:
        ``particle`` (config order), ``wall`` (wall id), ``primitive`` (row of
        `wall_ids`), ``force`` (K, 3) N and ``torque`` (K, 3) N m, the wall's force and
        torque on the particle (2D: z = 0; the torque about z in column 0)."""
        st = self.engine.state
        q = st.wpairs
        n = int(st.S.i[K.I_NWPAIRS])
        on = np.flatnonzero(q.act[:n])
        rows = q.w[on]
        out = {"particle": self.engine.ids[q.i[on]],
               "wall": np.array([self.engine.wall_ids[r] for r in rows], dtype=str),
               "primitive": rows, "force": q.wf[on], "torque": q.wt[on]}
        return {k: _read_only(np.array(v)) for k, v in out.items()}

    def wall_forces(self) -> dict[str, np.ndarray]:
        """The particles' force on each wall (3,) N at the last force evaluation, summed over
        the wall's primitives, by wall id (2D: z = 0)."""
        st = self.engine.state
        out: dict[str, np.ndarray] = {}
        for k, wid in enumerate(self.engine.wall_ids):
            out[wid] = out.get(wid, np.zeros(3)) + st.W.frc[k]
        return {k: _read_only(v) for k, v in out.items()}


class _Paused(Exception):
    """A callback returned False: the run call ends after this chunk."""
