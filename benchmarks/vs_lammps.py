"""granflow and LAMMPS side by side on the settled benchmark bed, in one invocation.

    python benchmarks/vs_lammps.py [--sizes 1k,10k,100k] [--steps 5000] [--warmup 2000]
                                   [--threads 1,2] [--no-lammps] [--compile]

For each bed size both codes run the same model (Hooke, contact kn = kt = 5e7 N/m, friction 0.3,
LAMMPS's mass-proportional normal dashpot gamma_n = 2.0555e5 1/s, Coulomb limit on the total
normal force, gravity, dt = 2.5e-7 s) from the same static bed; printed: particle-steps/s of
each at 1 and 2 threads/ranks and their ratio, memory per disk, the time per step split into
neighbour search / contact forces / gather+walls+integration, a settledness guard (kinetic
energy and mean coordination before and after), and (``--compile``) the kernel compile time
cold and cached. A force check compares granflow's contact forces with LAMMPS's ``run 0``
forces on the 1k bed, disk by disk.

LAMMPS: ``apt-get install lammps`` (Debian, with GRANULAR; ``mpirun`` comes with it). Without
``lmp`` on the PATH the harness says so and reports granflow's figures alone. The LAMMPS deck is
``benchmarks/lammps/in.bench_bed`` (the shared benchmark deck). Prints figures; asserts nothing.
"""
from __future__ import annotations

import argparse
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

import numpy as np  # noqa: E402
from beds import lammps_equivalent_config, write_lammps_data  # noqa: E402

SIZES = {"1k": 1, "10k": 10, "100k": 100, "1m": 1000}
_ENV_AT_START = {k: v for k, v in os.environ.items() if k.startswith("OMP_")}


def run_granflow(tiles: int, steps: int, warmup: int, threads: int) -> dict:
    """Run in this process; returns throughput, phase split, memory and guard figures."""
    from granflow.config import validate
    from granflow.engine.layout import I_NCONTACTS, I_NREBUILDS
    from granflow.engine.simulation import Simulation

    raw = lammps_equivalent_config(tiles, steps=warmup + steps)
    raw["threads"] = threads
    sim = Simulation(validate(raw))
    st = sim.state
    n = len(st.pos)
    sim.compile()
    ke0 = sim.kinetic_energy()
    sim.advance(warmup)
    z0 = 2 * st.sim_i[I_NCONTACTS] / n
    r0 = st.sim_i[I_NREBUILDS]
    t0 = time.perf_counter()
    sim.advance(steps)
    wall = time.perf_counter() - t0
    out = {"n": n, "threads": threads, "pss": n * steps / wall, "us_per_step": wall / steps * 1e6,
           "rebuilds": int(st.sim_i[I_NREBUILDS] - r0), "bytes_per_disk": st.nbytes() / n,
           "ke0": ke0, "ke1": sim.kinetic_energy(), "z0": z0,
           "z1": 2 * st.sim_i[I_NCONTACTS] / n, "vmax": float(np.abs(st.vel).max())}
    out.update(phase_split(sim))
    return out


def phase_split(sim, reps: int = 50) -> dict:
    """Time the kernel's phases by calling them one by one (on the live state)."""
    from granflow.engine import neighbours
    from granflow.engine.layout import I_NPAIRS, I_NWPAIRS, I_REBUILD

    k = sim.kernel
    st = sim.state
    args = dict(zip(_run_chunk_names(k), st.kernel_args(sim.tables), strict=True))
    chunk = np.zeros((k.NCHUNK, 5))

    def pair_pass():
        k.pair_forces(*(args[a] if a != "chunk" else chunk for a in _arg_names(k.pair_forces)))

    def particle_pass():
        k.particle_pass(*(args[a] if a != "chunk" else chunk
                          for a in _arg_names(k.particle_pass)))

    rebuild_names = _arg_names(neighbours.rebuild)

    def rebuild():
        st.sim_i[I_REBUILD] = 1
        neighbours.rebuild(*(args[a] for a in rebuild_names))
        neighbours.build_csr(len(st.pos), args["p_i"], args["p_j"], st.sim_i[I_NPAIRS],
                             args["q_i"], st.sim_i[I_NWPAIRS], args["istart"], args["jstart"],
                             args["jlist"], args["wstart"])

    timings = {}
    for name, fn, r in (("t_rebuild_us", rebuild, 5), ("t_forces_us", pair_pass, reps),
                        ("t_particles_us", particle_pass, reps)):
        fn()
        t0 = time.perf_counter()
        for _ in range(r):
            fn()
        timings[name] = (time.perf_counter() - t0) / r * 1e6
    return timings


def _arg_names(fn) -> list[str]:
    code = fn.py_func.__code__
    return list(code.co_varnames[: code.co_argcount])


def _run_chunk_names(k) -> list[str]:
    return _arg_names(k.run_chunk)[1:]


def lammps_log(workdir: Path, deck: str, tag: str, steps: int, ranks: int,
               variables: dict | None = None) -> str:
    """Run ``lammps/DECK`` in workdir/run on ``ranks`` MPI ranks; returns its screen output."""
    cmd = [shutil.which("lmp"), "-in", str(HERE / "lammps" / deck), "-var", "tag", tag,
           "-var", "nsteps", str(steps), "-log", "none"]
    for k, v in (variables or {}).items():
        cmd += ["-var", k, str(v)]
    if ranks > 1:
        cmd = ["mpirun", "--allow-run-as-root", "--bind-to", "core", "-np", str(ranks), *cmd]
    logf = workdir / f"lmp_{deck}_{tag}_{ranks}.txt"
    # LAMMPS gets the environment granflow found, not the OpenMP settings granflow made for its
    # own threads (a spinning wait policy would slow MPI ranks pinned to the same cores)
    env = {k: v for k, v in os.environ.items() if k != "OMP_WAIT_POLICY"}
    env.update(_ENV_AT_START)
    env["OMP_NUM_THREADS"] = "1"
    with open(logf, "w") as f:
        subprocess.run(cmd, cwd=workdir / "run", stdout=f, stderr=subprocess.STDOUT, check=False,
                       env=env)
    return logf.read_text()


def loop_pss(log: str) -> float | None:
    """Particle-steps/s from the 'Loop time' of the timed (second) run, or None."""
    loops = re.findall(r"Loop time of ([0-9.eE+-]+) on \d+ procs for (\d+) steps with (\d+)", log)
    if len(loops) < 2:
        return None
    t, nsteps, atoms = loops[-1]
    return int(atoms) * int(nsteps) / float(t)


def run_lammps(workdir: Path, tag: str, steps: int, ranks: int) -> float | None:
    """LAMMPS particle-steps/s from the 'Loop time' of the timed run, or None."""
    return loop_pss(lammps_log(workdir, "in.bench_bed", tag, steps, ranks))


def deck_setup(deck: str) -> str:
    """A bench deck's set-up: everything before its 'compute ke' (no output, no runs)."""
    return (HERE / "lammps" / deck).read_text().split("compute ke")[0]


def lammps_dump(workdir: Path, setup: str, tag: str, columns: str, extra: str = "",
                run: str = "run 0") -> np.ndarray | None:
    """The per-atom dump columns (sorted by id, id dropped) of the last snapshot of ``run``
    after the deck set-up ``setup`` and the commands ``extra``; None if LAMMPS wrote none."""
    (workdir / "run" / "in.forces").write_text(
        setup + f"dump d all custom 1 forces.dump id {columns}\n"
        f"dump_modify d format float %.17g sort id\n{extra}{run}\n")
    dump = workdir / "run" / "forces.dump"
    dump.unlink(missing_ok=True)
    subprocess.run(["lmp", "-in", "in.forces", "-var", "tag", tag, "-log", "none"],
                   cwd=workdir / "run", capture_output=True, check=False)
    if not dump.exists():
        return None
    lines = dump.read_text().splitlines()
    start = max(i for i, line in enumerate(lines) if line.startswith("ITEM: ATOMS")) + 1
    return np.array([[float(v) for v in line.split()[1:]] for line in lines[start:]])


def force_check(workdir: Path) -> list[str]:
    """Contact forces of granflow vs LAMMPS ``run 0`` on the 1k bed: every ball-ball contact's
    force (LAMMPS compute pair/local) and every disk's resultant (contacts, floor, gravity)."""
    from granflow.config import validate
    from granflow.engine.simulation import Simulation

    f_lmp = lammps_dump(workdir, deck_setup("in.bench_bed"), "1k", "fx fy",
                        "compute pl all pair/local fx fy\n"
                        "compute pa all property/local patom1 patom2\n"
                        "dump dl all local 1 pairs.dump c_pa[1] c_pa[2] c_pl[1] c_pl[2]\n"
                        "dump_modify dl format float %.17g\n")
    if f_lmp is None:
        return ["force check: LAMMPS wrote no dump"]
    sim = Simulation(validate(lammps_equivalent_config(1, steps=1)))
    sim.advance(1)
    st = sim.state
    out = []
    pairs = workdir / "run" / "pairs.dump"
    if pairs.exists():
        lines = pairs.read_text().splitlines()
        start = next(i for i, line in enumerate(lines) if line.startswith("ITEM: ENTRIES")) + 1
        lmp_pairs = {}
        for line in lines[start:]:
            a, b, fx, fy = line.split()
            i, j = int(float(a)) - 1, int(float(b)) - 1
            sign = 1.0 if i < j else -1.0  # granflow stores the force on the lower index
            lmp_pairs[(min(i, j), max(i, j))] = (sign * float(fx), sign * float(fy))
        n = int(st.sim_i[1])
        # pf rows: force on i (fx, fy), tangential force, rolling torque
        ours = {(int(i), int(j)): (f[0], f[1]) for i, j, act, f in
                zip(st.pairs["i"][:n], st.pairs["j"][:n], st.pairs["act"][:n], st.pf[:n],
                    strict=True) if act}
        touching = {k for k, f in lmp_pairs.items() if f != (0.0, 0.0)}
        common = sorted(set(ours) & touching)
        diff = np.array([np.hypot(ours[k][0] - lmp_pairs[k][0], ours[k][1] - lmp_pairs[k][1])
                         for k in common])
        mag = np.array([np.hypot(*lmp_pairs[k]) for k in common])
        from beds import LAMMPS_KN

        ulp = np.finfo(float).eps * np.abs(st.pos).max()
        out.append(f"force check (1k bed, run 0): contacts granflow {len(ours)}, LAMMPS "
                   f"{len(touching)} (same set: {set(ours) == touching}); max |dF| / max |F| = "
                   f"{diff.max() / mag.max():.2e}; largest relative difference of one contact "
                   f"{(diff / mag).max():.2e} (a {mag[np.argmax(diff / mag)]:.1e} N contact); "
                   f"as an overlap, max |dF|/kn = {diff.max() / LAMMPS_KN:.1e} m = "
                   f"{diff.max() / LAMMPS_KN / ulp:.2g} ulp of the coordinates: the overlap "
                   "R_i + R_j - |r_i - r_j| is a difference of nearly equal numbers and rounds "
                   "differently in the two codes (periodic images especially)")
    scale = np.abs(f_lmp).max()
    err = np.abs(st.frc - f_lmp).max() / scale
    out.append(f"force check: resultant per disk (contacts + floor + gravity, nearly cancelling "
               f"in the static bed): max |dF| / max |F| = {err:.2e}")
    return out


def compile_times(tiles: int) -> str:
    """Cold (empty numba and kernel caches) and cached compile time, in fresh processes."""
    code = (f"import sys, json; sys.path.insert(0, {str(HERE)!r}); from beds import "
            "lammps_equivalent_config; from granflow.config import validate; from "
            "granflow.engine.simulation import Simulation; s = Simulation(validate("
            f"lammps_equivalent_config({tiles}, steps=10))); "
            "print(json.dumps([s.compile(), s.compile_cached]))")
    env = dict(os.environ, NUMBA_CACHE_DIR=tempfile.mkdtemp(), GRANFLOW_CACHE_DIR=tempfile.mkdtemp())
    res = []
    for _ in range(2):
        p = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True)
        res.append(json.loads(p.stdout.strip().splitlines()[-1]))
    return (f"kernel compile: cold {res[0][0]:.2f} s; cached {res[1][0]:.2f} s "
            f"(cache hit: {res[1][1]})")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--sizes", default="1k,10k,100k")
    ap.add_argument("--steps", type=int, default=5000)
    ap.add_argument("--warmup", type=int, default=2000)
    ap.add_argument("--threads", default="1,2")
    ap.add_argument("--no-lammps", action="store_true")
    ap.add_argument("--compile", action="store_true", help="also measure compile times")
    args = ap.parse_args()
    threads = [int(t) for t in args.threads.split(",")]
    have_lammps = shutil.which("lmp") is not None and not args.no_lammps
    if not have_lammps and not args.no_lammps:
        print("LAMMPS not found (no 'lmp' on PATH): install it with `apt-get install lammps`; "
              "reporting granflow's figures only")
    work = Path(tempfile.mkdtemp(prefix="granflow-bench-"))
    (work / "data").mkdir()
    (work / "run").mkdir()
    if args.compile:
        print(compile_times(10))
    rows = []
    for tag in args.sizes.split(","):
        tiles = SIZES[tag]
        write_lammps_data(work / "data" / f"bed_{tag}.data", tiles)
        for t in threads:
            g = run_granflow(tiles, args.steps, args.warmup, t)
            lmp = run_lammps(work, tag, args.steps, t) if have_lammps else None
            rows.append((tag, g, lmp))
            ratio = f"{g['pss'] / lmp:.2f}x" if lmp else "-"
            print(f"{tag:>5} N={g['n']:>7} {t} thread(s)/rank(s): granflow {g['pss']:.3e} "
                  f"particle-steps/s ({g['us_per_step']:.0f} us/step), LAMMPS "
                  f"{lmp or float('nan'):.3e}, ratio {ratio}", flush=True)
            print(f"      split per step: forces {g['t_forces_us']:.0f} us, gather+walls+"
                  f"integration {g['t_particles_us']:.0f} us; one rebuild "
                  f"{g['t_rebuild_us']:.0f} us x {g['rebuilds']} rebuilds; "
                  f"memory {g['bytes_per_disk']:.0f} B/disk", flush=True)
            print(f"      settled: KE {g['ke0']:.2e} -> {g['ke1']:.2e} J, coordination "
                  f"{g['z0']:.3f} -> {g['z1']:.3f}, max |v| {g['vmax']:.1e} m/s", flush=True)
    if have_lammps:
        write_lammps_data(work / "data" / "bed_1k.data", 1)
        print("\n".join(force_check(work)))
    print(f"(work files in {work})")


if __name__ == "__main__":
    main()
