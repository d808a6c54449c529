"""Variants of the fused cycle (copies of ``granflow/engine/cycle.py``, edited) side by side in
one process, on the shared benchmark beds: whole steps timed in alternating rounds, so that the
machine's drift (tens of per cent within minutes on a shared machine) hits every variant alike.

    cp granflow/engine/cycle.py /somewhere/old.py     # before the change
    python benchmarks/cycle_ab.py /somewhere/old.py granflow/engine/cycle.py \
        [--dim 3] [--beds agitated,static] [--size 10k] [--threads 1] [--steps 200] [--rounds 5]

A variant must fit the engine it runs in (the same bundles and step loop, engine/loop.py):
this compares changes to the fused cycle alone. Prints, per variant and bed, wall and CPU ns
per particle-step (minimum and median over the rounds).
"""
from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from vs_lammps import granflow_raw  # noqa: E402


def renderer(path: Path):
    """fuse.render for the cycle source in ``path`` (the selection block written as usual)."""
    from granflow.engine import fuse

    def render(sel):
        head, rest = path.read_text().split(fuse.BEGIN, 1)
        _, tail = rest.split(fuse.END, 1)
        return head + fuse.selection_block(sel) + tail
    return render


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("variants", nargs="+", type=Path, help="cycle.py variants")
    ap.add_argument("--dim", type=int, choices=(2, 3), default=3)
    ap.add_argument("--beds", default="agitated,static")
    ap.add_argument("--size", default="10k")
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--steps", type=int, default=200, help="steps per timed round")
    ap.add_argument("--rounds", type=int, default=5)
    a = ap.parse_args(argv)
    os.environ["NUMBA_NUM_THREADS"] = str(a.threads)  # before numba is imported
    from granflow.config import validate
    from granflow.engine import fuse
    from granflow.experiment import build_simulation

    original = fuse.render
    sims = {}
    for path in a.variants:
        fuse.render = renderer(path)
        for bed in a.beds.split(","):
            sim = build_simulation(validate(granflow_raw(a.dim, a.size, bed, 10**8, a.threads)))
            sim.compile()
            print(f"{path.name} {bed}: compile {sim.compile_seconds:.1f} s", flush=True)
            sim.start_diagnostics()
            sim.advance(a.steps)  # warm-up (and the first re-sort)
            sims[path.name, bed] = sim
    fuse.render = original
    times = {k: [] for k in sims}
    for _ in range(a.rounds):
        for key, sim in sims.items():
            n = len(sim.state.P.rad)
            t0, c0 = time.perf_counter(), time.process_time()
            sim.advance(a.steps)
            scale = 1e9 / (a.steps * n)
            times[key].append(((time.perf_counter() - t0) * scale,
                               (time.process_time() - c0) * scale))
    print(f"{a.dim}D {a.size}, {a.threads} thread(s), {a.rounds} rounds of {a.steps} steps:")
    for (name, bed), v in times.items():
        wall = sorted(t[0] for t in v)
        cpu = sorted(t[1] for t in v)
        print(f"  {name:>20} {bed:>9}: wall ns per particle-step min {wall[0]:.1f} median "
              f"{wall[len(wall) // 2]:.1f}; CPU min {cpu[0]:.1f}")


if __name__ == "__main__":
    main()
