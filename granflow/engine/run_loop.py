"""The run loop: chunks of kernel steps between diagnostic samples, progress, checkpoints,
Ctrl-C / SIGTERM / SIGHUP, and the health monitor's checks; with the helpers the engine builds
on (step count, masses and inertias, particle order).

``RunLoop`` is a mix-in: an engine class provides ``compile()``, ``advance(n)``,
``drain_events()``, ``resort()``, ``state`` (with ``pos``), ``diagnostics``, ``n_steps``,
``step``, ``time``, ``slot_of``, ``next_sample``, ``started`` and ``stop_reason``
(``granflow.engine.slot_simulation.SlotSimulation``).
"""
from __future__ import annotations

import math
import signal
import threading
import time
from collections.abc import Callable

import numpy as np

from granflow.engine import threads


def set_mass_and_inertia(cfg, material_names, rad, mat, mass, inertia) -> None:
    """Fill mass (kg) and inertia (kg m^2) from radii, material indices and the config's mass
    model (sphere: 4/3 pi R^3 rho, 2/5 m R^2; disk: pi R^2 t rho, 1/2 m R^2). Python float
    arithmetic, particle by particle: numpy's power rounds differently in the last bit, and a
    chaotic bed would then not reproduce earlier runs."""
    rho = [cfg.materials[n].density or 0.0 for n in material_names]
    for k, (r, m_idx) in enumerate(zip(rad.tolist(), mat.tolist(), strict=True)):
        if cfg.mass_model.kind == "sphere":
            m = 4.0 / 3.0 * math.pi * r**3 * rho[m_idx]
            inertia[k] = 0.4 * m * r**2
        else:
            m = math.pi * r**2 * cfg.mass_model.thickness * rho[m_idx]
            inertia[k] = 0.5 * m * r**2
        mass[k] = m


class RunInterrupted(Exception):
    """Ctrl-C (SIGINT), SIGTERM or SIGHUP during ``Simulation.run``: the run stopped cleanly
    between two kernel chunks (after the checkpoint callback, if any, saved the state).
    ``signum`` is the signal's number (the CLI exits with 128 + signum)."""

    def __init__(self, message: str, signum: int = signal.SIGINT):
        super().__init__(message)
        self.signum = int(signum)


# the signals that stop a run cleanly, with a checkpoint: Ctrl-C, a batch scheduler's SIGTERM,
# a closed terminal's SIGHUP (where the platform has them)
STOP_SIGNALS = tuple(s for s in (getattr(signal, n, None) for n in ("SIGINT", "SIGTERM",
                                                                      "SIGHUP")) if s is not None)
FIRST_CHECKPOINT_AFTER = 60.0  # s of wall time: a first checkpoint early, then every checkpoint_every


def step_count(integ, dt: float) -> int:
    """The run's number of steps: ``integration.steps``, or duration / dt rounded; a duration
    that gives no finite count is a ValueError naming the key."""
    if integ.steps is not None:
        return integ.steps
    n = integ.duration / dt
    if not math.isfinite(n) or n > 2**62:
        raise ValueError(f"integration.duration = {integ.duration!r} s with dt = {dt:.4g} s is "
                         "not a finite number of steps; give a finite duration (s)")
    return max(1, round(n))


class RunLoop:
    """The run loop and its bookkeeping (the engine class mixes it in)."""

    SERIAL_BELOW = 1000  # particles; fewer run on one thread (a parallel region costs ~5 us)
    RESORT_BELOW = 1000  # particles; fewer are never re-sorted (nothing to gain)
    RESORT_EVERY = 50    # neighbour-list rebuilds between re-sorts

    # -- particle order -----------------------------------------------------------------------
    def slot(self, particle: int) -> int:
        """Where particle ``particle`` (its index in the config) sits in the state arrays now."""
        return int(self.slot_of[particle])

    def in_config_order(self, a: np.ndarray) -> np.ndarray:
        """A per-particle state array rearranged into config order."""
        return a[self.slot_of]

    def _thread_count(self, wanted: int | None) -> int:
        """Threads for the kernel: the config's, else all cores; one for small systems; fewer
        where other processes keep cores busy (engine/threads.py, kept in ``thread_choice``
        for the report). The results do not depend on it (fixed work chunks, fixed summation
        order)."""
        self.thread_choice = threads.choose_threads(wanted, len(self.state.pos),
                                                    self.SERIAL_BELOW)
        return self.thread_choice.count

    def request_stop(self, reason: str) -> None:
        """End the run at the current sampling point (e.g. a settling criterion was met)."""
        if self.stop_reason is None:
            self.stop_reason = reason

    def start_diagnostics(self) -> None:
        """Call every diagnostic's ``start``, schedule its first sample and do the run's first
        re-sort (once per run; a run restored from a checkpoint arrives started)."""
        if self.started:
            return
        spent = self.__dict__.setdefault("diagnostic_seconds", {})  # wall time per diagnostic
        for d in self.diagnostics:
            t0 = time.perf_counter()
            d.start(self)
            spent[d.name] = spent.get(d.name, 0.0) + time.perf_counter() - t0
        self.next_sample = [self.step + d.interval_steps if d.interval_steps else None
                            for d in self.diagnostics]
        self.started = True
        if len(self.state.pos) >= self.RESORT_BELOW:
            self.resort()

    def run(self, progress: Callable[[RunLoop], None] | None = None,
            progress_every: float = 1.0,
            checkpoint: Callable[[RunLoop], None] | None = None,
            checkpoint_every: float | None = None, until_step: int | None = None,
            monitor=None) -> None:
        """Run to the configured end (or to step ``until_step``, or until a diagnostic requests
        a stop), sampling diagnostics at their intervals; a later call continues from there.
        ``checkpoint(sim)`` is called a first time after ``min(checkpoint_every,
        FIRST_CHECKPOINT_AFTER)`` wall-clock seconds, then every ``checkpoint_every`` s, and
        on Ctrl-C, SIGTERM or SIGHUP, which then raise RunInterrupted; a second such signal
        interrupts at once (KeyboardInterrupt). ``monitor`` (a
        ``granflow.engine.health.HealthMonitor``) checks the state before the first step and
        after every chunk, and explains an engine error by a blow-up."""
        self.compile()
        self.start_diagnostics()
        if monitor:
            monitor.check(before_run=self.step == 0)
        interrupted: list[int] = []

        def on_signal(signum, frame):
            if interrupted:
                raise KeyboardInterrupt
            interrupted.append(signum)

        main = threading.current_thread() is threading.main_thread()
        previous = {s: signal.signal(s, on_signal) for s in STOP_SIGNALS} if main else {}
        chunk = 64
        spent = self.__dict__.setdefault("diagnostic_seconds", {})
        last_report = time.perf_counter()
        next_checkpoint = (last_report + min(checkpoint_every, FIRST_CHECKPOINT_AFTER)
                           if checkpoint_every else math.inf)
        end = self.n_steps if until_step is None else until_step
        try:
            while self.step < end and self.stop_reason is None:
                pending = [n for n in self.next_sample if n is not None]
                stop = min([end, self.step + chunk, *pending])
                t0 = time.perf_counter()
                try:
                    self.advance(stop - self.step)
                except Exception as exc:  # e.g. contacts vanished: the state blew up?
                    found = monitor.diagnose(exc) if monitor else None
                    if found is None:
                        raise
                    raise found from exc
                elapsed = time.perf_counter() - t0
                if monitor:
                    monitor.check()
                # chunks of ~0.2 s keep progress and Ctrl-C responsive without Python overhead;
                # the chunking never changes the results (re-sorts happen at rebuilds)
                if elapsed < 0.1:
                    chunk = min(chunk * 2, 1 << 20)
                elif elapsed > 0.4:
                    chunk = max(chunk // 2, 1)
                self.drain_events()
                for k, d in enumerate(self.diagnostics):
                    if self.next_sample[k] == self.step:
                        t_d = time.perf_counter()
                        d.sample(self)
                        spent[d.name] = spent.get(d.name, 0.0) + time.perf_counter() - t_d
                        self.next_sample[k] = self.step + d.interval_steps
                now = time.perf_counter()
                if progress and now - last_report >= progress_every:
                    progress(self)
                    last_report = now
                if interrupted:
                    if checkpoint:
                        checkpoint(self)
                    name = signal.Signals(interrupted[0]).name
                    raise RunInterrupted(f"interrupted ({name}) at step {self.step}, "
                                         f"t = {self.time:.6g} s", interrupted[0])
                if checkpoint and now >= next_checkpoint:
                    checkpoint(self)
                    next_checkpoint = time.perf_counter() + checkpoint_every
        finally:
            for s, handler in previous.items():
                signal.signal(s, handler)
        self.drain_events()
        if monitor:
            monitor.check(force=True)
