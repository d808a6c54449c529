"""Report of a shear-test analysis: figures (analogues of thesis Figs. 26-29 and 31-35), tables
(CSV, Markdown, JSON) and a short text summary for the terminal.

Figures use matplotlib's Agg backend (no display needed).  Stresses in kPa; the human-readable
tables give angles in degrees (the JSON keeps radians).
"""
from __future__ import annotations

import csv
import json
import math
from pathlib import Path

import numpy as np

from granflow.studies.shear import QUANTITIES, ShearResults
from granflow.studies.shear_locus import FLOW_CLASSES, LocusResult
from granflow.studies.shear_wall import roberts_ratio

FIGURES = {
    "fig26": "fig26_yield_loci_mohr.png",
    "fig27": "fig27_stresses_vs_vpeak.png",
    "fig28": "fig28_flow_function.png",
    "fig29": "fig29_friction_angles_vs_vpeak.png",
    "fig31": "fig31_wall_ratio_vs_vpeak.png",
    "fig33": "fig33_roberts_fit.png",
    "fig34": "fig34_wall_yield_loci_low_v.png",
    "fig35": "fig35_wall_yield_loci_high_v.png",
}

LOCUS_HEADER = ("source", "YL", "v_peak", "sigma_M", "sigma_R", "sigma_c", "sigma_1", "sigma_2",
                "tau_c", "ff_c", "phi_e", "phi_i", "class")
LOCUS_UNITS = ("", "", "mm/s", "kPa", "kPa", "kPa", "kPa", "kPa", "kPa", "-", "deg", "deg", "")
WALL_HEADER = ("source", "m_m", "sigma_w", "tau_w0", "beta_w", "beta_w 95% CI", "gamma_w",
               "gamma_w 95% CI", "R^2", "n", "fit")
WALL_UNITS = ("", "kg", "kPa", "kPa", "kPa", "kPa", "mm/s", "mm/s", "-", "", "")
_DEG = 180.0 / math.pi


def _fmt(x: float | None, digits: int = 3) -> str:
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return "-"
    if isinstance(x, float) and math.isinf(x):
        return "inf"
    return f"{x:.{digits}f}"


def _v(r: LocusResult) -> str:
    return "-" if r.v_peak_mm_s is None else f"{r.v_peak_mm_s:g}"


def locus_rows(res: ShearResults, with_uncertainty: bool = False) -> list[list[str]]:
    """Rows of the yield-locus table (stresses kPa, angles degrees)."""
    rows = []
    for r in res.loci:
        cells = [r.data.source, "-" if r.data.yield_locus is None else str(r.data.yield_locus),
                 _v(r)]
        for q in QUANTITIES:
            scale = _DEG if q.startswith("phi") else 1.0
            digits = 1 if q.startswith("phi") else 3
            text = _fmt(r.values[q] * scale, digits)
            if with_uncertainty and math.isfinite(r.uncertainty.get(q, math.nan)):
                text += f" ± {_fmt(r.uncertainty[q] * scale, digits)}"
            cells.append(text)
        cells.append(r.flow_class)
        rows.append(cells)
    return rows


def wall_rows(res: ShearResults) -> list[list[str]]:
    """Rows of the wall table: Roberts fit per normal load (gamma_w in mm/s)."""
    rows = []
    for w in res.wall:
        f = w.fit
        m = "-" if w.data.m_m_kg is None else f"{w.data.m_m_kg:g}"
        if f is None:
            rows.append([w.data.source, m, _fmt(w.sigma_w), _fmt(w.tau_w0), "-", "-", "-", "-",
                         "-", str(w.tau_w.size), "skipped"])
            continue
        rows.append([
            w.data.source, m, _fmt(w.sigma_w), _fmt(w.tau_w0), _fmt(f.beta_w),
            f"[{_fmt(f.beta_w_ci[0])}, {_fmt(f.beta_w_ci[1])}]", _fmt(f.gamma_w * 1e3, 2),
            f"[{_fmt(f.gamma_w_ci[0] * 1e3, 2)}, {_fmt(f.gamma_w_ci[1] * 1e3, 2)}]",
            _fmt(f.r_squared), str(f.n), "ok" if f.identifiable else "not identifiable",
        ])
    return rows


def text_table(header, units, rows) -> str:
    """Fixed-width text table."""
    cols = [list(header), list(units), *rows]
    widths = [max(len(str(c[i])) for c in cols) for i in range(len(header))]
    lines = ["  ".join(str(c[i]).rjust(widths[i]) for i in range(len(header))) for c in cols]
    lines.insert(2, "  ".join("-" * w for w in widths))
    return "\n".join(lines)


def markdown_table(header, units, rows) -> str:
    head = [f"{h} [{u}]" if u else h for h, u in zip(header, units, strict=True)]
    out = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    out += ["| " + " | ".join(r) + " |" for r in rows]
    return "\n".join(out)


def summary(res: ShearResults) -> str:
    """Short text summary for the terminal: warnings, both tables, flow classes."""
    parts = [f"Shear-test analysis of '{res.dataset.name}' (yield locus fit: {res.method})"]
    if res.warnings:
        parts.append("Warnings:\n" + "\n".join(f"  - {w}" for w in res.warnings))
    if res.loci:
        parts.append("Yield loci (1-sigma uncertainties in the JSON and results.md):\n"
                     + text_table(LOCUS_HEADER, LOCUS_UNITS, locus_rows(res)))
        ff = []
        for g in res.flow_function:
            pts = ", ".join(f"{r.data.source}: ff_c={r.values['ff_c']:.2f}" for r in g.results)
            v = "-" if g.v_peak_mm_s is None else f"{g.v_peak_mm_s:g}"
            ff.append(f"  v_peak={v} mm/s: {pts} -> {', '.join(g.classes)}")
        parts.append("Flow function (thesis Table 1 classes):\n" + "\n".join(ff))
        tr = [t for t in res.trends if t.quantity in ("sigma_c", "sigma_1", "phi_e", "phi_i")]
        if any(math.isfinite(t.change_percent) for t in tr):
            parts.append("Change from lowest to highest v_peak:\n" + "\n".join(
                f"  YL{t.yield_locus} {t.quantity}: {t.change_percent:+.1f} %" for t in tr))
    if res.wall:
        parts.append("Wall shear, Roberts' criterion tau_w/tau_w0 = 1 - (beta_w/tau_w0)"
                     "(1 - exp(-v_peak/gamma_w)):\n"
                     + text_table(WALL_HEADER, WALL_UNITS, wall_rows(res)))
    if res.wall_loci:
        parts.append("Wall yield loci tau_w = tau_a + tan(phi) sigma_w per v_peak band:\n"
                     + "\n".join(f"  {wl.label:>20}: tau_a = {wl.tau_a:+.3f} kPa, "
                                 f"phi = {wl.phi_slope * _DEG:.1f} deg" for wl in res.wall_loci))
    return "\n\n".join(parts)


# --------------------------------------------------------------------------- files


def write_tables(res: ShearResults, out: Path) -> list[Path]:
    """results.json, yield_loci.csv, wall.csv and results.md in ``out``."""
    out.mkdir(parents=True, exist_ok=True)
    data = res.to_dict()
    paths = [out / "results.json", out / "yield_loci.csv", out / "wall.csv", out / "results.md"]
    paths[0].write_text(json.dumps(data, indent=2) + "\n", encoding="utf-8")
    with paths[1].open("w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh)
        keys = ["source", "yield_locus", "v_peak_mm_s", *QUANTITIES, "flow_class"]
        w.writerow(keys + [f"u_{q}" for q in QUANTITIES])
        for e in data["yield_loci"]:
            w.writerow([e[k] for k in keys] + [e["uncertainty"][q] for q in QUANTITIES])
    with paths[2].open("w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh)
        keys = ["source", "m_m_kg", "sigma_w", "tau_w0", "phi_w0", "beta_w", "gamma_w",
                "r_squared", "n_points", "identifiable"]
        w.writerow(keys + ["beta_w_ci95_lo", "beta_w_ci95_hi", "gamma_w_ci95_lo",
                           "gamma_w_ci95_hi"])
        for e in data["wall"]:
            ci = (e["beta_w_ci95"] or [None, None]) + (e["gamma_w_ci95"] or [None, None])
            w.writerow([e[k] for k in keys] + ci)
    md = [f"# Shear-test analysis: {res.dataset.name}", "",
          f"Yield-locus fit: `{res.method}`. Stresses in kPa, angles in degrees, "
          "± one standard uncertainty.", ""]
    if res.warnings:
        md += ["## Warnings", ""] + [f"- {w}" for w in res.warnings] + [""]
    if res.loci:
        md += ["## Yield loci", "", markdown_table(LOCUS_HEADER, LOCUS_UNITS,
                                                   locus_rows(res, True)), ""]
    if res.wall:
        md += ["## Wall shear (Roberts' criterion)", "",
               markdown_table(WALL_HEADER, WALL_UNITS, wall_rows(res)), ""]
    paths[3].write_text("\n".join(md), encoding="utf-8")
    return paths


def write_report(res: ShearResults, out: str | Path) -> list[Path]:
    """Write tables and figures to the folder ``out``; returns the files written."""
    out = Path(out)
    return write_tables(res, out) + write_figures(res, out)


def write_figures(res: ShearResults, out: Path) -> list[Path]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out.mkdir(parents=True, exist_ok=True)
    written = []
    makers = []
    if res.loci:
        makers += [("fig26", _fig_loci), ("fig27", _fig_stresses), ("fig28", _fig_flow_function),
                   ("fig29", _fig_angles)]
    if res.wall:
        makers += [("fig31", _fig_wall_ratio), ("fig33", _fig_roberts)]
    if res.wall_loci:
        makers += [("fig34", lambda r, p: _fig_wall_loci(r, p, low=True)),
                   ("fig35", lambda r, p: _fig_wall_loci(r, p, low=False))]
    for key, make in makers:
        fig = make(res, plt)
        path = out / FIGURES[key]
        fig.savefig(path, dpi=120)
        plt.close(fig)
        written.append(path)
    return written


def _colours(plt, n: int):
    cmap = plt.get_cmap("viridis")
    return [cmap(0.85 * i / max(n - 1, 1)) for i in range(n)]


def _v_groups(res: ShearResults) -> list[tuple[float | None, list[LocusResult]]]:
    return [(g.v_peak_mm_s, sorted(g.results, key=lambda r: r.data.yield_locus or 0))
            for g in res.flow_function]


def _half_circle(ax, centre: float, radius: float, **kw) -> None:
    t = np.linspace(0, math.pi, 200)
    ax.plot(centre + radius * np.cos(t), radius * np.sin(t), **kw)


def _fig_loci(res: ShearResults, plt):
    groups = _v_groups(res)
    fig, axes = plt.subplots(1, len(groups), figsize=(5.2 * len(groups), 4.4), squeeze=False,
                             sharey=True)
    cols = {1: "tab:blue", 2: "tab:red"}
    smax = max(r.values["sigma_1"] for r in res.loci) * 1.05
    for ax, (v, members) in zip(axes[0], groups, strict=True):
        for r in members:
            c = cols.get(r.data.yield_locus, "tab:green")
            lab = f"{r.data.source} (YL{r.data.yield_locus})"
            ax.plot(r.data.sigma, r.data.tau, "o", color=c, ms=4, label=f"{lab} shear points")
            ax.errorbar(r.sigma_pre, r.tau_pre, xerr=r.sigma_pre_se, yerr=r.tau_pre_se, fmt="*",
                        color=c, ms=9, label=f"{lab} pre-shear")
            s = np.linspace(0.0, r.sigma_pre, 100)
            ax.plot(s, r.locus.tau(s), "-", color=c, lw=1.5)
            sc = r.values["sigma_c"]
            _half_circle(ax, sc / 2, sc / 2, color=c, ls="--", lw=1)
            _half_circle(ax, r.values["sigma_M"], r.values["sigma_R"], color=c, ls="-", lw=1)
        ax.set_title(f"v_peak = {'-' if v is None else f'{v:g}'} mm/s")
        ax.set_xlabel("normal stress σ [kPa]")
        ax.set_xlim(0, smax)
        ax.set_ylim(0, None)
        ax.set_aspect("equal", adjustable="box")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=6, loc="upper left")
    axes[0][0].set_ylabel("shear stress τ [kPa]")
    fig.suptitle("Yield loci with Mohr circles (σ_c: dashed, consolidation: solid)")
    fig.tight_layout()
    return fig


def _by_locus(res: ShearResults) -> dict:
    out: dict = {}
    for r in res.loci:
        if r.v_peak_mm_s is not None:
            out.setdefault(r.data.yield_locus, []).append(r)
    return {k: sorted(v, key=lambda r: r.v_peak_mm_s) for k, v in out.items()}


def _fig_stresses(res: ShearResults, plt):
    fig, ax = plt.subplots(figsize=(6, 4.4))
    marks = {"sigma_1": ("s", "σ_1"), "sigma_c": ("o", "σ_c"), "tau_c": ("^", "τ_c")}
    for yl, members in _by_locus(res).items():
        ls = "-" if yl == 1 else "--"
        v = [r.v_peak_mm_s for r in members]
        for q, (m, name) in marks.items():
            ax.errorbar(v, [r.values[q] for r in members],
                        yerr=[r.uncertainty[q] for r in members], marker=m, ls=ls, capsize=3,
                        label=f"{name} YL{yl}")
    ax.set_xlabel("v_peak [mm/s]")
    ax.set_ylabel("stress [kPa]")
    ax.set_title("σ_1, σ_c and τ_c against v_peak")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, ncol=2)
    fig.tight_layout()
    return fig


def _fig_flow_function(res: ShearResults, plt):
    fig, ax = plt.subplots(figsize=(6, 4.8))
    s1max = max(r.values["sigma_1"] for r in res.loci) * 1.25
    top = max(r.values["sigma_c"] for r in res.loci) * 1.5
    s = np.linspace(0.0, s1max, 50)
    # class regions between the lines sigma_c = sigma_1 / ff_c (thesis Table 1)
    shades = ["#f4cccc", "#fce5cd", "#fff2cc", "#d9ead3", "#cfe2f3"]
    for (lo, hi, name), shade in zip(FLOW_CLASSES, shades, strict=True):
        upper = np.full_like(s, top) if lo <= 0 or math.isinf(lo) else np.minimum(s / lo, top)
        lower = np.zeros_like(s) if math.isinf(hi) else np.minimum(s / hi, top)
        ax.fill_between(s, lower, upper, color=shade, lw=0)
        x = 0.8 * s1max
        y_hi = top if lo <= 0 or math.isinf(lo) else min(x / lo, top)
        y_lo = 0.0 if math.isinf(hi) else min(x / hi, top)
        if y_hi - y_lo > 0.04 * top:
            ax.text(x, 0.5 * (y_lo + y_hi), name, fontsize=7, ha="center", va="center")
    for ff in (1.0, 2.0, 4.0, 10.0):
        ax.plot(s, s / ff, color="grey", lw=0.6)
    colours = _colours(plt, len(res.flow_function))
    for c, g in zip(colours, res.flow_function, strict=True):
        v = "-" if g.v_peak_mm_s is None else f"{g.v_peak_mm_s:g}"
        ax.errorbar(g.sigma_1, g.sigma_c, xerr=[r.uncertainty["sigma_1"] for r in g.results],
                    yerr=[r.uncertainty["sigma_c"] for r in g.results], marker="o", ls="-",
                    color=c, capsize=3, label=f"v_peak = {v} mm/s")
    ax.set_xlim(0, s1max)
    ax.set_ylim(0, top)
    ax.set_xlabel("major consolidation stress σ_1 [kPa]")
    ax.set_ylabel("unconfined yield strength σ_c [kPa]")
    ax.set_title("Flow function; ff_c = σ_1/σ_c bands of thesis Table 1")
    ax.legend(fontsize=7, loc="upper left")
    fig.tight_layout()
    return fig


def _fig_angles(res: ShearResults, plt):
    fig, ax = plt.subplots(figsize=(6, 4.4))
    for yl, members in _by_locus(res).items():
        ls = "-" if yl == 1 else "--"
        v = [r.v_peak_mm_s for r in members]
        for q, m, name in (("phi_i", "o", "φ_i"), ("phi_e", "s", "φ_e")):
            ax.errorbar(v, [r.values[q] * _DEG for r in members],
                        yerr=[r.uncertainty[q] * _DEG for r in members], marker=m, ls=ls,
                        capsize=3, label=f"{name} YL{yl}")
    ax.set_xlabel("v_peak [mm/s]")
    ax.set_ylabel("angle [deg]")
    ax.set_title("Internal (φ_i) and effective (φ_e) friction angle against v_peak")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    return fig


def _wall_sorted(res: ShearResults):
    return sorted(res.wall, key=lambda w: w.sigma_w)


def _fig_wall_ratio(res: ShearResults, plt):
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    walls = _wall_sorted(res)
    for c, w in zip(_colours(plt, len(walls)), walls, strict=True):
        order = np.argsort(w.data.v_peak_mm_s, kind="stable")
        ax.plot(w.data.v_peak_mm_s[order], w.ratio[order], "o-", color=c, ms=4, lw=0.8,
                label=f"σ_w = {w.sigma_w:g} kPa")
    ax.set_xlabel("v_peak [mm/s]")
    ax.set_ylabel("τ_w / τ_w0 [-]")
    ax.set_title("Wall shear stress ratio against v_peak")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    return fig


def _fig_roberts(res: ShearResults, plt):
    walls = _wall_sorted(res)
    ncol = min(3, len(walls))
    nrow = math.ceil(len(walls) / ncol)
    fig, axes = plt.subplots(nrow, ncol, figsize=(4.2 * ncol, 3.4 * nrow), squeeze=False,
                             sharex=True, sharey=True)
    vmax = max(float(w.data.v_peak_mm_s.max()) for w in walls) * 1.05
    for ax, w in zip(axes.flat, walls, strict=False):
        ax.plot(w.data.v_peak_mm_s, w.ratio, "o", ms=4, color="tab:blue")
        f = w.fit
        if f is not None:
            v = np.linspace(0, vmax, 300)
            ok = f.identifiable
            ax.plot(v, roberts_ratio(v, f.beta_w, f.gamma_w, w.tau_w0), "-" if ok else ":",
                    color="tab:red")
            text = (f"β_w = {f.beta_w:.3g} kPa [{f.beta_w_ci[0]:.3g}, {f.beta_w_ci[1]:.3g}]\n"
                    f"γ_w = {f.gamma_w * 1e3:.3g} mm/s "
                    f"[{f.gamma_w_ci[0] * 1e3:.3g}, {f.gamma_w_ci[1] * 1e3:.3g}]\n"
                    f"R² = {f.r_squared:.3f}" + ("" if ok else "\nnot identifiable"))
            ax.text(0.97, 0.97, text, transform=ax.transAxes, ha="right", va="top", fontsize=6.5,
                    bbox={"boxstyle": "round", "fc": "white", "alpha": 0.8})
        ax.set_title(f"σ_w = {w.sigma_w:g} kPa", fontsize=9)
        ax.grid(alpha=0.3)
    for ax in axes.flat[len(walls):]:
        ax.set_visible(False)
    for ax in axes[-1]:
        ax.set_xlabel("v_peak [mm/s]")
    for ax in axes[:, 0]:
        ax.set_ylabel("τ_w / τ_w0 [-]")
    axes[0][0].set_ylim(0, 1.3)
    fig.suptitle("Roberts' criterion τ_w/τ_w0 = 1 − (β_w/τ_w0)(1 − exp(−v_peak/γ_w)), 95 % CI")
    fig.tight_layout()
    return fig


def _fig_wall_loci(res: ShearResults, plt, low: bool):
    fig, ax = plt.subplots(figsize=(6, 4.6))
    loci = [wl for wl in res.wall_loci
            if wl.v_hi == 0 or (wl.v_hi <= 10.0 if low else wl.v_lo >= 10.0)]
    smax = max(float(w.sigma_w) for w in res.wall) * 1.05
    for c, wl in zip(_colours(plt, len(loci)), loci, strict=True):
        ax.plot(wl.sigma_w, wl.tau_w, "o", color=c)
        s = np.array([0.0, smax])
        ax.plot(s, wl.tau_a + wl.slope * s, "-" if wl.v_hi == 0 else "--", color=c,
                label=f"{wl.label}: φ = {wl.phi_slope * _DEG:.1f}°, τ_a = {wl.tau_a:.2f} kPa")
    ax.set_xlim(0, smax)
    ax.set_ylim(0, None)
    ax.set_xlabel("wall normal stress σ_w [kPa]")
    ax.set_ylabel("wall shear stress τ_w [kPa]")
    which = "up to 10 mm/s" if low else "above 10 mm/s"
    ax.set_title(f"Wall yield loci, v_peak {which}, against v = 0")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="upper left")
    fig.tight_layout()
    return fig
