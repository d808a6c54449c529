"""granflow and LAMMPS side by side on the shared benchmark beds, at rest and in motion, in one
invocation.

    python benchmarks/vs_lammps.py [--dim 2|3] [--beds static,agitated,vibrated,discharge]
                                   [--sizes 10k] [--steps 20000] [--warmup 2000]
                                   [--threads 1,2] [--generic] [--quick] [--no-lammps]
                                   [--no-force-check]

granflow runs as a user's config does: ``granflow.config.validate`` and
``granflow.experiment.build_simulation``, the CLI's engine factory, on the slot engine, with
LAMMPS's law written as slots (``beds.lammps_contact``; the short form ``contact_model: {kind:
hooke, coulomb_with_dashpot: true}`` translates into the whole-law engine's law, which limits
friction differently: its forces differ from LAMMPS's by ~10 % in a moving bed). Both codes run
the shared decks' model (``lammps/in.bench_bed``, ``lammps/in.bench_bed3d``: Hooke + shear
history, contact kn = kt = 5e7 N/m, friction 0.3, per-unit-mass normal dashpot gamma_n =
2.0555e5 1/s, Coulomb limit on the total normal force, ``fix wall/gran`` floor, gravity, dt =
2.5e-7 s, skin 1 mm) on the same particles; the beds in motion are described in ``motion.py``.
Each run warms up (``--warmup`` steps, not timed) and
then times ``--steps`` steps (LAMMPS: the 'Loop time' of its second ``run``).

Each granflow run is a fresh process (its peak memory, the thread count and NUMBA_CPU_NAME are
its own; ``GRANFLOW_ADAPT_THREADS=0``: the thread count asked for is the one run). Printed per
bed, size and thread/rank count, then as one Markdown table: wall and CPU time per particle-step
of both codes and the ratio (LAMMPS time / granflow time: > 1 means granflow is faster),
neighbour rebuilds per 1000 steps, granflow's step split into rebuild / pair pass / particle
pass (walls, gather, integration) as shares of its CPU time (``split_text``), peak memory
(resident set from ``wait4``, in MB: granflow's includes Python, numba and LLVM; LAMMPS's is its
largest rank's times the rank count) and the engine's own bytes per particle, and a physics
check: kinetic energy (and, discharging, particles discharged) at the end of both codes, within
the tolerance printed. Then a force check on the 1k bed: every particle's force and torque at t0
(granflow's first force evaluation against LAMMPS's first step with no integrator), at rest and
agitated.

``--generic``: granflow compiled for ``NUMBA_CPU_NAME=generic`` (any x86-64 CPU) instead of
the host CPU. ``--quick``: 1k bed, 300 steps after 200: checks the harness in a few minutes
(compiles dominate); figures from it mean little. LAMMPS: ``apt-get install lammps`` (Debian,
with GRANULAR; ``mpirun`` comes with it); without ``lmp`` on the PATH the harness says so and
reports granflow's figures alone. Prints figures; asserts nothing.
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

import motion  # noqa: E402
import numpy as np  # noqa: E402
from beds import bed, lammps_slot_config, write_lammps_data  # noqa: E402
from beds3d import SIZES3D, bed3d, bed3d_config, write_lammps_data3d  # noqa: E402

SIZES = {"1k": 1, "10k": 10, "100k": 100, "1m": 1000}  # 2D: tiles of 999 disks
DECKS = {2: "in.bench_bed", 3: "in.bench_bed3d"}
BELOW_FLOOR = -0.1  # m: the LAMMPS box reaches this far below the floor (discharge)
KE_TOL = 0.10  # relative, beds in motion: leapfrog v(t - dt/2) vs velocity Verlet v(t), chaos
KE_REST = 1e-8  # J per particle: "at rest" for the static bed (both codes)
_ENV_AT_START = {k: v for k, v in os.environ.items() if k.startswith("OMP_")}


# ---------------------------------------------------------------- the beds, for both codes

def bed_particles(dim: int, tag: str) -> tuple[np.ndarray, float]:
    """(positions (n, dim) in m, extent in x in m) of the shared bed, in the LAMMPS atom
    order of the data file ``write_data`` writes."""
    if dim == 2:
        disks, width = bed(SIZES[tag])
        return disks[:, 2:4], width
    atoms, lx, _ = bed3d(*SIZES3D[tag])
    return atoms[:, 2:5], lx


def granflow_raw(dim: int, tag: str, bed_name: str, steps: int, threads: int) -> dict:
    """The raw granflow config of one bed (the shared bed changed as ``motion`` says)."""
    pos, width = bed_particles(dim, tag)
    vel = motion.velocities(bed_name, pos, width)
    if dim == 2:
        raw = lammps_slot_config(SIZES[tag], steps=steps)
        if vel is not None:
            for p, (vx, vy) in zip(raw["particles"], vel, strict=True):
                p["vx"], p["vy"] = float(vx), float(vy)
    else:
        raw = bed3d_config(*SIZES3D[tag], steps=steps, vel=vel)
    raw["threads"] = threads
    return motion.granflow_config(bed_name, raw, width)


def write_data(work: Path, dim: int, tag: str, bed_name: str) -> Path:
    """The bed's LAMMPS data file in work/data (velocities as ``motion`` gives them)."""
    pos, width = bed_particles(dim, tag)
    vel = motion.velocities(bed_name, pos, width)
    lo = BELOW_FLOOR if bed_name == "discharge" else 0.0
    path = work / "data" / f"bed{'3d' if dim == 3 else ''}_{tag}_{bed_name}.data"
    if dim == 2:
        write_lammps_data(path, SIZES[tag], vel=vel, ylo=lo)
    else:
        write_lammps_data3d(path, *SIZES3D[tag], vel=vel, zlo=lo)
    return path


def deck_setup(deck: str) -> str:
    """A bench deck's set-up: everything before its 'compute ke' (no output, no runs)."""
    return (HERE / "lammps" / deck).read_text().split("compute ke")[0]


def deck_timestep(deck: str) -> str:
    return re.search(r"^timestep .*$", (HERE / "lammps" / deck).read_text(), re.M)[0]


def lammps_deck(dim: int, tag: str, bed_name: str, data: Path, n: int, warmup: int,
                steps: int) -> str:
    """The deck of one bed: the shared deck's set-up (reading ``data``), its floor changed for
    the bed, thermo rows 'step atoms ke coordination discharged', a warm-up and a timed run."""
    setup = re.sub(r"^read_data .*$", f"read_data {data}", deck_setup(DECKS[dim]),
                   flags=re.M)
    _, width = bed_particles(dim, tag)
    setup = motion.lammps_floor(bed_name, setup, dim, width)
    below = "+count(all,sink)" if bed_name == "discharge" else ""
    # kinetic energy of the particles above the floor level (LAMMPS deletes those that fell
    # through only every EVAPORATE_EVERY steps; granflow's sink freezes them at once)
    up = "y" if dim == 2 else "z"
    return (setup + "compute kea all ke/atom\n"
            f"variable kup atom c_kea*({up}>=0.0)\ncompute ke all reduce sum v_kup\n"
            "compute cn all contact/atom\n"
            "compute zavg all reduce ave c_cn\n"
            f"variable gone equal {n}-atoms{below}\n"
            "thermo_style custom step atoms c_ke c_zavg v_gone\n"
            f"thermo {max(warmup, steps)}\n{deck_timestep(DECKS[dim])}\n"
            f"run {warmup}\nrun {steps}\n")


# ---------------------------------------------------------------- granflow, in a worker

def worker(spec: dict) -> dict:
    """One granflow run (``spec``: dim, tag, bed, steps, warmup, threads): figures as JSON."""
    import resource

    from granflow.config import validate
    from granflow.engine import constants as K
    from granflow.experiment import build_simulation, threads_line

    cfg = validate(granflow_raw(spec["dim"], spec["tag"], spec["bed"],
                                spec["warmup"] + spec["steps"], spec["threads"]))
    if cfg.contact is None:
        raise SystemExit("the config did not translate into slots")
    sim = build_simulation(cfg)
    sim.compile()
    n = len(sim.state.P.rad)
    sim.start_diagnostics()  # the run's first re-sort (N >= 1000), as a run does
    sim.advance(spec["warmup"])
    r0 = int(sim.state.S.i[K.I_NREBUILDS])
    t0, c0 = time.perf_counter(), time.process_time()
    sim.advance(spec["steps"])
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    iv, P = sim.state.S.i, sim.state.P  # after the re-sorts: they replace the arrays
    out = {"n": n, "wall": wall, "cpu": cpu, "rebuilds": int(iv[K.I_NREBUILDS]) - r0,
           "bytes": sim.state.nbytes() / n, "compile": sim.compile_seconds,
           "cached": bool(sim.compile_cached), "threads_line": threads_line(sim),
           "ke": 0.5 * float(np.sum((P.mass * np.sum(P.vel**2, axis=1))[P.pos[:, -1] >= 0.0])),
           "z": 2.0 * float(iv[K.I_NCONTACTS]) / n,
           "gone": motion.discharged(P.pos, P.fix, K.FIX_REMOVED)}
    out.update(phase_split(sim))
    out["maxrss_kb"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    return out


def phase_split(sim, reps: int = 20) -> dict:
    """Time the cycle's passes one by one on the live state, in us of wall time (t_*) and of
    CPU time of the process (c_*: all threads; robust to other load on the machine) (after the
    measurement: the repeated particle pass moves the particles on without new forces)."""
    from granflow.engine import constants as K
    from granflow.engine import loop
    from granflow.engine.verlet import rebuild as verlet_rebuild

    st = sim.state
    P, W, pairs, spairs, wpairs, swpairs, idx, tab, pdc, S = st.args()
    chunk = np.zeros((loop.NCHUNK, loop.N_S))
    dt = S.f[K.F_DT]

    def rebuild():
        S.i[K.I_REBUILD] = 1
        verlet_rebuild(P, W, pairs, spairs, wpairs, swpairs, idx, tab.hist_init, S.f, S.i)

    timings = {}
    for name, fn, r in (
            ("rebuild", rebuild, 3),
            ("pairs", lambda: loop.pair_phase(P, pairs, idx, tab, S.f, S.i, S.ev, dt, chunk),
             reps),
            ("particles", lambda: (loop.wall_phase(P, W, wpairs, tab, S.f, S.i, S.ev, dt, chunk),
                                   loop.particle_phase(P, W, pairs, wpairs, idx, tab, pdc, S.f,
                                                       S.i, dt, chunk)), reps)):
        fn()
        t0, c0 = time.perf_counter(), time.process_time()
        for _ in range(r):
            fn()
        timings[f"t_{name}_us"] = (time.perf_counter() - t0) / r * 1e6
        timings[f"c_{name}_us"] = (time.process_time() - c0) / r * 1e6
    return timings


def forces_worker(spec: dict) -> dict:
    """Forces and torques on every particle of the 1k bed at t0 (granflow's first force
    evaluation: stored before integrating), in config (= LAMMPS atom) order."""
    from granflow.config import validate
    from granflow.experiment import build_simulation

    sim = build_simulation(validate(granflow_raw(spec["dim"], "1k", spec["bed"], 1, 1)))
    sim.compile()
    sim.advance(1)
    P = sim.state.P
    return {"frc": sim.in_config_order(P.frc).tolist(),
            "trq": sim.in_config_order(P.trq).reshape(len(P.rad), -1).tolist(),
            "xmax": float(np.abs(P.pos).max())}


def run_worker(mode: str, spec: dict, threads: int, generic: bool) -> dict:
    """Run ``mode`` (``run`` or ``forces``) in a fresh Python process; its JSON result."""
    env = dict(os.environ, NUMBA_NUM_THREADS=str(threads), GRANFLOW_ADAPT_THREADS="0")
    if generic:
        env["NUMBA_CPU_NAME"] = "generic"
    p = subprocess.run([sys.executable, __file__, f"--{mode}-worker", json.dumps(spec)],
                       env=env, capture_output=True, text=True, check=False)
    lines = [line for line in p.stdout.splitlines() if line.startswith("RESULT ")]
    if p.returncode or not lines:
        raise SystemExit(f"granflow worker {spec} failed (exit {p.returncode}):\n"
                         f"{p.stdout[-3000:]}{p.stderr[-3000:]}")
    return json.loads(lines[-1][len("RESULT "):])


# ---------------------------------------------------------------- LAMMPS

def lammps_cmd(deck: Path, ranks: int) -> list[str]:
    cmd = [shutil.which("lmp"), "-in", deck.name, "-log", "none"]
    if ranks > 1:
        cmd = ["mpirun", "--allow-run-as-root", "--bind-to", "core", "-np", str(ranks), *cmd]
    return cmd


def lammps_run(deck: Path, ranks: int) -> tuple[str, dict]:
    """Run ``deck`` in its folder on ``ranks`` MPI ranks: (screen output, {"maxrss_kb", "cpu"}
    of the whole process tree, from wait4)."""
    # LAMMPS gets the environment granflow found, not the OpenMP settings granflow made for its
    # own threads (a spinning wait policy would slow MPI ranks pinned to the same cores)
    env = {k: v for k, v in os.environ.items() if k != "OMP_WAIT_POLICY"}
    env.update(_ENV_AT_START)
    env["OMP_NUM_THREADS"] = "1"
    logf = deck.parent / f"{deck.name}.{ranks}.log"
    with open(logf, "w") as f:
        proc = subprocess.Popen(lammps_cmd(deck, ranks), cwd=deck.parent, stdout=f,
                                stderr=subprocess.STDOUT, env=env)
        _, _, ru = os.wait4(proc.pid, 0)
        proc.returncode = 0
    return logf.read_text(), {"maxrss_kb": ru.ru_maxrss, "cpu_all": ru.ru_utime + ru.ru_stime}


def parse_lammps(log: str, ranks: int) -> dict | None:
    """Figures of the timed (second) run from LAMMPS's screen output, or None."""
    loops = re.findall(r"Loop time of ([0-9.eE+-]+) on \d+ procs for (\d+) steps with (\d+)",
                       log)
    if len(loops) < 2:
        return None
    wall, steps, _ = loops[-1]
    cpu_pct = re.findall(r"([0-9.]+)% CPU use with \d+ MPI tasks", log)
    mem = re.findall(r"Per MPI rank memory allocation \(min/avg/max\) = \S+ \| (\S+) \|", log)
    builds = re.findall(r"Neighbor list builds = (\d+)", log)
    rows = [line.split() for line in log.splitlines()
            if re.fullmatch(r"\s*\d+\s+\d+(\s+\S+){3}\s*", line)]
    split = dict(re.findall(r"^(Pair|Neigh|Comm|Modify)\s*\|.*\|\s*([0-9.]+)\s*$", log, re.M))
    n0 = int(rows[0][1])
    wall = float(wall)
    return {"n": n0, "steps": int(steps), "wall": wall,
            # CPU time of the timed loop: its wall time x ranks x LAMMPS' own '% CPU use'
            "cpu": wall * ranks * float(cpu_pct[-1]) / 100.0 if cpu_pct else float("nan"),
            "rebuilds": int(builds[-1]) if builds else -1,
            "bytes": float(mem[-1]) * 2**20 * ranks / n0 if mem else float("nan"),
            "ke": float(rows[-1][2]), "z": float(rows[-1][3]), "gone": int(float(rows[-1][4])),
            "split": split}


def run_lammps(work: Path, dim: int, tag: str, bed_name: str, n: int, warmup: int, steps: int,
               ranks: int) -> dict | None:
    data = write_data(work, dim, tag, bed_name)
    deck = work / "run" / f"in.{bed_name}{dim}d_{tag}"
    deck.write_text(lammps_deck(dim, tag, bed_name, Path("../data") / data.name, n, warmup,
                                steps))
    log, ru = lammps_run(deck, ranks)
    out = parse_lammps(log, ranks)
    if out is None:
        print(f"      LAMMPS gave no timed run: see {deck.parent / f'{deck.name}.{ranks}.log'}")
        return None
    out.update(ru)
    return out


def lammps_forces(work: Path, dim: int, bed_name: str) -> np.ndarray | None:
    """LAMMPS forces and torques (columns fx fy [fz] tq..) per atom of the 1k bed at t0: its
    first step with no integrator (``run 0`` leaves the shear histories un-incremented; the
    step after it evaluates x0, v0 again with them incremented once, as granflow's first
    evaluation)."""
    data = write_data(work, dim, "1k", bed_name)
    setup = re.sub(r"^read_data .*$", f"read_data ../data/{data.name}", deck_setup(DECKS[dim]),
                   flags=re.M).replace("fix integ all nve/sphere\n", "")
    cols = "fx fy tqz" if dim == 2 else "fx fy fz tqx tqy tqz"
    deck = work / "run" / f"in.forces{dim}d_{bed_name}"
    dump = work / "run" / f"forces{dim}d_{bed_name}.dump"
    deck.write_text(setup + f"{deck_timestep(DECKS[dim])}\n"
                    f"dump d all custom 1 {dump.name} id {cols}\n"
                    "dump_modify d format float %.17g sort id\nrun 1\n")
    dump.unlink(missing_ok=True)
    lammps_run(deck, 1)
    if not dump.exists():
        return None
    lines = dump.read_text().splitlines()
    start = max(i for i, line in enumerate(lines) if line.startswith("ITEM: ATOMS")) + 1
    return np.array([[float(v) for v in line.split()[1:]] for line in lines[start:]])


def force_check(work: Path, dim: int, bed_name: str, generic: bool) -> list[str]:
    """granflow's and LAMMPS's force and torque on each particle of the 1k bed at t0."""
    lmp = lammps_forces(work, dim, bed_name)
    if lmp is None:
        return ["  LAMMPS wrote no dump"]
    g = run_worker("forces", {"dim": dim, "bed": bed_name}, 1, generic)
    # an overlap R_i + R_j - |r_i - r_j| rounds to ~1 ulp of the coordinates: kn ulp, in N
    kn_ulp = 5.0e7 * np.finfo(float).eps * g["xmax"]
    out = []
    for name, ours, theirs in (("force", np.array(g["frc"]), lmp[:, :dim]),
                               ("torque", np.array(g["trq"]), lmp[:, dim:])):
        d = np.linalg.norm(ours - theirs, axis=1)
        mag = np.linalg.norm(theirs, axis=1)
        if mag.max() == 0.0:
            out.append(f"  {name}: LAMMPS all zero, granflow max |{name}| "
                       f"{np.linalg.norm(ours, axis=1).max():.2e}")
            continue
        rel = d / np.where(mag > 0, mag, np.inf)
        k = int(np.argmax(rel))
        ulps = f" = {d.max() / kn_ulp:.2g} kn ulp(x)" if name == "force" else ""
        out.append(f"  {name}: max |d| = {d.max():.2e}{ulps}, / max |LAMMPS| = "
                   f"{d.max() / mag.max():.2e}; largest relative difference of one particle "
                   f"{rel[k]:.2e} (particle {k + 1}, |{name}| {mag[k]:.2e}); median "
                   f"{np.median(rel):.1e}")
    return out


# ---------------------------------------------------------------- comparison and report

def physics_check(bed_name: str, g: dict, lmp: dict | None) -> str:
    """Kinetic energy (and particles discharged) at the end, granflow against LAMMPS."""
    if lmp is None:
        return f"KE {g['ke']:.3e} J" + (f", discharged {g['gone']}" if bed_name == "discharge"
                                        else "")
    n = g["n"]
    if bed_name == "static":
        ok = g["ke"] < KE_REST * n and lmp["ke"] < KE_REST * n
        text = (f"KE {g['ke']:.2e} / {lmp['ke']:.2e} J (both < {KE_REST:g} J per particle: "
                f"{'ok' if ok else 'DIFFERS'})")
    else:
        rel = abs(g["ke"] - lmp["ke"]) / max(lmp["ke"], 1e-300)
        ok = rel <= KE_TOL
        text = (f"KE {g['ke']:.3e} / {lmp['ke']:.3e} J, {rel:.1%} apart (tolerance "
                f"{KE_TOL:.0%}: {'ok' if ok else 'DIFFERS'})")
    if bed_name == "discharge":
        tol = max(2, round(0.1 * max(g["gone"], lmp["gone"])))
        ok_d = abs(g["gone"] - lmp["gone"]) <= tol
        text += (f"; discharged {g['gone']} / {lmp['gone']} (tolerance {tol}: "
                 f"{'ok' if ok_d else 'DIFFERS'})")
    return text


def split_text(g: dict, steps: int) -> tuple[str, str]:
    """('a / b / c': rebuild / pair pass / particle pass in % of the step's CPU time, the long
    text). CPU time, as the machine may be loaded. The rebuild share is its measured cost times
    the rebuilds of the timed run; the rest of the step is shared out in proportion to the
    passes timed one by one (on one thread the cycle is serial and fused: its passes are not
    separate, and run faster together than timed apart)."""
    reb = g["c_rebuild_us"] * g["rebuilds"] / steps
    step_us = g["cpu"] / steps * 1e6
    passes = g["c_pairs_us"] + g["c_particles_us"]
    f_reb = min(reb / step_us, 1.0)
    f_pairs = (1.0 - f_reb) * g["c_pairs_us"] / passes
    short = f"{f_reb:.0%} / {f_pairs:.0%} / {1.0 - f_reb - f_pairs:.0%}"
    return short, (f"rebuild / pairs / particles {short} of the step's {step_us:.0f} CPU us "
                   f"(one rebuild {g['c_rebuild_us']:.0f} CPU us, {g['t_rebuild_us']:.0f} us "
                   f"wall; passes timed apart: pairs {g['c_pairs_us']:.0f}, particles "
                   f"{g['c_particles_us']:.0f} CPU us)")


def ns_per(t: float, n: int, steps: int) -> float:
    return t / (n * steps) * 1e9


def row(dim, bed_name, tag, t, g, lmp, steps, check, ratios=()) -> str:
    """One Markdown table row (``ratios``: every repetition's speed ratio, for its range)."""
    def pair(a, b, fmt="{:.0f}"):
        return f"{fmt.format(a)} / {fmt.format(b)}" if b is not None else fmt.format(a)

    gw, gc = ns_per(g["wall"], g["n"], steps), ns_per(g["cpu"], g["n"], steps)
    lw = ns_per(lmp["wall"], lmp["n"], steps) if lmp else None
    lc = ns_per(lmp["cpu"], lmp["n"], steps) if lmp else None
    ratio = f"{lw / gw:.2f}x" if lmp else "-"
    if len(ratios) > 1:
        ratio += f" (median of {len(ratios)}; {min(ratios):.2f}-{max(ratios):.2f})"
    split, _ = split_text(g, steps)
    rebuilds = pair(g["rebuilds"] * 1000 / steps,
                    lmp["rebuilds"] * 1000 / steps if lmp else None, "{:.1f}")
    return (f"| {dim}D {bed_name} | {g['n']} | {t} | {pair(gw, lw)} | {pair(gc, lc)} | {ratio} "
            f"| {rebuilds} "
            f"| {split} "
            f"| {pair(g['maxrss_kb'] / 1024, lmp['maxrss_kb'] * t / 1024 if lmp else None)} "
            f"| {check} |")


TABLE_HEAD = ("| bed | N | threads/ranks | wall ns per particle-step, granflow / LAMMPS "
              "| CPU ns per particle-step, granflow / LAMMPS | speed ratio (LAMMPS time / "
              "granflow time) | rebuilds per 1000 steps, granflow / LAMMPS | granflow CPU share: "
              "rebuild / pairs / particles | peak RSS MB, granflow / LAMMPS | physics |\n"
              "|---|---|---|---|---|---|---|---|---|---|")


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--dim", type=int, choices=(2, 3), default=2)
    ap.add_argument("--beds", default=None, help="comma list of " + ",".join(motion.BEDS)
                    + " (default: all that the dimension has)")
    ap.add_argument("--sizes", default="10k")
    ap.add_argument("--steps", type=int, default=20000)
    ap.add_argument("--warmup", type=int, default=2000)
    ap.add_argument("--threads", default="1,2")
    ap.add_argument("--generic", action="store_true", help="NUMBA_CPU_NAME=generic for granflow")
    ap.add_argument("--quick", action="store_true", help="1k bed, 300 steps after 200")
    ap.add_argument("--no-lammps", action="store_true")
    ap.add_argument("--no-force-check", action="store_true")
    ap.add_argument("--repeat", type=int, default=1,
                    help="run the two codes alternately this many times per row and report "
                         "the run of median speed ratio, with the range (a shared machine's "
                         "speed drifts by tens of per cent within minutes)")
    ap.add_argument("--run-worker", help=argparse.SUPPRESS)
    ap.add_argument("--forces-worker", help=argparse.SUPPRESS)
    a = ap.parse_args(argv)
    if a.run_worker or a.forces_worker:
        fn, spec = (worker, a.run_worker) if a.run_worker else (forces_worker, a.forces_worker)
        print("RESULT " + json.dumps(fn(json.loads(spec))), flush=True)
        return
    if a.quick:
        a.sizes, a.steps, a.warmup = "1k", 300, 200
    beds = (a.beds.split(",") if a.beds else
            [b for b in motion.BEDS if a.dim == 2 or b != "discharge"])
    for b in beds:
        if b not in motion.BEDS:
            raise SystemExit(f"--beds: unknown bed {b!r}; allowed: {', '.join(motion.BEDS)}")
    if a.dim == 3 and "discharge" in beds:
        raise SystemExit("--beds: the discharge bed is 2D only (no 3D floor with an orifice in "
                         "both codes yet); 3D has static, agitated, vibrated")
    have_lammps = shutil.which("lmp") is not None and not a.no_lammps
    if not have_lammps and not a.no_lammps:
        print("LAMMPS not found (no 'lmp' on PATH): install it with `apt-get install lammps`; "
              "reporting granflow's figures only")
    print(f"{a.dim}D beds {', '.join(beds)}; sizes {a.sizes}; {a.steps} timed steps after "
          f"{a.warmup}; granflow NUMBA_CPU_NAME={'generic' if a.generic else '(host)'}; load "
          f"average {os.getloadavg()[0]:.2f} at start (other work on the cores distorts the "
          "2-thread figures most)", flush=True)
    work = Path(tempfile.mkdtemp(prefix="granflow-bench-"))
    (work / "data").mkdir()
    (work / "run").mkdir()
    rows = []
    for tag in a.sizes.split(","):
        for bed_name in beds:
            for t in (int(t) for t in a.threads.split(",")):
                spec = {"dim": a.dim, "tag": tag, "bed": bed_name, "steps": a.steps,
                        "warmup": a.warmup, "threads": t}
                runs = []
                for _ in range(max(1, a.repeat)):
                    g = run_worker("run", spec, t, a.generic)
                    lmp = (run_lammps(work, a.dim, tag, bed_name, g["n"], a.warmup, a.steps, t)
                           if have_lammps else None)
                    runs.append((lmp["wall"] / g["wall"] if lmp else 0.0, g, lmp))
                runs.sort(key=lambda r: r[0])
                ratios = [r[0] for r in runs] if have_lammps else []
                _, g, lmp = runs[len(runs) // 2]
                check = physics_check(bed_name, g, lmp)
                print(f"{a.dim}D {bed_name:>9} {tag:>4} N={g['n']:>6} {t} thread(s)/rank(s): "
                      f"granflow {g['n'] * a.steps / g['wall']:.3e} particle-steps/s, LAMMPS "
                      f"{lmp['n'] * a.steps / lmp['wall'] if lmp else float('nan'):.3e}; "
                      f"{g['threads_line']}; compile {g['compile']:.1f} s"
                      f"{' (cached)' if g['cached'] else ''}", flush=True)
                print(f"      granflow: {split_text(g, a.steps)[1]}; engine "
                      f"{g['bytes']:.0f} B/particle")
                if lmp:
                    split = ", ".join(f"{k} {v}%" for k, v in lmp["split"].items())
                    print(f"      LAMMPS: {split}; {lmp['bytes']:.0f} B/particle (its own "
                          f"count); CPU of the whole process {lmp['cpu_all']:.1f} s")
                print(f"      physics at the end: {check}", flush=True)
                if len(ratios) > 1:
                    print("      speed ratio of each run: "
                          + ", ".join(f"{r:.2f}x" for r in ratios), flush=True)
                rows.append(row(a.dim, bed_name, tag, t, g, lmp, a.steps, check, ratios))
    print("\n" + TABLE_HEAD)
    print("\n".join(rows))
    if have_lammps and not a.no_force_check:
        for bed_name in ("static", "agitated"):
            print(f"force check ({a.dim}D 1k bed, {bed_name}, at t0: resultant per particle "
                  "incl. floor and gravity):")
            print("\n".join(force_check(work, a.dim, bed_name, a.generic)), flush=True)
    print(f"(work files in {work})")


if __name__ == "__main__":
    main()
