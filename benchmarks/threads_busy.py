"""One thread against two, on a quiet machine and beside one competing CPU-bound process.

    python benchmarks/threads_busy.py [--tiles 4] [--steps 4000] [--warmup 500]

The 2D benchmark bed (``beds.bed_config``, 999 disks per tile) on the slot engine (the
whole-law short form translated by ``slots_from_whole_law``). Each case builds a fresh
simulation, so granflow's thread choice (engine/threads.py) is made with the competitor
already running:

- ``1 thread``: ``threads: 1`` (the serial cycle);
- ``2 threads, fixed``: ``threads: 2`` with ``GRANFLOW_ADAPT_THREADS=0`` (the parallel cycle on
  two threads whatever the load);
- ``2 threads asked``: ``threads: 2`` with granflow's reduction on (the default): fewer
  threads where other processes keep the cores busy.

The competitor is ``python -c "while True: pass"``, started before the case and stopped after.
Prints particle-steps per second, the threads that ran and the layer; asserts nothing. On a
shared machine the figures move with whatever else runs: say so when quoting them.
"""
from __future__ import annotations

import argparse
import os
import subprocess
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from beds import bed_config  # noqa: E402


def build(tiles: int, steps: int, threads: int):
    from granflow.config import validate
    from granflow.config.presets import slots_from_whole_law
    from granflow.engine.slot_simulation import SlotSimulation

    raw = bed_config(tiles, steps=steps)
    raw["threads"] = threads
    return SlotSimulation(validate(slots_from_whole_law(raw)))


def measure(tiles: int, steps: int, warmup: int, threads: int, adapt: bool) -> dict:
    os.environ["GRANFLOW_ADAPT_THREADS"] = "1" if adapt else "0"
    sim = build(tiles, warmup + steps, threads)
    sim.compile()
    sim.advance(warmup)
    t0 = time.perf_counter()
    sim.advance(steps)
    wall = time.perf_counter() - t0
    from granflow.engine.threads import launched_layer

    return {"pss": len(sim.state.pos) * steps / wall, "threads": sim.threads,
            "parallel": sim.selection.parallel, "layer": launched_layer() or "-",
            "note": sim.thread_choice.note, "n": len(sim.state.pos)}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--tiles", type=int, default=4, help="bed tiles (999 disks each)")
    ap.add_argument("--steps", type=int, default=4000, help="timed steps per case")
    ap.add_argument("--warmup", type=int, default=500, help="untimed steps before timing")
    args = ap.parse_args()
    cases = [("1 thread", 1, False), ("2 threads, fixed", 2, False), ("2 threads asked", 2, True)]
    for _, threads, _adapt in cases:  # compile (or load) both cycles before timing anything
        os.environ["GRANFLOW_ADAPT_THREADS"] = "0"
        build(args.tiles, 10, threads).compile()
    print(f"load average at start: {' '.join(f'{v:.2f}' for v in os.getloadavg())}; "
          f"usable cores: {len(os.sched_getaffinity(0))}")
    results = {}
    for busy in (False, True):
        competitor = (subprocess.Popen([sys.executable, "-c", "while True: pass"])
                      if busy else None)
        try:
            if competitor is not None:
                time.sleep(1.0)  # let it take its core
            for label, threads, adapt in cases:
                r = measure(args.tiles, args.steps, args.warmup, threads, adapt)
                results[(busy, label)] = r
                where = "beside 1 busy process" if busy else "quiet"
                print(f"{where:22s} {label:17s}: {r['pss']:.3e} particle-steps/s on "
                      f"{r['threads']} thread(s), {'parallel' if r['parallel'] else 'serial'} "
                      f"cycle, layer {r['layer']}" + (f"  [{r['note']}]" if r["note"] else ""))
        finally:
            if competitor is not None:
                competitor.kill()
                competitor.wait()
    n = next(iter(results.values()))["n"]
    print(f"bed: {n} disks, {args.steps} timed steps per case")
    for busy in (False, True):
        one = results[(busy, "1 thread")]["pss"]
        fixed = results[(busy, "2 threads, fixed")]["pss"]
        asked = results[(busy, "2 threads asked")]["pss"]
        print(f"{'busy' if busy else 'quiet'}: 2 threads fixed / 1 thread = {fixed / one:.2f}; "
              f"2 threads asked (granflow's choice) / 1 thread = {asked / one:.2f}")


if __name__ == "__main__":
    main()
