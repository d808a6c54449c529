"""Python-level diagnostic: call a plain Python function at an interval, between kernel chunks
(the hot loop is never touched), with a read-only view of the state and an output to record
extra datasets::

    diagnostics:
      - kind: python
        function: mypkg.probes:wall_pressure     # or path/to/probes.py:wall_pressure
        every: 1.0e-3                            # s of simulated time (or every_steps)
        kwargs: {wall: floor}

    def wall_pressure(state, out, wall):
        out.record(t=state.time, fy=float(state.forces[:, 1].sum()))

``state`` (:class:`StateView`): ``time`` (s), ``step``, ``dt`` (s), ``positions`` (N, 2; m),
``velocities`` (N, 2; m/s, half-step values), ``spins`` (rad/s), ``forces`` (N, 2; N, at the
last force evaluation), ``torques`` (N m), ``radii`` (m), ``masses`` (kg), ``materials``
(index into ``material_names``), ``walls`` ({id: (points (k, 2) m, velocity (2,) m/s)}),
``contacts`` / ``wall_contacts`` (active counts), ``kinetic_energy()`` (J) and ``energies()``
(J, needs the ``energy`` diagnostic in the same config). Arrays are read-only views:
writing to them raises. ``out`` (:class:`HookOutput`): ``record(**scalars)`` appends a row to
the time series ``/timeseries/<name>``, ``table(name, columns)`` and ``timeseries(name,
columns)`` write their own datasets (kept in memory when the run has no output file).
``on_start`` / ``on_finish`` name optional functions of the same module called once with
``(state, out, **kwargs)``. The last recorded row is reported as measured quantities
``<name>.<key>``, usable in config ``checks``.
"""
from __future__ import annotations

import importlib
import importlib.util
import sys
from pathlib import Path
from typing import Literal

import numpy as np
from granflow_plugins.diagnostics._interval import IntervalParams
from pydantic import Field, field_validator

from granflow.plugin_api import Diagnostic, DiagnosticError, FiniteFloat, Integer


class PythonHookParams(IntervalParams):
    kind: Literal["python"] = "python"
    function: str = Field(description="the function to call: 'package.module:function' or "
                          "'path/to/file.py:function' (relative to the working directory)")
    name: str = Field("python", description="dataset name of the recorded rows")
    kwargs: dict[str, FiniteFloat | Integer | str | bool | list[FiniteFloat] | list[str] | None] = Field(
        default_factory=dict, description="keyword arguments passed to the function(s)")
    on_start: str | None = Field(None, description="function of the same module called once "
                                 "before the run")
    on_finish: str | None = Field(None, description="function of the same module called once "
                                  "after the run")

    @field_validator("function")
    @classmethod
    def _spec(cls, v):
        if ":" not in v or not v.rpartition(":")[2].isidentifier():
            raise ValueError(f"'{v}': expected 'module:function' or 'file.py:function'")
        return v


class HookError(DiagnosticError):
    """A user's hook function raised during the run (the message names the hook, the
    function and the simulated time)."""


def load_function(spec: str, name: str | None = None):
    """The function named by 'module:function' / 'file.py:function' (or ``name`` in the same
    module). A missing module or file, or one that raises while it is imported, is a
    ValueError naming the spec (found before the kernel is compiled)."""
    target, _, fname = spec.rpartition(":")
    fname = name or fname
    if target.endswith(".py") or "/" in target or "\\" in target:
        path = Path(target).resolve()
        if not path.exists():
            raise ValueError(f"python diagnostic '{spec}': no file {path} (paths are relative "
                             "to the working directory)")
        modname = f"granflow_user_hook_{abs(hash(str(path)))}"
        module = sys.modules.get(modname)
        if module is None:
            s = importlib.util.spec_from_file_location(modname, path)
            module = importlib.util.module_from_spec(s)
            sys.modules[modname] = module
            try:
                s.loader.exec_module(module)
            except Exception as exc:
                del sys.modules[modname]
                raise ValueError(f"python diagnostic '{spec}': importing {path} raised "
                                 f"{type(exc).__name__}: {exc}") from exc
    else:
        try:
            module = importlib.import_module(target)
        except ModuleNotFoundError as exc:
            raise ValueError(f"python diagnostic '{spec}': no module named '{exc.name}' "
                             "(install it, or give a file: 'path/to/file.py:function')") from None
        except Exception as exc:
            raise ValueError(f"python diagnostic '{spec}': importing '{target}' raised "
                             f"{type(exc).__name__}: {exc}") from exc
    fn = getattr(module, fname, None)
    if not callable(fn):
        raise ValueError(f"python diagnostic: '{target}' has no function '{fname}'")
    return fn


def _ro(a: np.ndarray) -> np.ndarray:
    v = a.view()
    v.flags.writeable = False
    return v


class StateView:
    """Read-only view of the simulation state at a sampling time (see the module doc)."""

    def __init__(self, sim):
        self._sim = sim
        st = sim.state
        self.time = sim.time
        self.step = sim.step
        self.dt = sim.dt
        self.positions = _ro(st.pos)
        self.velocities = _ro(st.vel)
        self.spins = _ro(st.omg)
        self.forces = _ro(st.frc)
        self.torques = _ro(st.trq)
        self.radii = _ro(st.rad)
        self.masses = _ro(st.mass)
        self.materials = _ro(st.mat)
        self.material_names = tuple(sim.material_names)

    @property
    def walls(self) -> dict[str, tuple[np.ndarray, np.ndarray]]:
        """Per wall id: (its points (m), its velocity (m/s)). 2D: the polyline's points
        (P, 2); 3D: the geometry rows of its pieces (engine/constants.py WALL_* columns)."""
        st = self._sim.state
        dim = st.pos.shape[1]
        out: dict[str, tuple] = {}
        for k, wid in enumerate(self._sim.wall_ids):
            pts, vel = out.get(wid, ([], st.W.vel[k, :dim].copy()))
            if dim == 2:
                if not pts:
                    pts.append(st.W.geo[k, 0:2].copy())
                pts.append(st.W.geo[k, 3:5].copy())
            else:
                pts.append(st.W.geo[k].copy())
            out[wid] = (pts, vel)
        return {w: (np.array(p), v) for w, (p, v) in out.items()}

    @property
    def contacts(self) -> int:
        from granflow.engine.constants import I_NCONTACTS

        return int(self._sim.state.sim_i[I_NCONTACTS])

    @property
    def wall_contacts(self) -> int:
        from granflow.engine.constants import I_NWCONTACTS

        return int(self._sim.state.sim_i[I_NWCONTACTS])

    def kinetic_energy(self) -> float:
        return self._sim.kinetic_energy()

    def energies(self) -> dict[str, float]:
        if not self._sim.selection.energy:
            raise RuntimeError("energies() needs energy bookkeeping: add the 'energy' "
                               "diagnostic to the config")
        return self._sim.energies()


class HookOutput:
    """Where a hook writes: rows of scalars, or whole datasets."""

    def __init__(self, name: str):
        self.name = name
        self.rows: list[dict[str, float]] = []
        self.datasets: list[tuple[str, str, dict]] = []  # (kind, name, columns)

    def record(self, **scalars: float) -> None:
        self.rows.append({k: float(v) for k, v in scalars.items()})

    def table(self, name: str, columns: dict) -> None:
        self.datasets.append(("table", name, {k: np.asarray(v) for k, v in columns.items()}))

    def timeseries(self, name: str, columns: dict) -> None:
        self.datasets.append(("timeseries", name, {k: np.asarray(v) for k, v in columns.items()}))

    def columns(self) -> dict[str, np.ndarray]:
        keys: list[str] = []
        for r in self.rows:
            keys += [k for k in r if k not in keys]
        return {k: np.array([r.get(k, np.nan) for r in self.rows]) for k in keys}


class PythonHook(Diagnostic):
    """Call a user's Python function at an interval with a read-only view of the state."""

    name = "python"
    Params = PythonHookParams
    state_attrs = ("output", "calls")  # a hook's own module-level state is not saved
    examples = ({"params": {"function": "granflow.testing.hooks:probe", "every_steps": 50,
                            "name": "probe"}},)

    def __init__(self, params, sim):
        super().__init__(params, sim)
        self.interval_steps = params.steps(sim.dt, max(1, sim.n_steps // 100))
        self.fn = load_function(params.function)
        self.start_fn = load_function(params.function, params.on_start) if params.on_start \
            else None
        self.finish_fn = load_function(params.function, params.on_finish) if params.on_finish \
            else None
        self.output = HookOutput(params.name)
        self.calls = 0

    def _call(self, fn, sim):
        try:
            fn(StateView(sim), self.output, **self.params.kwargs)
        except Exception as exc:
            where = self.params.function.rpartition(":")[0]
            raise HookError(f"python diagnostic '{self.params.name}': {where}:{fn.__name__} "
                            f"raised {type(exc).__name__}: {exc} (at step {sim.step}, "
                            f"t = {sim.time:.6g} s)") from exc

    def start(self, sim):
        if self.start_fn:
            self._call(self.start_fn, sim)

    def sample(self, sim):
        self._call(self.fn, sim)
        self.calls += 1

    def finish(self, sim, out):
        if self.finish_fn:
            self._call(self.finish_fn, sim)
        self.write(sim, out)

    def write(self, sim, out):
        if out is None:
            return
        if self.output.rows:
            out.timeseries(self.params.name, self.output.columns(), units="SI",
                           description=f"rows recorded by {self.params.function}")
        for kind, name, cols in self.output.datasets:
            getattr(out, kind)(name, cols, description=f"written by {self.params.function}")

    def measured(self):
        if not self.output.rows:
            return {}
        return {f"{self.params.name}.{k}": v for k, v in self.output.rows[-1].items()}

    def save_state(self):
        o = self.output
        return {"calls": self.calls, "output": {"name": o.name, "rows": o.rows,
                                                "datasets": o.datasets}}

    def restore_state(self, state):
        self.calls = state["calls"]
        o = HookOutput(state["output"]["name"])
        o.rows = state["output"]["rows"]
        o.datasets = [tuple(d) for d in state["output"]["datasets"]]
        self.output = o

    def report(self):
        return [f"python hook {self.params.function}: {self.calls} call(s), "
                f"{len(self.output.rows)} row(s) recorded"]
