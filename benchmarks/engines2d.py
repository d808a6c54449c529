"""The two 2D engines side by side on the shared benchmark bed, in one invocation.

    python benchmarks/engines2d.py [--sizes 10k,100k] [--steps 2000] [--warmup 500]
                                   [--threads 1,2] [--agitated]

A short-form config (``contact_model: {kind: hooke}`` + ``damping``) now runs on the slot
engine (``granflow.config.validate`` translates it into slots); this prints what that costs or
gains against the whole-law engine the same config ran on before: particle-steps/s of each
and their ratio, per bed size and thread count, on the static bed or, with ``--agitated``,
the same bed given Gaussian random velocities (sigma 0.5 m/s: a dense granular gas cooling
on its floor). The model is the bed's PFC form (``beds.bed_config``: Hooke with shear
spring, viscous beta_n 0.2), which translates exactly (``vs_lammps.py`` writes LAMMPS's law
as slots, ``beds.lammps_contact``, and has no whole-law run). Each figure is the better of two timed
runs, in CPU time of the process on one thread (other load on the machine counts less) and
wall time on more. Prints figures; asserts nothing.

The whole-law engine is being retired: where ``granflow.engine.simulation`` no longer exists
the script says so and prints the slot engine's figures alone (the last comparison is in
docs/performance.md).
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from beds import bed_config  # noqa: E402

SIZES = {"1k": 1, "10k": 10, "100k": 100}


def whole_law_engine():
    """The whole-law engine's class, or None where it has been retired."""
    try:
        from granflow.engine.simulation import Simulation
    except ImportError:
        return None
    return Simulation


def measure(engine: str, tiles: int, steps: int, warmup: int, threads: int,
            agitated: bool) -> tuple[int, float, float]:
    """(disks, particle-steps/s, compile s) of one engine on the bed."""
    from granflow.config import validate
    from granflow.engine.slot_simulation import SlotSimulation

    raw = bed_config(tiles, steps=warmup + 2 * steps)
    raw["threads"] = threads
    cfg = validate(raw)
    if engine == "slots" and cfg.contact is None:
        raise SystemExit("the bed's config does not translate into slots")
    sim = SlotSimulation(cfg) if engine == "slots" else whole_law_engine()(cfg)
    vel = sim.state.vel
    n = len(vel)
    if agitated:
        vel[:] = np.random.default_rng(1).normal(0.0, 0.5, vel.shape)
    t0 = time.perf_counter()
    sim.compile()
    compile_s = time.perf_counter() - t0
    sim.start_diagnostics()
    sim.advance(warmup)
    best = 0.0
    for _ in range(2):
        t0 = time.perf_counter()
        c0 = time.process_time()
        sim.advance(steps)
        # one thread: CPU time (robust to other load on the machine); more: wall time
        spent = time.process_time() - c0 if threads == 1 else time.perf_counter() - t0
        best = max(best, n * steps / spent)
    return n, best, compile_s


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--sizes", default="10k,100k")
    ap.add_argument("--steps", type=int, default=2000)
    ap.add_argument("--warmup", type=int, default=500)
    ap.add_argument("--threads", default="1,2")
    ap.add_argument("--agitated", action="store_true")
    a = ap.parse_args(argv)
    import numba

    print(f"numba {numba.__version__}, threading layer set at first parallel run; "
          f"{'agitated' if a.agitated else 'static'} bed, {a.steps} steps x 2 after "
          f"{a.warmup} warm-up steps")
    both = whole_law_engine() is not None
    if not both:
        print("the whole-law engine (granflow.engine.simulation) is retired: slot engine only "
              "(the last comparison: docs/performance.md)")
    print(f"{'bed':>6} {'thr':>3} {'whole-law pss':>14} {'slots pss':>12} {'slots/whole':>11}")
    for size in a.sizes.split(","):
        for threads in (int(t) for t in a.threads.split(",")):
            n, slots, _ = measure("slots", SIZES[size], a.steps, a.warmup, threads, a.agitated)
            if both:
                _, whole, _ = measure("whole-law", SIZES[size], a.steps, a.warmup, threads,
                                      a.agitated)
                print(f"{n:>6} {threads:>3} {whole:>14.3e} {slots:>12.3e} "
                      f"{slots / whole:>11.2f}", flush=True)
            else:
                print(f"{n:>6} {threads:>3} {'-':>14} {slots:>12.3e} {'-':>11}", flush=True)


if __name__ == "__main__":
    main()
