"""Is a run still physical? Checks made around the cycle, never inside it (docs/reliability.md).

- Before anything is compiled, :func:`check_timestep` refuses a fixed ``integration.dt`` above
  the stability limit (:func:`stability_limit`) unless ``integration.allow_unstable_dt`` is set.
- Between chunks of the cycle, :class:`HealthMonitor` looks for a state that has blown up:
  positions, velocities or spins that are not finite; a contact whose overlap exceeds
  ``MAX_OVERLAP`` of the smaller radius; a particle that moves more than ``MAX_STEP_FRACTION``
  of its radius in one step (a runaway speed: contacts are no longer resolved); and, where the
  energy diagnostic's accounting runs, energy created beyond all inputs (gravity, walls,
  constraints). It raises :class:`RunUnstable` naming the step, the time, the particles (by
  their index in the config) and the likely cause.
- :func:`drift_warning` flags an energy balance drift above ``DRIFT_WARN`` in the summary.

Every check is a few vectorised numpy passes over the particle and pair arrays: about half a
step of the cycle at 10k spheres (``benchmarks/health_cost.py``). Chunks last about 0.2 s but
end at every diagnostic sample; a check is skipped while it would take more than ``SHARE`` (2 %)
of the wall time since the previous one, so a blow-up is found within a few chunks.
"""
from __future__ import annotations

import math
import time

import numpy as np

from granflow.engine import constants as K
from granflow.engine.constants import FIX_REMOVED

# The slot engine's hints are accurate steps (t_c / 20 for Hooke, Hertz and linear_history,
# 1/50 of the stiffest branch's period for hysteretic and Luding). One linear contact goes
# unstable (leapfrog) at 2 sqrt(m_eff / k), 12.7 x a t_c / 20 hint; ten hints is t_c / 2, about
# three steps per contact: beyond it a contact is not resolved at all.
UNSTABLE_OVER_HINT = 10.0
MAX_OVERLAP = 0.5          # overlap / smaller radius beyond which a contact is a blow-up
START_OVERLAP_GROWTH = 1.25  # a run that starts overlapping may not overlap deeper than this
MAX_STEP_FRACTION = 0.5    # |v| dt / radius beyond which a particle outruns its contacts
ENERGY_GROWTH = 1.0        # energy created (balance growth) / largest energy term: a blow-up
DRIFT_WARN = 0.03          # balance drift / largest energy term flagged in the summary
SHOWN = 5                  # particles named in a message
SHARE = 0.02               # the checks' largest share of a run's wall time


class UnstableTimestep(ValueError):
    """A fixed dt above the stability limit (bad input: exit code 2, before compiling)."""


class RunUnstable(RuntimeError):
    """The state blew up during the run (exit code 3). ``step``, ``time`` (s) and
    ``particles`` (config indices) say where."""

    def __init__(self, message: str, step: int, time: float, particles: list[int]):
        super().__init__(message)
        self.step = step
        self.time = time
        self.particles = particles


def stability_limit(sim) -> tuple[float, str] | None:
    """(largest dt accepted without ``allow_unstable_dt``, s; how it is computed), or None when
    the run declares nothing to compute it from (no sub-model gives a time-step hint)."""
    hints = sim.timestep_hints()
    if not hints:
        return None
    key = min(hints, key=hints.get)
    return (UNSTABLE_OVER_HINT * hints[key],
            f"{UNSTABLE_OVER_HINT:g} x the smallest sub-model time-step hint, {key}'s "
            f"{hints[key]:.4g} s for the lightest particles")


def check_timestep(sim) -> str | None:
    """Refuse (:class:`UnstableTimestep`) a fixed ``integration.dt`` above the stability limit,
    unless ``integration.allow_unstable_dt`` is true: then a warning line is returned."""
    integ = sim.cfg.integration
    if integ.dt == "auto":
        return None
    found = stability_limit(sim)
    if found is None:
        return None
    limit, how = found
    if not sim.dt > limit * (1.0 + 1e-9):
        return None
    text = (f"integration.dt = {sim.dt:.4g} s is {sim.dt / limit:.3g} x the stability limit "
            f"{limit:.4g} s ({how})")
    if integ.allow_unstable_dt:
        return f"WARNING {text}; running anyway (integration.allow_unstable_dt: true)"
    raise UnstableTimestep(
        f"{text}: the run would blow up. Reduce integration.dt, or use dt: auto ("
        f"integration.safety x the smallest time-step hint), or set "
        "integration.allow_unstable_dt: true to run it anyway")


def _pairs(sim) -> tuple[np.ndarray, np.ndarray]:
    st = sim.state
    n = int(st.sim_i[K.I_NPAIRS])
    return st.pairs.i[:n], st.pairs.j[:n]


def _periodic(sim) -> list[tuple[int, float]]:
    """(axis, period length in m) of each periodic axis."""
    f, iv = sim.state.sim_f, sim.state.sim_i
    return [(a, f[K.F_PHI + a] - f[K.F_PLO + a]) for a in range(3) if iv[K.I_PER + a]]


def _third_party(sim):
    """'name from origin' of each plugin class the run uses that granflow does not ship."""
    classes = list(getattr(sim, "submodels", {}).values())
    classes += [c for c, _ in getattr(sim, "particle_dampings", ())]
    classes += [c for c, _ in getattr(sim, "dashpots", ())]
    classes += list(getattr(sim, "driver_classes", ()))
    law = getattr(sim, "law", None)
    classes += [law] if law is not None else []
    for cls in classes:
        origin = sim.registry.origin.get(cls, "?")
        if "entry point 'builtin'" not in origin:
            yield f"{getattr(cls, 'name', cls.__name__)} from {origin}"


class HealthMonitor:
    """Checks between chunks that a run has not blown up (module docstring)."""

    def __init__(self, sim):
        self.sim = sim
        self.energy = bool(getattr(sim.selection, "energy", False))
        self.balance0: float | None = None
        self.scale = 0.0
        self.checks = 0
        self.last_step: int | None = None
        self.t_last = -math.inf  # wall time (s) of the last check, and its cost (s)
        self.cost = 0.0
        self.overlap_limit: float | None = None
        cfg = sim.cfg
        self.may_start_overlapping = (getattr(cfg, "generate", None) is not None
                                      or cfg.start_from is not None or sim.step > 0)
        named = sorted(set(_third_party(sim)))
        self.plugins = (f" (plugins from outside granflow in this run: {'; '.join(named)})"
                        if named else "")

    def check(self, before_run: bool = False, force: bool = False) -> None:
        """Raise :class:`RunUnstable` when the state is not physical any more (``before_run``:
        the state the run starts from, before its first step; the pair list may not exist yet).
        Found in the first chunk of a new run, particles placed overlapping are a likely cause.
        Chunks end at every diagnostic sample, so they can be short: a check that would take
        more than ``SHARE`` of the wall time since the previous one is left to a later chunk
        (always made ``before_run`` and with ``force``, as at the end of the run)."""
        now = time.perf_counter()
        if not (before_run or force) and now - self.t_last < self.cost / SHARE:
            return
        try:
            self._check(before_run)
        finally:
            self.t_last = time.perf_counter()
            self.cost = self.t_last - now

    def _check(self, before_run: bool) -> None:
        sim = self.sim
        st = sim.state
        live = (st.fix & FIX_REMOVED) == 0  # fell into the sink
        self.checks += 1
        early, self.last_step = self.last_step == 0, sim.step
        placed = ("particles placed overlapping (check the positions and radii), or "
                  if early else "")
        bad = ~(np.isfinite(st.pos).all(axis=1) & np.isfinite(st.vel).all(axis=1)
                & np.isfinite(st.omg.reshape(len(st.omg), -1)).all(axis=1)) & live
        if bad.any():
            self._fail("positions, velocities or spins are not finite (NaN or inf)", bad,
                       "a time step too large for the contact stiffness, or a plugin (a "
                       "sub-model, damping or driver) returning NaN or inf" + self.plugins)
        self._check_overlaps(live, placed)
        speed = np.sqrt(np.einsum("ij,ij->i", st.vel, st.vel))
        fast = (speed * sim.dt > MAX_STEP_FRACTION * st.rad) & live
        if fast.any():
            k = int(np.argmax(np.where(fast, speed / st.rad, -np.inf)))
            self._fail(f"runaway speed: particle {self._name(k)} moves at {speed[k]:.4g} m/s, "
                       f"{speed[k] * sim.dt / st.rad[k]:.3g} of its radius per step (more than "
                       f"{MAX_STEP_FRACTION:g}): contacts are no longer resolved", fast,
                       f"{placed}a time step too large, an initial velocity far too high, or "
                       "a plugin returning a huge force")
        if self.energy and not before_run:
            self._check_energy()

    def _check_overlaps(self, live: np.ndarray, placed: str) -> None:
        """Contacts deeper than the overlap limit: ``MAX_OVERLAP``, or for a run that may
        start overlapping (a 2D bed generated by radius expansion, a run continued from a
        checkpoint) ``START_OVERLAP_GROWTH`` x its deepest overlap at the first check."""
        sim = self.sim
        st = sim.state
        i, j = _pairs(sim)
        if not len(i):
            return
        d = st.pos[j] - st.pos[i]
        for a, length in _periodic(sim):
            d[:, a] -= length * np.round(d[:, a] / length)
        dist = np.sqrt(np.einsum("ij,ij->i", d, d))
        ri, rj = st.rad[i], st.rad[j]
        depth = np.where(live[i] & live[j], (ri + rj - dist) / np.minimum(ri, rj), -np.inf)
        if self.overlap_limit is None:  # the first check with a pair list
            start = float(depth.max())
            self.overlap_limit = (max(MAX_OVERLAP, START_OVERLAP_GROWTH * start)
                                  if self.may_start_overlapping else MAX_OVERLAP)
        deep = depth > self.overlap_limit
        if deep.any():
            worst = int(np.argmax(depth))
            mask = np.zeros(len(st.pos), bool)
            mask[i[deep]] = mask[j[deep]] = True
            self._fail(f"overlap {depth[worst]:.3g} x the smaller radius (more than "
                       f"{self.overlap_limit:.3g}) between particles {self._name(i[worst])} "
                       f"and {self._name(j[worst])}", mask,
                       f"{placed}a time step too large for the contact stiffness, or a force "
                       "or driver far larger than the contacts hold")

    def _check_energy(self) -> None:
        e = self.sim.energies()
        scale = self.scale  # the largest energy term up to the previous check
        self.scale = max(scale, *[abs(v) for k, v in e.items() if k != "balance"])
        if self.balance0 is None:
            self.balance0 = e["balance"]
            return
        created = e["balance"] - self.balance0
        if scale > 0 and created > ENERGY_GROWTH * scale:
            st = self.sim.state
            ke = st.mass * np.einsum("ij,ij->i", st.vel, st.vel)
            top = np.zeros(len(ke), bool)
            top[np.argsort(ke)[-SHOWN:]] = True
            self._fail(f"energy growth: {created:.4g} J created beyond the work of gravity, "
                       f"walls and constraints (the largest energy term before was "
                       f"{scale:.4g} J)", top,
                       "a time step too large, or a plugin force that does work it does not "
                       "declare (the particles named have the most kinetic energy)")

    def _name(self, slot: int) -> int:
        return int(self.sim.ids[int(slot)])

    def _fail(self, what: str, mask: np.ndarray, cause: str) -> None:
        sim = self.sim
        ids = sorted(int(k) for k in sim.ids[np.flatnonzero(mask)])
        shown = ", ".join(map(str, ids[:SHOWN])) + (f" and {len(ids) - SHOWN} more"
                                                     if len(ids) > SHOWN else "")
        raise RunUnstable(f"the run blew up: {what}; particle(s) {shown} (config index); "
                          f"likely cause: {cause}", sim.step, sim.time, ids)

    def diagnose(self, exc: BaseException) -> RunUnstable | None:
        """After the engine raised (e.g. contacts vanished at a rebuild): the blow-up behind it,
        if the state shows one."""
        try:
            self.check(force=True)
        except RunUnstable as found:
            found.__cause__ = exc
            return found
        return None


def drift_warning(measured: dict[str, float]) -> str | None:
    """A warning line when the energy diagnostic's balance drifted more than ``DRIFT_WARN`` of
    the largest energy term (``energy.balance_error_relative``)."""
    rel = measured.get("energy.balance_error_relative")
    if rel is None or not (rel > DRIFT_WARN or math.isnan(rel)):
        return None
    return (f"WARNING energy balance drift {100 * rel:.3g} % of the largest energy term (more "
            f"than {100 * DRIFT_WARN:g} %): the results may not be trustworthy; reduce "
            "integration.dt (or integration.safety)")
