"""Particle-steps per second of the slot engine on the settled 2D benchmark bed, and compile time.

    python benchmarks/throughput.py [--tiles 10] [--steps 10000] [--warmup 2000] [--cold]
                                    [--threads N] [--agitated]

Default: 10 tiles = 9,990 disks (the thesis vessel width), Hooke + shear spring + friction 0.3 +
normal viscous 0.2, dt 2.5e-7 s, written in the short form, which ``validate`` translates into
slots and ``build_simulation`` runs on the slot engine (as the CLI does). ``--cold`` compiles
into a fresh, empty kernel cache so the cold compile time is measured; otherwise the (possibly
cached) load time is reported. ``--threads`` sets the config's thread count (default: the
engine's choice); ``--agitated`` gives the bed Gaussian random velocities (sigma 0.5 m/s: a
dense granular gas cooling on its floor) before the warm-up. The timed figure is wall time;
on one thread the CPU time of the process is printed too (other load on the machine counts
less there). Prints the figures; asserts nothing.
"""
from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import numpy as np  # noqa: E402
from beds import bed_config  # noqa: E402


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--tiles", type=int, default=10)
    ap.add_argument("--steps", type=int, default=10000)
    ap.add_argument("--warmup", type=int, default=2000)
    ap.add_argument("--cold", action="store_true", help="measure a cold compile (empty cache)")
    ap.add_argument("--threads", type=int, default=None, help="kernel threads (default: auto)")
    ap.add_argument("--agitated", action="store_true",
                    help="random velocities (sigma 0.5 m/s) before the warm-up")
    args = ap.parse_args()
    if args.cold:
        os.environ["GRANFLOW_CACHE_DIR"] = tempfile.mkdtemp(prefix="granflow-cold-")
    from granflow.config import validate
    from granflow.engine.constants import I_NCONTACTS, I_NREBUILDS, I_NWCONTACTS
    from granflow.experiment import build_simulation

    t0 = time.perf_counter()
    raw = bed_config(args.tiles, steps=args.warmup + args.steps)
    if args.threads is not None:
        raw["threads"] = args.threads
    cfg = validate(raw)
    t_cfg = time.perf_counter() - t0
    sim = build_simulation(cfg)
    n = len(sim.state.pos)
    if args.agitated:
        sim.state.vel[:] = np.random.default_rng(1).normal(0.0, 0.5, sim.state.vel.shape)
    compile_s = sim.compile()
    ke0 = sim.kinetic_energy()
    sim.advance(args.warmup)
    st = sim.state
    coord0 = 2 * st.sim_i[I_NCONTACTS] / n
    rebuilds0 = st.sim_i[I_NREBUILDS]
    t0, c0 = time.perf_counter(), time.process_time()
    sim.advance(args.steps)
    wall = time.perf_counter() - t0
    cpu = time.process_time() - c0
    rate = n * args.steps / wall
    print(f"bed: {n} disks, {args.tiles} tiles, periodic in x; dt {sim.dt:g} s"
          f"{'; agitated (sigma 0.5 m/s)' if args.agitated else ''}; {sim.threads} thread(s)")
    print(f"config validation: {t_cfg:.2f} s")
    print(f"kernel {'load (cache hit)' if sim.compile_cached else 'compile (cold)'}: "
          f"{compile_s:.2f} s  [{sim.selection.describe()}]")
    print(f"timed: {args.steps} steps after {args.warmup} warm-up steps in {wall:.3f} s")
    print(f"throughput: {rate:.3e} particle-steps/s ({wall / args.steps * 1e6:.1f} us/step)")
    if sim.threads == 1:
        print(f"throughput in CPU time: {n * args.steps / cpu:.3e} particle-steps/s")
    print(f"neighbour rebuilds during timing: {st.sim_i[I_NREBUILDS] - rebuilds0}")
    print(f"state memory: {st.nbytes() / n:.0f} bytes per disk")
    print(f"settled check: kinetic energy {ke0:.3e} J -> {sim.kinetic_energy():.3e} J; "
          f"mean coordination {coord0:.3f} -> {2 * st.sim_i[I_NCONTACTS] / n:.3f}; "
          f"floor contacts {st.sim_i[I_NWCONTACTS]}; max |v| "
          f"{np.abs(st.vel).max():.3e} m/s")


if __name__ == "__main__":
    main()
