"""Regenerate the vibrated-hopper figures in docs/figures/hopper/ (docs/hopper.md).

    python docs/scripts/make_hopper_figures.py            # the small hopper (10-40 min, 1 thread)
    python docs/scripts/make_hopper_figures.py --only fill,discharge   # those runs' figures
    python docs/scripts/make_hopper_figures.py --full-only  # the full-size runs' figures alone
    python docs/scripts/make_hopper_figures.py --full     # also plot the full-size runs, if
                                                          # runs/hopper/{fill,discharge}.h5 exist

Runs, from the repository root, the shipped configs of configs/hopper/small/ (fill once, then
every discharge variant from the same loaded state; outputs under runs/hopper/small/) and draws
the analogues of thesis Figures 57-64: the loaded state, flow curves of the damping, friction,
vibration and insert studies overlaid, and snapshots coloured by initial-height layer. Prints a
table of discharge figures (particles out after 1 s, mean rate, t_50) for docs/hopper.md.
"""
from __future__ import annotations

import argparse
import math
import os
import sys
from pathlib import Path

import h5py
import numpy as np

ROOT = Path(__file__).resolve().parents[2]
OUT = ROOT / "docs" / "figures" / "hopper"
SMALL = "configs/hopper/small"

# (config, label) of every small-hopper run, in the order they are run
RUNS = [
    ("fill", "fill"),
    ("discharge", "insert, no vibration"),
    ("discharge_50hz", "insert vibrated 50 Hz, 10 mm/s"),
    ("discharge_200hz", "insert vibrated 200 Hz, 5 mm/s"),
    ("discharge_pulsed", "pulsed 50 Hz, 0.1 s on / 0.1 s off"),
    ("discharge_no_damping", "beta_n = 0"),
    ("discharge_local_0.7", "local damping 0.7"),
    ("discharge_friction_0.1", "friction 0.1"),
    ("fill_no_insert", "fill without insert"),
    ("discharge_no_insert", "no insert"),
]
STUDIES = {  # figure name -> runs overlaid (thesis figure they stand in for)
    "flow_damping": (["discharge", "discharge_no_damping", "discharge_local_0.7"], "Fig. 58"),
    "flow_friction": (["discharge", "discharge_friction_0.1"], "Fig. 62"),
    "flow_vibration": (["discharge", "discharge_50hz", "discharge_200hz", "discharge_pulsed"],
                       "Fig. 63"),
    "flow_insert": (["discharge", "discharge_no_insert"], "Sec. 5.4"),
}


def run_all(skip_existing: bool, names: list[str]) -> None:
    from granflow.config.loader import load_config
    from granflow.experiment import run_experiment

    for name in names:
        cfg = load_config(ROOT / SMALL / f"{name}.yaml")
        out = ROOT / cfg.output.path
        if skip_existing and out.exists():
            print(f"{name}: {out.relative_to(ROOT)} exists, kept")
            continue
        print(f"== {name}", flush=True)
        run_experiment(cfg, out, echo=lambda s: print(s) if s.startswith("  done") else None,
                       progress=False)


def output(name: str, root: str = "runs/hopper/small") -> Path:
    return ROOT / root / f"{name}.h5"


def flow_table(names: list[str], root: str = "runs/hopper/small") -> list[str]:
    rows = ["| run | particles out by 1 s | by 2 s | mean rate (1/s) | t_50 (s) |",
            "|---|---|---|---|---|"]
    for name in names:
        with h5py.File(output(name, root)) as f:
            fl = f["timeseries/flow"]
            t, c = fl["t"][()], fl["cumulative"][()]
            s = f["summary"].attrs
            at = [int(c[t <= x][-1]) if (t <= x).any() else 0 for x in (1.0, 2.0)]
            t50 = float(s.get("flow.t_50", math.nan))
            rows.append(f"| {name} | {at[0]} | {at[1] if t[-1] >= 2.0 - 1e-3 else '-'} | "
                        f"{float(s.get('flow.mean_rate', math.nan)):.0f} | "
                        f"{'-' if math.isnan(t50) else f'{t50:.2f}'} |")
    return rows


def snapshots(name: str, times: list[float], fig_name: str, root: str = "runs/hopper/small",
              layers: int = 10) -> None:
    """Stored HDF5 snapshots nearest to ``times``, side by side, coloured by layer."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    from granflow.cli.plot import load_snapshot
    from granflow.io.snapshots import snapshot_times
    from granflow.viz import frames as fr

    path = output(name, root)
    with h5py.File(path) as f:
        stamps = snapshot_times(f)
    fig = Figure(figsize=(4.2 * len(times), 5.4))
    FigureCanvasAgg(fig)
    for k, t in enumerate(times):
        s = load_snapshot(path, int(np.argmin(np.abs(stamps - t))))
        ax = fig.add_subplot(1, len(times), k + 1)
        colours = fr.colours_by_layer(fr.layer_index(s["y0"], layers))
        limits = fr.default_limits(s["walls"], s["position0"], s["radius"])
        fr.render_frame(ax, s["position"], s["radius"], colours, s["walls"], limits=limits)
        ax.set_title(f"t = {s['time']:.2f} s", fontsize=11)
        ax.set_xlabel("x (m)")
        if k == 0:
            ax.set_ylabel("y (m)")
    if s["title"]:
        fig.suptitle(f"{s['title']}: {layers} layers by initial height", fontsize=12)
    fig.tight_layout()
    fig.savefig(OUT / f"{fig_name}.png", dpi=110)
    print(f"wrote {OUT / fig_name}.png")


def last_frame(name: str, fig_name: str, root: str = "runs/hopper/small") -> None:
    """The last PNG the run's ``pictures`` diagnostic drew (a fill keeps no HDF5 snapshots)."""
    import shutil

    frames = sorted((ROOT / root / f"{name}_frames").glob("frame_*.png"))
    if not frames:
        raise FileNotFoundError(f"{root}/{name}_frames has no frames")
    shutil.copyfile(frames[-1], OUT / f"{fig_name}.png")
    print(f"wrote {OUT / fig_name}.png (from {frames[-1].relative_to(ROOT)})")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--full", action="store_true", help="also plot the full-size runs")
    ap.add_argument("--full-only", action="store_true", help="plot the full-size runs only "
                    "(no small-hopper runs or figures)")
    ap.add_argument("--keep", action="store_true", help="keep small-hopper outputs that exist")
    ap.add_argument("--only", help="comma-separated runs (e.g. fill,discharge): run only these "
                    "and draw only the figures made from them alone")
    args = ap.parse_args(argv)
    os.chdir(ROOT)  # the configs' output and start_from paths are relative to the repo root
    OUT.mkdir(parents=True, exist_ok=True)
    names = [n for n, _ in RUNS]
    if args.only:
        only = [n.strip() for n in args.only.split(",") if n.strip()]
        unknown = sorted(set(only) - set(names))
        if unknown:
            ap.error(f"--only: unknown runs {', '.join(unknown)} (runs: {', '.join(names)})")
        names = [n for n in names if n in only]
    if args.full_only:
        return full_figures()
    run_all(skip_existing=args.keep, names=names)
    from granflow.viz.flow_curves import plot_flow_curves

    labels = dict(RUNS)
    for fig_name, (study, thesis) in STUDIES.items():
        if not set(study) <= set(names):
            continue
        for quantity in ("cumulative", "rate"):
            plot_flow_curves([output(n) for n in study], [labels[n] for n in study],
                             out=OUT / f"{fig_name}_{quantity}.png", quantity=quantity,
                             window=0.02 if quantity == "rate" else None,
                             title=f"small hopper: {fig_name.split('_')[1]} ({thesis} analogue)")
    if "fill" in names:
        last_frame("fill", "small_fill")
    for name in ("discharge", "discharge_no_damping"):
        if name in names:
            snapshots(name, [0.0, 0.5, 1.0, 1.6], f"small_{name}_snapshots")
    print("\n".join(flow_table([n for n in names if n.startswith("discharge")])))
    return full_figures() if args.full else 0


def full_figures() -> int:
    """The full-size hopper's figures from runs/hopper/{fill,discharge}.h5 (configs/hopper/
    fill.yaml and discharge.yaml, run first: about an hour on one core)."""
    from granflow.viz.flow_curves import plot_flow_curves

    full = ROOT / "runs" / "hopper"
    if not (full / "discharge.h5").exists():
        print("no runs/hopper/discharge.h5: run configs/hopper/fill.yaml and "
              "discharge.yaml first", file=sys.stderr)
        return 1
    plot_flow_curves([full / "discharge.h5"], ["full size, insert, no vibration"],
                     out=OUT / "full_flow_cumulative.png",
                     title="full-size hopper (9,515 disks): discharge")
    last_frame("fill", "full_fill", root="runs/hopper")
    snapshots("discharge", [0.0, 0.5, 1.0], "full_discharge_snapshots", root="runs/hopper")
    print("\n".join(flow_table(["discharge"], root="runs/hopper")))
    return 0


if __name__ == "__main__":
    sys.exit(main())
