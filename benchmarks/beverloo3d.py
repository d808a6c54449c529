"""3D flat-bottomed silo discharge against Beverloo's law, from the shipped silo config.

    python benchmarks/beverloo3d.py [--orifices 4,5,6] [--duration 1.0] [--threads 2]
                                    [--silo 20 --count 5400 --open 0.4]

For each orifice diameter D (in particle diameters d) the config ``configs/silo3d/
flat_bottom.yaml`` is run with the floor's hole and the plug set to D/2; the flow diagnostic
gives the discharged mass against time, and the steady mass flow rate W is the slope of the
mass curve between 20 % and 80 % of what left the silo after the plug opened. Then

    W = C rho_b sqrt(g) (D - k d)^(5/2)

is fitted (rho_b: the bulk density of the settled fill, measured in the silo just before the
plug opens) and C, k are printed beside the usual ranges (C 0.55-0.65, k 1.3-2.9). Prints
figures; asserts nothing.
"""
from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
CONFIG = ROOT / "configs" / "silo3d" / "flat_bottom.yaml"


def run(orifice_d: float, duration: float, threads: int, silo_d: float | None = None,
        count: int | None = None, t_open: float | None = None) -> dict:
    from granflow.config import load_config
    from granflow.engine.slot_simulation import SlotSimulation

    d = 0.005  # mean particle diameter of the config (m)
    r_hole = 0.5 * orifice_d * d
    over = [f"walls.1.annulus.inner_radius={r_hole}",
            f"walls.2.annulus.outer_radius={r_hole + 1e-4}",
            f"integration.duration={duration}", f"threads={threads}"]
    if silo_d is not None:  # a wider silo: shell, floor and pour region
        r = 0.5 * silo_d * d
        over += [f"walls.0.cylinder.radius={r}", f"walls.1.annulus.outer_radius={r}",
                 f"pack.region.radius={r - 0.1 * d}"]
    if count is not None:
        over.append(f"pack.count={count}")
    if t_open is not None:
        over.append(f"walls.2.remove_at={t_open}")
    cfg = load_config(CONFIG, overrides=over)
    sim = SlotSimulation(cfg)
    t_open = cfg.walls[2].remove_at
    t0 = time.perf_counter()
    n_total = sim.n_steps
    sim.n_steps = int(t_open / sim.dt) - 1  # fill and settle, then measure the bed
    sim.run()
    rho_b = bulk_density(sim, radius=cfg.walls[0].cylinder.radius, d=d)
    sim.n_steps = n_total
    sim.run()
    flow = next(x for x in sim.diagnostics if x.name == "flow")
    rows = np.array(flow.rows)
    return {"D": orifice_d * d, "d": d, "rows": rows, "rho_b": rho_b, "t_open": t_open,
            "wall": time.perf_counter() - t0, "n": len(sim.state.P.rad)}


def bulk_density(sim, radius: float, d: float) -> float:
    """Mass per volume (kg/m^3) of the settled fill between 2 d above the floor and 2 d below
    its top, over the full silo cross-section."""
    P = sim.state.P
    z = P.pos[:, 2]
    lo, hi = 2 * d, float(z.max()) - 2 * d
    inside = (z > lo) & (z < hi)
    return float(P.mass[inside].sum() / (math.pi * radius**2 * (hi - lo)))


def steady_rate(t: np.ndarray, mass: np.ndarray, t_open: float) -> float:
    """Slope (kg/s) of the cumulative mass between 20 % and 80 % of its final value."""
    after = t > t_open
    t, mass = t[after], mass[after]
    if len(t) < 3 or mass[-1] <= 0:
        return math.nan
    sel = (mass >= 0.2 * mass[-1]) & (mass <= 0.8 * mass[-1])
    if sel.sum() < 3:
        return math.nan
    return float(np.polyfit(t[sel], mass[sel], 1)[0])


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--orifices", default="4,5,6", help="orifice diameters in particle diameters")
    ap.add_argument("--duration", type=float, default=1.0, help="simulated time per run (s)")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--silo", type=float, default=None,
                    help="silo diameter in particle diameters (default: the config's 10)")
    ap.add_argument("--count", type=int, default=None, help="spheres poured (default: the config's)")
    ap.add_argument("--open", type=float, default=None, help="time the plug is removed (s)")
    ap.add_argument("--figure", default=None, help="save the fit (W^(2/5) against D) here (png)")
    args = ap.parse_args(argv)
    sys.path.insert(0, str(ROOT))
    results = []
    rhos = []
    for ratio in [float(x) for x in args.orifices.split(",")]:
        r = run(ratio, args.duration, args.threads, args.silo, args.count, args.open)
        rows = r["rows"]
        w = steady_rate(rows[:, 0], rows[:, 5], r["t_open"])
        results.append((r["D"], r["d"], w))
        rhos.append(r["rho_b"])
        print(f"D = {ratio:g} d = {1e3 * r['D']:.1f} mm: W = {w:.4g} kg/s, bulk density "
              f"{r['rho_b']:.0f} kg/m^3 ({r['n']} spheres, {r['wall']:.0f} s wall)")
    rho_b = float(np.mean(rhos))
    good = [(D, d, w) for D, d, w in results if math.isfinite(w) and w > 0]
    if len(good) < 2:
        print("not enough discharges with a steady rate to fit Beverloo's law")
        return 0
    D = np.array([g[0] for g in good])
    w = np.array([g[2] for g in good])
    d = good[0][1]
    # W^(2/5) = (C rho_b sqrt(g))^(2/5) (D - k d): a straight line in D
    slope, icpt = np.polyfit(D, w ** 0.4, 1)
    k = -icpt / slope / d
    c = slope ** 2.5 / (rho_b * math.sqrt(9.81))
    print(f"Beverloo fit: C = {c:.3f} (usual 0.55-0.65), k = {k:.2f} (usual 1.3-2.9), "
          f"rho_b = {rho_b:.0f} kg/m^3 measured")
    if args.figure:
        figure(args.figure, results, slope, icpt, c, k, d, rho_b)
        print(f"figure: {args.figure}")
    return 0


def figure(path, results, slope, icpt, c, k, d, rho_b) -> None:
    """W^(2/5) against D: the measured points (a jammed run drawn at zero) and the fitted
    line, which crosses zero at D = k d."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(5.5, 4.0))
    D = np.array([r[0] for r in results]) / d
    w = np.array([r[2] if math.isfinite(r[2]) else 0.0 for r in results])
    ax.plot(D, w ** 0.4, "o", label="granflow, 3D flat-bottomed silo")
    x = np.linspace(k, D.max() * 1.05, 50)
    ax.plot(x, slope * x * d + icpt, "-",
            label=f"Beverloo fit: C = {c:.2f}, k = {k:.2f}\n($\\rho_b$ = {rho_b:.0f} kg/m$^3$)")
    ax.set_xlabel("orifice diameter D / d")
    ax.set_ylabel("W$^{2/5}$ (kg/s)$^{2/5}$")
    ax.set_xlim(0, None)
    ax.set_ylim(0, None)
    ax.legend(loc="upper left", fontsize=8)
    fig.tight_layout()
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)


if __name__ == "__main__":
    raise SystemExit(main())
