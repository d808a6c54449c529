"""Cost before commitment: what a run will take (particles, steps, wall time, memory), said
before any work, and a confirmation for a large one (docs/reliability.md).

The run-time estimate is particles x steps x a cost per particle-step measured on the project's
benchmark beds (docs/performance.md: about 60 ns in 2D and 160 ns in 3D on one thread of a
2-core machine, two threads about 1.5 x faster). It is a rough figure: a denser bed, more
contacts per particle or a costlier sub-model takes longer; the progress line's ETA, measured
as the run goes, is the precise one. Packing spheres (``pack:``, pure Python) adds about
0.2 ms per sphere. Memory: the engine state per particle from the same page (720 bytes per
disk, 2.5 kB per sphere).

A run estimated above ``ASK_SECONDS`` of wall time or above ``ASK_MEMORY_FRACTION`` of the
machine's memory asks for confirmation on a terminal, or needs ``--yes`` (off a terminal it is
refused: :class:`CostRefused`, exit code 2). For a generated bed (``pack:``) the count is
known before the spheres are placed, so such a bed is stopped before it is generated.
"""
from __future__ import annotations

import os
import sys
from collections.abc import Callable
from dataclasses import dataclass

COST_PER_PARTICLE_STEP = {2: 60e-9, 3: 160e-9}  # s on one thread (docs/performance.md)
BYTES_PER_PARTICLE = {2: 720, 3: 2500}
PACK_SECONDS_PER_SPHERE = 2e-4  # the pure-Python random packing (pack3d), measured
THREAD_GAIN = 0.5               # each thread beyond the first adds half a thread's speed
ASK_SECONDS = 3600.0
ASK_MEMORY_FRACTION = 0.5


class CostRefused(ValueError):
    """A large run not confirmed (bad input: exit code 2, before any work)."""


def machine_memory() -> int | None:
    """Physical memory in bytes (None where the system does not say)."""
    try:
        return os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    except (AttributeError, OSError, ValueError):
        return None


@dataclass(frozen=True)
class Estimate:
    particles: int
    steps: int | None        # None: not known yet (dt: auto needs the built particles)
    dim: int
    threads: int
    generate: int = 0        # spheres still to be packed

    @property
    def seconds(self) -> float | None:
        """Estimated wall time (s) of the packing plus the cycle (None: steps unknown)."""
        pack = self.generate * PACK_SECONDS_PER_SPHERE
        if self.steps is None:
            return pack or None
        speed = 1.0 + THREAD_GAIN * (self.threads - 1)
        return pack + self.particles * self.steps * COST_PER_PARTICLE_STEP[self.dim] / speed

    @property
    def memory(self) -> int:
        """Estimated memory of the engine state (bytes)."""
        return self.particles * BYTES_PER_PARTICLE[self.dim]

    def line(self) -> str:
        steps = f"{self.steps} steps" if self.steps is not None else "steps not known yet"
        t = self.seconds
        what = "packing and run" if self.generate else "run"
        time = f"about {_duration(t)} ({what})" if t is not None else "time not known yet"
        return (f"cost estimate: {self.particles} particles, {steps}; {time} on "
                f"{self.threads} thread(s), memory about {_bytes(self.memory)}")

    def too_large(self) -> list[str]:
        """Why this run needs a confirmation (empty: it does not)."""
        why = []
        t = self.seconds
        if t is not None and t > ASK_SECONDS:
            why.append(f"the estimated wall time {_duration(t)} is above {_duration(ASK_SECONDS)}")
        total = machine_memory()
        if total and self.memory > ASK_MEMORY_FRACTION * total:
            why.append(f"the estimated memory {_bytes(self.memory)} is above "
                       f"{ASK_MEMORY_FRACTION:.0%} of this machine's {_bytes(total)}")
        return why


def planned(cfg, threads: int) -> Estimate | None:
    """The estimate from the config alone, before any particle is generated: for a packed bed
    (``pack:``) only, whose count is known before its spheres are placed."""
    if getattr(cfg, "pack", None) is None:
        return None
    from granflow.geometry.pack3d import planned_count

    n = planned_count(cfg.pack)
    integ = cfg.integration
    steps = integ.steps
    if steps is None and integ.dt != "auto":
        steps = max(1, round(integ.duration / float(integ.dt)))
    return Estimate(n, steps, cfg.dimension, threads, generate=n)


def of_simulation(sim) -> Estimate:
    """The estimate of a built run (its particles and the steps still to go)."""
    return Estimate(len(sim.state.pos), sim.n_steps - sim.step, sim.state.pos.shape[1],
                    sim.threads)


def confirmation(yes: bool, stdin=None, stderr=None) -> Callable[[Estimate], bool]:
    """A ``confirm(estimate)`` for ``run_experiment``: True when the estimate needed a
    confirmation and got it (``yes``, or y on the terminal), False when it needed none; a
    refusal (n on the terminal, or no terminal without ``yes``) raises :class:`CostRefused`."""
    def confirm(est: Estimate) -> bool:
        why = est.too_large()
        if not why:
            return False
        if yes:
            return True
        inp = stdin or sys.stdin
        err = stderr or sys.stderr
        reason = "; ".join(why)
        if not getattr(inp, "isatty", lambda: False)():
            raise CostRefused(f"this run is large ({reason}): {est.line()}. Check the config "
                              "(units, counts, duration); pass --yes to run it without asking")
        err.write(f"{est.line()}\n{reason}. Run it? [y/N] ")
        err.flush()
        answer = inp.readline().strip().lower()
        if answer not in ("y", "yes"):
            raise CostRefused(f"not confirmed ({reason}); nothing was done")
        return True

    return confirm


def _duration(s: float) -> str:
    if s < 120:
        return f"{s:.3g} s"
    if s < 7200:
        return f"{s / 60:.3g} min"
    if s < 2 * 86400:
        return f"{s / 3600:.3g} h"
    return f"{s / 86400:.3g} days"


def _bytes(b: float) -> str:
    for unit, size in (("GB", 1e9), ("MB", 1e6), ("kB", 1e3)):
        if b >= size:
            return f"{b / size:.3g} {unit}"
    return f"{b:.0f} B"
