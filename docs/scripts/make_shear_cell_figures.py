"""Figures and tables of docs/studies/shear-cell.md from the simulated shear tester's runs.

Run from the repository root after the locus sweeps (configs/sweeps/shear_cell_yl*.yaml):

    granflow sweep configs/sweeps/shear_cell_yl1.yaml
    python docs/scripts/make_shear_cell_figures.py [--runs runs/sweeps] [--loci 1 2]
        [--vibrated runs/sweeps/shear_cell_yl1_20mms 20]

It writes, into docs/figures/shear_cell/: the simulated trial tables in the layout ``granflow
shear`` reads (``sim_yield_locus_0mms_YL<n>.csv``), ``trial_history.png`` (tau, sigma and the
lid's dilation against time for the first trial of the first locus), ``loci.png`` (the
simulated yield loci next to the measured ones, thesis Tables A2/A3, both fitted by the same
code) and ``results.md`` (sigma_c, sigma_1, ff_c, phi_e, phi_i, tau_c of both, and the
simulated tau at each measured sigma against the thesis' mean; with ``--vibrated``, the trials
of a vibrated sweep next to the unvibrated ones of the same packing and load).
"""
from __future__ import annotations

import argparse
import csv
from pathlib import Path
from types import SimpleNamespace

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from granflow.io.checkpoint import path_for as checkpoint_path  # noqa: E402
from granflow.studies import shear, shear_calibration, shear_cell  # noqa: E402
from granflow.studies.shear_data import ShearDataError, load_dataset, load_example  # noqa: E402

OUT = Path(__file__).resolve().parents[1] / "figures" / "shear_cell"
MEASURED = {1: "A2", 2: "A3"}


def _runs(summary: Path) -> list[dict]:
    with summary.open(newline="") as fh:
        return [r for r in csv.DictReader(fh) if r.get("status") == "ok"]


def trial_history(run_h5s: list[Path], path: Path) -> None:
    """One trial's history from its output, or from its pre-shear fill's and its own (a split
    trial, joined in time; the lid's rise is joined through the lid-base gap)."""
    parts = []
    for run_h5 in run_h5s:
        with h5py.File(run_h5) as f:
            g = f["timeseries/shear_cell"]
            parts.append({k: g[k][:] for k in ("t", "sigma", "tau", "gap", "stage")})
    t, sig, tau, z, stage = (np.concatenate([p[k] for p in parts])
                             for k in ("t", "sigma", "tau", "gap", "stage"))
    fig, (a, b) = plt.subplots(2, 1, figsize=(7, 5.5), sharex=True)
    a.plot(t, sig / 1e3, lw=0.8, label="sigma (normal)")
    a.plot(t, tau / 1e3, lw=0.8, label="tau (shear)")
    for k in np.flatnonzero(np.diff(stage)):
        for ax in (a, b):
            ax.axvline(t[k + 1], color="0.7", lw=0.6)
    a.set_ylabel("stress on the lid (kPa)")
    a.legend(loc="upper left", fontsize=8)
    a.set_title("one trial: consolidation | pre-shear | unload | shear", fontsize=9)
    on = stage >= 1
    b.plot(t[on], (z[on] - z[on][0]) * 1e3, lw=0.8, color="C2")
    b.set_ylabel("lid rise since the start\nof pre-shear (mm)")
    b.set_xlabel("t (s)")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def loci_figure(pairs, path: Path) -> None:
    fig, ax = plt.subplots(figsize=(6.5, 4.5))
    for k, (yl, sim, meas) in enumerate(pairs):
        for res, style, who in ((meas, "o", "measured"), (sim, "s", "simulated")):
            d = res.data
            c = f"C{2 * k + (who == 'simulated')}"
            ax.plot(d.sigma, d.tau, style, color=c, mfc="none" if who == "measured" else c,
                    label=f"YL{yl} {who} ({d.source})")
            ax.plot(d.sigma_pre, d.tau_pre, "*", color=c, ms=9)
            s = np.linspace(0.0, float(np.max(d.sigma_pre)), 50)
            v = res.values
            if v is not None:  # None: granflow shear refused the locus (results.md says why)
                ax.plot(s, v["tau_c"] + np.tan(v["phi_i"]) * s, "-", color=c, lw=0.8)
    ax.set_xlabel("normal stress sigma (kPa)")
    ax.set_ylabel("shear stress tau (kPa)")
    ax.set_xlim(left=0)
    ax.set_ylim(bottom=0)
    ax.legend(fontsize=7)
    ax.set_title("yield loci, v_peak 0 (stars: pre-shear points)", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def results_table(pairs, targets: dict[int, list[float]]) -> str:
    """The locus quantities of both, and tau per measured normal stress (``targets``: the
    shear stage's target sigma of each simulated trial, Pa, in table order)."""
    keys = ("sigma_c", "sigma_1", "ff_c", "phi_e", "phi_i", "tau_c")
    lines = ["| locus | source | " + " | ".join(keys) + " |", "|" + "---|" * (len(keys) + 2)]
    for yl, sim, meas in pairs:
        for res in (meas, sim):
            if res.values is None:
                lines.append(f"| YL{yl} | {res.data.source} | not analysed: "
                             f"{res.error.split(' lies ')[-1]} |" + " |" * (len(keys) - 1))
                continue
            v = dict(res.values)
            cells = [f"{np.degrees(v[k]):.1f} deg" if k.startswith("phi") else f"{v[k]:.3g}"
                     for k in keys]
            lines.append(f"| YL{yl} | {res.data.source} | " + " | ".join(cells) + " |")
    lines += ["", "| locus | sigma measured (kPa) | tau measured, mean (kPa) | sigma simulated, "
              "mean (kPa) | tau simulated, mean (kPa) | tau difference |",
              "|---|---|---|---|---|---|"]
    for yl, sim, meas in pairs:
        groups = shear_calibration._grouped(meas.data.sigma, meas.data.tau)
        centres = np.array([g[0] for g in groups])
        # each simulated trial belongs to the measured normal stress its servo aimed at
        target = np.array(targets[yl]) / 1e3
        owner = np.argmin(np.abs(target[:, None] - centres[None, :]), axis=1)
        for k, (sm, tm) in enumerate(groups):
            sel = owner == k
            if not sel.any():
                continue
            ss, ts = float(sim.data.sigma[sel].mean()), float(sim.data.tau[sel].mean())
            lines.append(f"| YL{yl} | {sm:.3f} | {tm:.3f} | {ss:.3f} | {ts:.3f} "
                         f"| {100 * (ts / tm - 1):+.0f} % |")
    return "\n".join(lines) + "\n"


def paired_table(plain: Path, vibrated: Path, v_peak_mm_s: float) -> str:
    """Trials of the same packing and load without and with vibration, side by side (kPa)."""
    def key(r):
        return r["pack.seed"], r["wall_drivers.0.stages.3.stress"]

    base = {key(r): r for r in _runs(plain / "summary.csv")}
    lines = [f"| seed | sigma target | tau_pre 0 | tau_pre {v_peak_mm_s:g} mm/s | tau_peak 0 | "
             f"tau_peak {v_peak_mm_s:g} mm/s | sigma 0 | sigma {v_peak_mm_s:g} mm/s |",
             "|---|---|---|---|---|---|---|---|"]
    for r in _runs(vibrated / "summary.csv"):
        b = base.get(key(r))
        if b is None:
            continue
        cells = [float(x[f"shear_cell.{q}"]) / 1e3 for q in ("tau_pre", "tau_peak", "sigma")
                 for x in (b, r)]
        lines.append(f"| {r['pack.seed']} | {float(key(r)[1]) / 1e3:.3f} | "
                     + " | ".join(f"{c:.3f}" for c in cells) + " |")
    return "\n".join(lines) + "\n"


def profile_figure(checkpoints: list[Path], path: Path) -> None:
    """The velocity profile across the sample at the end of the pre-shear (from each fill's
    checkpoint): the particles' mean velocity along the shear direction x in 1 d slices of
    height, over the lid's. Why: the shear should spread over the bed, not slip at the walls."""
    from granflow.io import checkpoint

    fig, ax = plt.subplots(figsize=(4.5, 4.5))
    for k, ck in enumerate(checkpoints):
        st = checkpoint.load(ck).state
        pos, vel = np.asarray(st["P"]["pos"]), np.asarray(st["P"]["vel"])
        geo, wvel = np.asarray(st["W"]["geo"]), np.asarray(st["W"]["vel"])
        v_lid = float(wvel[:, 0].max())  # the lid is the wall that moves along x
        d = 2.0 * float(np.mean(st["P"]["rad"]))
        z = pos[:, 2] / d
        edges = np.arange(0.0, z.max() + 1.0, 1.0)
        which = np.digitize(z, edges) - 1
        mids = [0.5 * (edges[j] + edges[j + 1]) for j in range(len(edges) - 1) if (which == j).any()]
        means = [vel[which == j, 0].mean() / v_lid for j in range(len(edges) - 1)
                 if (which == j).any()]
        ax.plot(means, mids, "o-", ms=3, lw=0.8, label=f"packing {k + 1}")
        lid = geo[wvel[:, 0] > 0.0][:, [2, 5, 8]] / d
        base_top = float(geo[wvel[:, 0] == 0.0][:, [2, 5, 8]].max() / d)
        for z0, z1 in ((0.0, base_top), (float(lid.min()), float(lid.max()))):
            ax.axhspan(z0, z1, color="0.85", lw=0)
    ax.plot([0, 1], [base_top, float(lid.min())], "k:", lw=0.8,
            label="uniform shear between the crests")
    ax.set_xlabel("mean velocity along x / lid's")
    ax.set_ylabel("height / d (grey: the teeth)")
    ax.legend(fontsize=7, loc="upper left")
    ax.set_title("end of pre-shear", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def smoothed_peak(run_h5: Path, stage: int = 3, strain: float = 0.02) -> float:
    """The largest running mean of tau (Pa) over ``strain`` of shear in the shear stage (the
    lid's travel over the gap). Why: the diagnostic's tau_peak is the largest sample, which
    in a cell of a thousand spheres rides on fluctuations of several per cent."""
    with h5py.File(run_h5) as f:
        g = f["timeseries/shear_cell"]
        sel = g["stage"][:] == stage
        tau, x, gap = g["tau"][:][sel], g["x"][:][sel], g["gap"][:][sel]
    gamma = (x - x[0]) / gap.mean()
    n = max(1, int(np.searchsorted(gamma, strain)))
    if n >= len(tau):
        return float(tau.mean())
    run = np.convolve(tau, np.ones(n) / n, mode="valid")
    return float(run.max())


def trials_table(summary: Path) -> str:
    """Each trial's shear stage: sigma against its target, tau_peak (largest sample), the
    smoothed peak (:func:`smoothed_peak`) and tau_end (Pa)."""
    lines = ["| packing | sigma target | sigma (mean) | sigma - target | tau_peak | tau_peak, "
             "0.02-strain mean | tau_end |", "|---|---|---|---|---|---|---|"]
    for r in _runs(summary):
        target, sig = float(r["wall_drivers.0.stages.3.stress"]), float(r["shear_cell.sigma"])
        peak = smoothed_peak(summary.parent / r["output"])
        lines.append(f"| {r.get('pack.seed', '')} | {target:.0f} | {sig:.0f} | "
                     f"{sig / target - 1:+.1%} | {float(r['shear_cell.tau_peak']):.0f} | "
                     f"{peak:.0f} | {float(r['shear_cell.tau_end']):.0f} |")
    return "\n".join(lines) + "\n"


def packing_table(summary: Path) -> str:
    """Per packing (fill or seed): the pre-shear point, its drift across the steady window,
    the wall slip and the porosity; then the spread of tau_peak between the packings at each
    normal stress (the cell-size check: it shrinks as the cell grows)."""
    fills = {tuple(p.items()): out for p, out in shear_cell._fills(summary.parent / "fills.csv")}
    keys = ("sigma_pre", "tau_pre", "sigma_pre_drift", "tau_pre_drift", "slip_lid", "slip_base",
            "porosity", "contacts_pre")
    lines = ["| packing | " + " | ".join(keys) + " |", "|" + "---|" * (len(keys) + 1)]
    for params, out in fills.items():
        with h5py.File(out) as f:
            m = {k: float(f["summary"].attrs[f"shear_cell.{k}"]) for k in keys}
        cells = [f"{m[k]:.0f}" if k in ("sigma_pre", "tau_pre") else f"{m[k]:+.3f}"
                 if "drift" in k else f"{m[k]:.3g}" for k in keys]
        lines.append(f"| {', '.join(f'{k}={v}' for k, v in params)} | " + " | ".join(cells) + " |")
    runs = _runs(summary)
    by_stress: dict[str, list[float]] = {}
    for r in runs:
        by_stress.setdefault(r["wall_drivers.0.stages.3.stress"], []).append(
            float(r["shear_cell.tau_peak"]))
    lines += ["", "| sigma target (Pa) | tau_peak per packing (Pa) | spread (max - min) / mean |",
              "|---|---|---|"]
    for s, taus in by_stress.items():
        a = np.array(taus)
        lines.append(f"| {float(s):.0f} | {', '.join(f'{x:.0f}' for x in a)} | "
                     f"{np.ptp(a) / a.mean():.0%} |")
    return "\n".join(lines) + "\n"


def _analysed(table: Path):
    """The simulated locus analysed by granflow shear, or, where the analysis refuses it (a
    pre-shear point below its own locus: no Mohr circle), its data with values None and the
    reason."""
    try:
        return shear.analyse(load_dataset(table)).loci[0]
    except ShearDataError as exc:
        return SimpleNamespace(data=load_dataset(table).yield_loci[0], values=None, error=str(exc))


def main(argv=None) -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", default="runs/sweeps", help="folder of the locus sweeps")
    ap.add_argument("--loci", type=int, nargs="+", default=[1])
    ap.add_argument("--vibrated", nargs=2, metavar=("SWEEP_DIR", "V_PEAK_MM_S"),
                    help="a vibrated sweep of the first locus, compared trial by trial")
    ap.add_argument("--sweep", default="shear_cell_yl{yl}", help="the sweeps' folder names "
                    "(e.g. shear_cell_yl{yl}_large: the larger cell's, pre-shear in fills)")
    ap.add_argument("--tag", default="", help="appended to every written file's name")
    a = ap.parse_args(argv)
    OUT.mkdir(parents=True, exist_ok=True)
    measured = {lc.source: lc for lc in load_example("thesis").yield_loci}
    pairs = []
    targets = {}
    for yl in a.loci:
        sweep = Path(a.runs) / a.sweep.format(yl=yl)
        table = shear_cell.table_from_sweep(sweep / "summary.csv",
                                            OUT / f"sim_yield_locus_0mms_YL{yl}{a.tag}.csv", 0.0)
        sim = _analysed(table)
        meas_ds = load_example("thesis")
        meas_ds.yield_loci = [measured[MEASURED[yl]]]
        meas = shear.analyse(meas_ds).loci[0]
        pairs.append((yl, sim, meas))
        targets[yl] = [float(r["wall_drivers.0.stages.3.stress"])
                       for r in _runs(sweep / "summary.csv")]
        if yl == a.loci[0]:
            first = _runs(sweep / "summary.csv")[0]
            fill = [out for p, out in shear_cell._fills(sweep / "fills.csv")
                    if all(first.get(k) == v for k, v in p.items())]
            trial_history(fill + [sweep / first["output"]], OUT / f"trial_history{a.tag}.png")
    loci_figure(pairs, OUT / f"loci{a.tag}.png")
    text = results_table(pairs, targets)
    summary = Path(a.runs) / a.sweep.format(yl=a.loci[0]) / "summary.csv"
    text += "\n" + packing_table(summary) + "\n" + trials_table(summary)
    fills = [checkpoint_path(out) for _, out in shear_cell._fills(summary.parent / "fills.csv")]
    if fills:
        profile_figure(fills, OUT / f"profile{a.tag}.png")
    if a.vibrated:
        text += "\n" + paired_table(Path(a.runs) / f"shear_cell_yl{a.loci[0]}",
                                    Path(a.vibrated[0]), float(a.vibrated[1]))
    (OUT / f"results{a.tag}.md").write_text(text)
    print(text)


if __name__ == "__main__":
    main()
