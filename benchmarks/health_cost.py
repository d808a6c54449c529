"""Cost of the run-health checks between chunks (granflow.engine.health) on a 3D bed.

    python benchmarks/health_cost.py [--spheres 10000] [--steps 200] [--repeat 20]

Packs the spheres at random into a periodic box over a floor (Hooke + linear_history, gravity,
the energy accounting on, so that every check runs), lets them fall for ``--steps`` steps so
that the pair list holds contacts, then times one ``HealthMonitor.check()`` (median of
``--repeat``) against one step of the cycle. The run loop sizes its chunks to about 0.2 s of
kernel time, and checks once per chunk: the printed fraction is the checks' share of a run.
"""
from __future__ import annotations

import argparse
import math
import statistics
import time

from granflow.config import validate
from granflow.engine import health
from granflow.engine.slot_simulation import SlotSimulation

CHUNK_SECONDS = 0.2  # what Simulation.run aims a chunk at (between 0.1 and 0.4 s)


def bed(n: int, steps: int) -> dict:
    side = (n * 4.0 / 3.0 * math.pi * 0.0045**3 / 0.3) ** (1 / 3)  # a cube 30 % solid (m)
    return {
        "dimension": 3, "gravity": [0, 0, -9.81], "threads": 1,
        "domain": {"periodic_x": [0, side], "periodic_y": [0, side]},
        "materials": {"g": {"density": 2500.0, "friction": 0.5, "kn": 2e5, "kt": 2e5}},
        "contact": {"normal": {"kind": "hooke"}, "tangential": {"kind": "linear_history"}},
        "pack": {"region": {"kind": "box", "lo": [0, 0, 0.0], "hi": [side, side, side]},
                 "radius": {"kind": "uniform", "lo": 0.004, "hi": 0.005}, "count": n,
                 "material": "g", "velocity": [0.0, 0.0, -1.0]},
        "walls": [{"id": "floor", "plane": {"point": [0, 0, 0], "normal": [0, 0, 1]},
                   "material": "g"}],
        "integration": {"dt": 2e-6, "steps": steps + 1000},
        "diagnostics": [{"kind": "energy", "every_steps": 50}],
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--spheres", type=int, default=10_000)
    ap.add_argument("--steps", type=int, default=200)
    ap.add_argument("--repeat", type=int, default=20)
    a = ap.parse_args()
    sim = SlotSimulation(validate(bed(a.spheres, a.steps)))
    sim.compile()
    sim.advance(a.steps)
    t0 = time.perf_counter()
    sim.advance(a.steps)
    per_step = (time.perf_counter() - t0) / a.steps
    monitor = health.HealthMonitor(sim)
    times = []
    for _ in range(a.repeat):
        t0 = time.perf_counter()
        monitor.check()
        times.append(time.perf_counter() - t0)
    check = statistics.median(times)
    pairs = int(sim.state.sim_i[1])
    print(f"{len(sim.state.pos)} spheres, {pairs} candidate pairs, one thread")
    print(f"one step of the cycle: {1e3 * per_step:.3g} ms "
          f"({1e9 * per_step / len(sim.state.pos):.3g} ns per particle-step)")
    print(f"one health check: {1e3 * check:.3g} ms (median of {a.repeat}) = "
          f"{check / per_step:.3g} steps")
    print(f"share of a run checked every {CHUNK_SECONDS} s chunk: "
          f"{100 * check / (CHUNK_SECONDS + check):.3g} %")


if __name__ == "__main__":
    main()
