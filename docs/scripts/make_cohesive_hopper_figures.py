"""Figures and tables of docs/studies/cohesive-hopper.md from the summaries of the cohesive-hopper
sweeps (configs/sweeps/cohesive_hopper_*.yaml).

    granflow sweep configs/sweeps/cohesive_hopper_coarse.yaml      # the coarse study (here)
    python docs/scripts/make_cohesive_hopper_figures.py            # its figures and table
    python docs/scripts/make_cohesive_hopper_figures.py --replicas # the replica sweep (3 seeds)
                                                                   # and the half hopper's
    python docs/scripts/make_cohesive_hopper_figures.py --full     # the full study's sweeps
    python docs/scripts/make_cohesive_hopper_figures.py --gamma    # the (Bo, Gamma) map
    python docs/scripts/make_cohesive_hopper_figures.py --lower    # the lower fill's breaks
    python docs/scripts/make_cohesive_hopper_figures.py --variants # what vibrates, f, amplitude

Each sweep directory's ``summary.csv`` gives one row per discharge (the Bond number from
contact_model.f0, the vibration from the driver's frequency and v_peak, the arching and flow
outputs). Figures: the flow/no-flow map over (Bo, Gamma = 2 pi f v_peak / g), with the number of
replicas that were blocked at the end; the particles discharged vs Gamma per Bond number (the
mean over the seeds with its two-sided 95 % Student-t interval, mean +- t(0.975, n - 1) s /
sqrt(n)); pulsed vs continuous where both sweeps exist; and the arch pictures of one run (one
whose arch broke, where there is one) copied next to them. Markdown tables of every run and of
every point (mean, standard error, t-interval) are printed; with --replicas also the half
hopper's particles discharged against half the full hopper's (Welch's t-test).
"""
from __future__ import annotations

import argparse
import csv
import math
import shutil
from collections import defaultdict
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[2]
FIG = ROOT / "docs" / "figures" / "cohesive_hopper"
WEIGHT = 0.1043  # N, m g of the small hopper's mean particle (configs/hopper/cohesive/small)
G = 9.81
F0, FREQ, VPEAK = "contact_model.f0", "wall_drivers.0.frequency", "wall_drivers.0.v_peak"
SEED = "generate.seed"
BASE_FREQ = 50.0  # Hz: the driver frequency of the sweeps' base configs where it is not varied


def read(directory: Path) -> list[dict]:
    """The finished runs of a sweep's summary, each with the sweep file's scalar ``fixed``
    values (a Bond number fixed for every run, say) where its summary has no such column."""
    path = directory / "summary.csv"
    if not path.exists():
        return []
    sweep = ROOT / "configs" / "sweeps" / f"{directory.name}.yaml"
    fixed = yaml.safe_load(sweep.read_text()).get("fixed", {}) if sweep.exists() else {}
    fixed = {k: str(v) for k, v in fixed.items() if isinstance(v, int | float)}
    with open(path, newline="") as fh:
        return [fixed | r for r in csv.DictReader(fh) if r["status"] == "ok"]


def num(row: dict, key: str, default: float = math.nan) -> float:
    v = row.get(key, "")
    return float(v) if v not in ("", None) else default


def gamma(row: dict, freq: float | None = None, vpeak: float | None = None) -> float:
    """Peak acceleration of the driver over g (0 without a driver)."""
    f = num(row, FREQ, BASE_FREQ if freq is None else freq)
    v = num(row, VPEAK, vpeak or 0.0)
    return 2 * math.pi * f * v / G


def points(rows: list[dict], freq: float | None, vpeak: float | None) -> dict:
    """(Bo, Gamma) -> list of rows (the replicas)."""
    out = defaultdict(list)
    for r in rows:
        bo = round(num(r, F0) / WEIGHT, 1)
        out[(bo, round(gamma(r, freq, vpeak), 2))].append(r)
    return out


def flow_map(pts: dict, title: str, path: Path) -> None:
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(6.4, 4.4))
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    for (bo, gam), reps in sorted(pts.items()):
        blocked = sum(num(r, "arching.blocked_at_end") == 1 for r in reps)
        frac = blocked / len(reps)
        ax.scatter([gam], [bo], s=240, c=[[frac, 0.2, 1 - frac]], marker="s" if frac else "o",
                   edgecolors="k")
        ax.annotate(f"{blocked}/{len(reps)}", (gam, bo), textcoords="offset points",
                    xytext=(0, 13), ha="center", fontsize=8)
    ax.margins(x=0.08, y=0.15)  # room for the k/n labels above the top row
    ax.set_xlabel("vibration intensity Gamma = 2 pi f v_peak / g")
    ax.set_ylabel("Bond number Bo = f0 / (m g)")
    ax.set_title(f"{title}: red squares blocked at the end (k/n replicas), blue circles flowing",
                 fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=120)


def interval(vals: list[float], level: float = 0.95) -> tuple[float, float, float]:
    """(mean, standard error, half-width of the two-sided Student-t interval at ``level``) of
    replicas; the error terms are nan for a single replica."""
    from scipy import stats

    n = len(vals)
    mean = sum(vals) / n
    if n < 2:
        return mean, math.nan, math.nan
    se = math.sqrt(sum((v - mean) ** 2 for v in vals) / (n - 1) / n)
    return mean, se, float(stats.t.ppf(0.5 + level / 2, n - 1)) * se


def rate_plot(series: dict[str, dict], path: Path) -> None:
    """Particles discharged vs Gamma, one line per (label, Bo): the mean over the replicas
    with its 95 % t-interval (no bar for a single replica)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(6.4, 4.4))
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    for label, pts in series.items():
        by_bo = defaultdict(list)
        for (bo, gam), reps in pts.items():
            mean, _, half = interval([num(r, "arching.discharged") for r in reps])
            by_bo[bo].append((gam, mean, 0.0 if math.isnan(half) else half))
        for bo, rows in sorted(by_bo.items()):
            rows.sort()
            ax.errorbar([r[0] for r in rows], [r[1] for r in rows], yerr=[r[2] for r in rows],
                        marker="o", capsize=3, label=f"{label}, Bo = {bo:g}")
    ax.set_xlabel("vibration intensity Gamma = 2 pi f v_peak / g")
    ax.set_ylabel("particles discharged (mean, 95 % t-interval)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=120)


def table(pts: dict, label: str) -> list[str]:
    lines = []
    for (bo, gam), reps in sorted(pts.items()):
        for r in reps:
            t_arch, t_break = num(r, "arching.t_first_arch"), num(r, "arching.t_break")
            freq = num(r, FREQ, BASE_FREQ if gam else 0.0)
            lines.append(
                f"| {label} | {bo:g} | {freq:g} | {num(r, VPEAK, 0):g} | {gam:.2f} | "
                f"{int(num(r, SEED, 0))} | {int(num(r, 'arching.discharged'))} | "
                + (f"{t_arch:.3f}" if math.isfinite(t_arch) else "-") + " | "
                + (f"{t_break:.3f}" if math.isfinite(t_break) else "-") + " | "
                + ("blocked" if num(r, "arching.blocked_at_end") == 1 else "flowing") + " | "
                + f"{num(r, 'arching.span') * 1e3:.0f} |".replace("nan", "-"))
    return lines


def point_table(pts: dict, label: str) -> list[str]:
    """One line per (Bo, Gamma): replicas, blocked at the end, particles discharged (mean,
    standard error, 95 % t-interval), arches formed and broken, mean time of the first arch."""
    lines = []
    for (bo, gam), reps in sorted(pts.items()):
        mean, se, half = interval([num(r, "arching.discharged") for r in reps])
        arched = [num(r, "arching.t_first_arch") for r in reps if num(r, "arching.arched") == 1]
        broke = sum(math.isfinite(num(r, "arching.t_break")) for r in reps)
        blocked = sum(num(r, "arching.blocked_at_end") == 1 for r in reps)
        t_arch = f"{sum(arched) / len(arched):.3f}" if arched else "-"
        err = "-" if math.isnan(se) else f"{se:.1f}"
        ci = "-" if math.isnan(half) else f"{mean - half:.1f} - {mean + half:.1f}"
        lines.append(f"| {label} | {bo:g} | {gam:.2f} | {len(reps)} | {blocked}/{len(reps)} | "
                     f"{mean:.1f} | {err} | {ci} | {len(arched)} | {broke} | {t_arch} |")
    return lines


POINT_HEAD = ["| sweep | Bo | Gamma | replicas | blocked at the end | discharged (mean) | "
              "standard error | 95 % t-interval | arched | arch broke | t first arch, mean (s) |",
              "|---|---|---|---|---|---|---|---|---|---|---|"]


def half_table(full: dict, half: dict) -> list[str]:
    """The half hopper's particles discharged against half the full hopper's at the same
    (Bo, Gamma = 0): means +- standard errors and Welch's t-test of the difference."""
    from scipy import stats

    lines = ["| Bo | full hopper (mean +- SE) | half of it | half hopper (mean +- SE) | "
             "difference | Welch p |", "|---|---|---|---|---|---|"]
    for key in sorted(set(full) & set(half)):
        f = [num(r, "arching.discharged") for r in full[key]]
        h = [num(r, "arching.discharged") for r in half[key]]
        fm, fse, _ = interval(f)
        hm, hse, _ = interval(h)
        p = (float(stats.ttest_ind(h, [v / 2 for v in f], equal_var=False).pvalue)
             if min(len(f), len(h)) > 1 and (fse > 0 or hse > 0) else math.nan)
        lines.append(f"| {key[0]:g} | {fm:.1f} +- {fse:.1f} ({len(f)}) | {fm / 2:.1f} +- "
                     f"{fse / 2:.1f} | {hm:.1f} +- {hse:.1f} ({len(h)}) | {hm - fm / 2:+.1f} | "
                     + ("-" if math.isnan(p) else f"{p:.2f}") + " |")
    return lines


def copy_pictures(directory: Path, rows: list[dict], stem: str) -> list[str]:
    """The arch pictures of one run as FIG/<stem>_<name>.png: of the runs whose arch broke
    (they have a ``_broken`` picture) the most strongly vibrated one (the lowest seed of
    those), else the first run that has any."""
    out = []
    broken = [r for r in rows if list((directory / r["run_id"] / "run_arches").glob("*_broken.png"))]
    broken.sort(key=lambda r: (-gamma(r), num(r, SEED, 0)))
    for r in broken + rows:
        d = directory / r["run_id"] / "run_arches"
        if d.is_dir():
            for png in sorted(d.glob("*.png")):
                target = FIG / f"{stem}_{png.name}"
                shutil.copy(png, target)
                out.append(target.name)
            if out:
                return out
    return out


WALLS = "wall_drivers.0.walls"


def variant_table(rows: list[dict]) -> list[str]:
    """One line per vibration of a zip sweep (Bo, what vibrates, f, v_peak, amplitude,
    Gamma): the replicas' particles discharged (mean and 95 % t-interval), how many arches
    broke and the mean time of the break, how many replicas were blocked at the end."""
    by = defaultdict(list)
    for r in rows:
        key = (round(num(r, F0) / WEIGHT, 1), r.get(WALLS, "").replace('"', "").strip("[]"), num(r, FREQ),
               num(r, VPEAK))
        by[key].append(r)
    lines = ["| Bo | vibrated | f (Hz) | v_peak (m/s) | amplitude (mm) | Gamma | replicas | "
             "discharged (mean) | 95 % t-interval | arch broke | t break, mean (s) | "
             "blocked at the end |", "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for (bo, walls, f, v), reps in by.items():
        mean, _, half = interval([num(r, "arching.discharged") for r in reps])
        breaks = [num(r, "arching.t_break") for r in reps
                  if math.isfinite(num(r, "arching.t_break"))]
        blocked = sum(num(r, "arching.blocked_at_end") == 1 for r in reps)
        ci = "-" if math.isnan(half) else f"{mean - half:.1f} - {mean + half:.1f}"
        lines.append(f"| {bo:g} | {walls if v else 'none'} | {f:g} | {v:g} | "
                     f"{v / (2 * math.pi * f) * 1e3:.2f} | {2 * math.pi * f * v / G:.1f} | "
                     f"{len(reps)} | {mean:.1f} | {ci} | {len(breaks)}/{len(reps)} | "
                     + (f"{sum(breaks) / len(breaks):.3f}" if breaks else "-")
                     + f" | {blocked}/{len(reps)} |")
    return lines


SWEEPS = {"coarse": ["coarse"], "full": ["reference", "continuous", "pulsed"],
          "replicas": ["replicas", "half"], "gamma": ["gamma"], "lower": ["lower"],
          "variants": ["lower_variants"]}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--full", action="store_true", help="the full study's sweeps")
    ap.add_argument("--replicas", action="store_true", help="the replica sweep (three seeds "
                    "per point) and the half-hopper sweep")
    ap.add_argument("--gamma", action="store_true", help="the map over Bond number and "
                    "vibration intensity (three seeds per point)")
    ap.add_argument("--lower", action="store_true", help="the hopper filled below its insert, "
                    "vibrated from t = 0.15 s (five seeds)")
    ap.add_argument("--variants", action="store_true", help="the lower fill under other "
                    "vibrations: frequency, amplitude, what vibrates, Bo = 50")
    ap.add_argument("--runs", default="runs/sweeps", help="where the sweeps' directories are")
    args = ap.parse_args()
    FIG.mkdir(parents=True, exist_ok=True)
    runs = Path(args.runs)
    stem = next((k for k in SWEEPS if k != "coarse" and getattr(args, k)), "coarse")
    names = [f"cohesive_hopper_{n}" for n in SWEEPS[stem]]
    series, head, point_lines = {}, True, []
    for name in names:
        rows = read(runs / name)
        if not rows:
            print(f"{runs / name}: no finished runs (run granflow sweep "
                  f"configs/sweeps/{name}.yaml first)")
            continue
        if stem == "variants":  # a zip sweep: one line per vibration, not a (Bo, Gamma) grid
            print("\n".join(variant_table(rows)))
            continue
        label = name.removeprefix("cohesive_hopper_")
        still = label in ("reference", "half")  # no wall driver in these sweeps' base configs
        pts = points(rows, 0.0 if still else None, 0.0 if still else None)
        series[label] = pts
        flow_map(pts, name, FIG / f"{name}_map.png")
        if head:
            print("| sweep | Bo | f (Hz) | v_peak (m/s) | Gamma | seed | discharged | t first arch "
                  "(s) | t break (s) | at the end | arch span (mm) |")
            print("|---|---|---|---|---|---|---|---|---|---|---|")
            head = False
        print("\n".join(table(pts, label)))
        point_lines += point_table(pts, label)
        for png in copy_pictures(runs / name, rows, name):
            print(f"picture: docs/figures/cohesive_hopper/{png}")
    if series:
        print("\n" + "\n".join(POINT_HEAD + point_lines))
        if "replicas" in series and "half" in series:
            print("\n" + "\n".join(half_table(series["replicas"], series["half"])))
        rate_plot(series, FIG / f"{stem}_discharged.png")
        print(f"figures in {FIG.relative_to(ROOT)}")


if __name__ == "__main__":
    main()
