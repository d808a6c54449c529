"""Compile time of a new plugin combination, cold and cached (issue targets: <= 10 s, <= 1 s).

Each measurement is a fresh Python process with its own empty kernel cache
(``GRANFLOW_CACHE_DIR``), so the fused cycle of the combination is compiled from scratch; the
combination-independent engine (neighbour rebuild, step loop, parallel passes) comes from
numba's cache once any run on the machine compiled it (run the script twice after an engine
edit: the first run pays for that too). The second process of each pair finds the fused cycle
in the cache. Prints wall and CPU seconds of ``SlotSimulation.compile`` and a Markdown table.

    python benchmarks/compile_time.py [--beds 3d,2d] [--threads 1,2]
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent


def _config(bed: str, threads: int):
    """The raw config of a bed: the shared 3D bench tile (1k spheres, Hooke + linear history
    + viscous, a floor plane) or the small 2D hopper (PFC Hooke short form, the hopper
    builder's walls, generated disks)."""
    if bed == "3d":
        sys.path.insert(0, str(HERE))
        from beds3d import SIZES3D, bed3d_config

        return bed3d_config(*SIZES3D["1k"], steps=10, threads=threads, vel=None)
    from granflow.config.loader import read_yaml

    raw = read_yaml(ROOT / "configs" / "hopper" / "small" / "fill.yaml")
    raw["threads"] = threads
    raw.pop("output", None)
    return raw


def worker(bed: str, threads: int) -> dict:
    from granflow.config import validate
    from granflow.experiment import build_simulation

    sim = build_simulation(validate(_config(bed, threads)))
    t0, c0 = time.perf_counter(), time.process_time()
    sim.compile()
    return {"wall": time.perf_counter() - t0, "cpu": time.process_time() - c0,
            "cached": bool(sim.compile_cached), "what": sim.selection.describe()}


def measure(bed: str, threads: int) -> tuple[dict, dict]:
    env = dict(os.environ, NUMBA_NUM_THREADS=str(max(2, threads)))
    with tempfile.TemporaryDirectory(prefix="granflow-compile-") as cache:
        env["GRANFLOW_CACHE_DIR"] = cache
        out = []
        for _ in range(2):
            res = subprocess.run([sys.executable, __file__, "--worker", bed, str(threads)],
                                 env=env, capture_output=True, text=True, cwd=ROOT, check=False)
            if res.returncode:
                raise SystemExit(f"worker {bed} threads={threads} failed:\n{res.stderr[-3000:]}")
            out.append(json.loads(res.stdout.strip().splitlines()[-1]))
    return out[0], out[1]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--beds", default="3d,2d", help="comma list of 3d, 2d")
    ap.add_argument("--threads", default="1,2", help="comma list of thread counts")
    ap.add_argument("--worker", nargs=2, help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.worker:
        print(json.dumps(worker(args.worker[0], int(args.worker[1]))))
        return
    rows = []
    for bed in args.beds.split(","):
        if bed not in ("3d", "2d"):
            raise SystemExit(f"--beds: unknown bed {bed!r}; allowed: 3d, 2d")
        for threads in (int(t) for t in args.threads.split(",")):
            cold, cached = measure(bed, threads)
            print(f"{bed} threads={threads}: cold {cold['wall']:.1f} s (CPU {cold['cpu']:.1f} s), "
                  f"cached {cached['wall']:.2f} s [{cold['what']}]", flush=True)
            rows.append((bed, threads, cold, cached))
    print("\n| bed | threads | cold (s, wall / CPU) | cached (s) |\n|---|---|---|---|")
    for bed, threads, cold, cached in rows:
        print(f"| {bed} | {threads} | {cold['wall']:.1f} / {cold['cpu']:.1f} | "
              f"{cached['wall']:.2f} |")


if __name__ == "__main__":
    main()
