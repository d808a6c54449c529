"""Regenerate the validation figures in docs/figures/validation/ and the results table of
docs/validation.md, by running the engine itself.

Run from the repository root (paths are relative to this file, so any directory works):

    python docs/scripts/make_validation_figures.py

Every number comes from a granflow run: the thesis configs in configs/thesis/ are loaded with
``granflow.config.load_config(path, overrides)`` and run with
``granflow.experiment.run_experiment``; the energy-balance cases are built as plain dicts and
validated with ``granflow.config.validate``. The analytic references are those of
``granflow.analysis.analytic``. Four kernels are compiled (about 6 s each, then cached); the
whole script takes well under a minute afterwards.

Outputs: ``case2_damped_collision.png``, ``energy_balance.png``, ``case4_local_damping.png``,
``case1_friction_energy.png`` and ``results.md`` in docs/figures/validation/; the block between
the ``validation-results`` markers in docs/validation.md is replaced by the same table.
"""
from __future__ import annotations

import math
import re
import tempfile
import time
from pathlib import Path

import h5py
import matplotlib
import matplotlib.ticker
import numpy as np

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from granflow.analysis.analytic import hooke_dashpot_collision, reduced_mass, series  # noqa: E402
from granflow.config import load_config, validate  # noqa: E402
from granflow.experiment import run_experiment  # noqa: E402

DOCS = Path(__file__).resolve().parents[1]
ROOT = DOCS.parent
OUT = DOCS / "figures" / "validation"
THESIS = ROOT / "configs" / "thesis"
PAGE = DOCS / "validation.md"
QUIET = {"echo": lambda *a: None, "progress": False}

# tolerances stated in docs/validation.md (the same as the thesis configs' checks)
TOL_EN = 0.003          # |e_n - e_n,analytic| at dt = 1e-6 s, beta_n <= 0.8
TOL_TC = 0.01           # |t/t_analytic - 1| at dt = 1e-6 s, beta_n <= 0.8
TOL_DRIFT_UNDAMPED = 2e-4   # relative energy-balance drift at dt = 1e-6 s (undamped head-on)
TOL_DRIFT_OBLIQUE = 1e-3    # relative drift at dt = 1e-6 s (oblique, damping + friction)
TOL_FALL = 0.005        # relative, v(t) = (1 - alpha) g t (thesis case 4)
TOL_FRICTION = 0.01     # relative, E_f = min(mu_p, mu_w) m g slip (thesis case 1)

BETAS = [round(0.05 * k, 2) for k in range(20)] + [0.97, 0.99]
DTS_CASE2 = (1e-6, 2.5e-7)
DTS_ENERGY = (8e-6, 4e-6, 2e-6, 1e-6, 5e-7, 2.5e-7, 1.25e-7)
ALPHAS = (0.0, 0.2, 0.5, 0.9)
FRICTIONS = ((0.5, 1.0), (1.0, 0.5), (0.0, 1.0), (1.0, 1.0), (0.3, 0.3), (0.1, 0.7), (0.8, 0.2))


def thesis(name: str, overrides: list[str], out_path=None):
    return run_experiment(load_config(THESIS / name, overrides), out_path, **QUIET)


# -- (a) thesis case 2: e_n and t_c against the damped oscillator ---------------------------
def case2() -> dict:
    rows = []
    for tension in (True, False):
        name = "case2_head_on_tension.yaml" if tension else "case2_head_on_notension.yaml"
        for dt in DTS_CASE2:
            for beta in BETAS:
                r = thesis(name, [f"damping.0.beta_n={beta}", f"integration.dt={dt}"])
                m = r.measured
                st = r.sim.state
                kn = series(1e8, 1e8)
                ana = hooke_dashpot_collision(kn, reduced_mass(st.mass[0], st.mass[1]), beta, tension)
                # tension allowed: the overlap lasts pi/omega; disabled: the force lasts t_f
                key = "collisions.0.t_c" if tension else "collisions.0.t_force"
                rows.append({"tension": tension, "dt": dt, "beta": beta,
                             "e_n": m.get("collisions.0.e_n", math.nan),
                             "t": m.get(key, math.nan),
                             "t_overlap": m.get("collisions.0.t_c", math.nan),
                             "e_n_ana": ana["e_n"], "t_ana": ana["t_c"]})
    for r in rows:
        r["de"] = r["e_n"] - r["e_n_ana"]
        r["dt_rel"] = r["t"] / r["t_ana"] - 1.0

    fig, ax = plt.subplots(2, 2, figsize=(11, 8.5))
    fine_beta = np.linspace(0.0, 0.995, 400)
    st_m = thesis("case2_head_on_tension.yaml", []).sim.state.mass
    m_eff, kn = reduced_mass(st_m[0], st_m[1]), series(1e8, 1e8)
    colours = {True: "tab:blue", False: "tab:red"}
    labels = {True: "tension allowed", False: "tension disabled (notension)"}
    for tension in (True, False):
        ana = [hooke_dashpot_collision(kn, m_eff, b, tension) for b in fine_beta]
        sel = [r for r in rows if r["tension"] == tension and r["dt"] == DTS_CASE2[0]]
        b = [r["beta"] for r in sel]
        c = colours[tension]
        ax[0, 0].plot(fine_beta, [a["e_n"] for a in ana], "-", color=c, label=f"analytic, {labels[tension]}")
        ax[0, 0].plot(b, [r["e_n"] for r in sel], "o", color=c, mfc="none", label="engine, dt = 1e-6 s")
        ax[0, 1].plot(fine_beta, [a["t_c"] * 1e3 for a in ana], "-", color=c,
                      label=("t_c = pi/omega" if tension else "t_f (force ends)") + ", analytic")
        ax[0, 1].plot(b, [r["t"] * 1e3 for r in sel], "o", color=c, mfc="none",
                      label="engine " + ("t_c" if tension else "t_force"))
        if not tension:
            ax[0, 1].plot(b, [r["t_overlap"] * 1e3 for r in sel], "x", color=c, ms=5,
                          label="engine t_c (overlap, notension)")
        for dt, style in zip(DTS_CASE2, ("o-", "s--"), strict=True):
            sel = [r for r in rows if r["tension"] == tension and r["dt"] == dt]
            lab = f"{labels[tension]}, dt = {dt:g} s"
            ax[1, 0].semilogy([r["beta"] for r in sel], [abs(r["de"]) for r in sel], style,
                              color=c, mfc="none", ms=4, label=lab)
            ax[1, 1].semilogy([r["beta"] for r in sel], [abs(r["dt_rel"]) for r in sel], style,
                              color=c, mfc="none", ms=4, label=lab)
    ax[0, 0].set(xlabel="beta_n", ylabel="e_n", title="normal restitution (thesis case 2)")
    ax[0, 1].set(xlabel="beta_n", ylabel="duration (ms)", title="contact / force duration")
    ax[1, 0].axhline(TOL_EN, color="k", lw=0.8, ls=":", label=f"tolerance {TOL_EN}")
    ax[1, 0].set(xlabel="beta_n", ylabel="|e_n - e_n,analytic|", title="deviation of e_n")
    ax[1, 1].axhline(TOL_TC, color="k", lw=0.8, ls=":", label=f"tolerance {TOL_TC:.0%}")
    ax[1, 1].set(xlabel="beta_n", ylabel="|t / t_analytic - 1|", title="relative deviation of duration")
    for a in ax.flat:
        a.grid(alpha=0.3)
        a.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(OUT / "case2_damped_collision.png", dpi=120)
    plt.close(fig)
    return {"rows": rows}


# -- (b) energy balance: undamped head-on, and oblique with dashpots and friction -----------
def two_balls(dt: float, oblique: bool) -> dict:
    """Thesis case 2 balls placed just apart; oblique: impact parameter 0.5 m (30 degrees)."""
    fix = [] if oblique else ["spin"]
    x = 0.435 if oblique else 0.5005
    damping = [{"kind": "viscous", "beta_n": 0.3, "beta_s": 0.3}] if oblique else []
    return {
        "title": "oblique, damped, frictional" if oblique else "undamped head-on",
        "materials": {"ball": {"density": 1.0, "friction": 0.1 if oblique else 0.0,
                               "kn": 1e8, "ks": 1e8}},
        "particles": [
            {"x": -x, "y": 0.5 if oblique else 0.0, "radius": 0.5, "material": "ball",
             "vx": 50.0, "fix": fix},
            {"x": x, "y": 0.0, "radius": 0.5, "material": "ball", "vx": -50.0, "fix": fix},
        ],
        "contact_model": {"kind": "hooke"},
        "damping": damping,
        "integration": {"dt": dt, "duration": 4e-4},
        "diagnostics": [{"kind": "energy", "every_steps": 1}, {"kind": "collisions"}],
    }


def energy() -> dict:
    rows = []
    for oblique in (False, True):
        for dt in DTS_ENERGY:
            r = run_experiment(validate(two_balls(dt, oblique)), None, **QUIET)
            m = r.measured
            diag = next(d for d in r.sim.diagnostics if d.name == "energy")
            bal = np.array(diag.rows)[:, -1]
            _, scale = diag.balance_error()
            rows.append({"oblique": oblique, "dt": dt, "drift": m["energy.balance_error_relative"],
                         "final": (bal[-1] - bal[0]) / scale, "psi2": m.get("collisions.0.psi2", math.nan),
                         "slip": m["energy.slip"], "dashpot": m["energy.dashpot"],
                         "kinetic": m["energy.kinetic"], "e_n": m.get("collisions.0.e_n", math.nan),
                         "steps_per_contact": m.get("collisions.0.t_c", math.nan) / dt})
    fig, ax = plt.subplots(figsize=(6.5, 5))
    for oblique, c, lab in ((False, "tab:blue", "undamped head-on (Hooke)"),
                            (True, "tab:red", "oblique: beta_n = beta_s = 0.3, mu = 0.1, free spins")):
        sel = [r for r in rows if r["oblique"] == oblique]
        ax.loglog([r["dt"] for r in sel], [r["drift"] for r in sel], "o-", color=c, mfc="none", label=lab)
    ref = [r for r in rows if not r["oblique"]]
    x = np.array([ref[0]["dt"], ref[-1]["dt"]])
    ax.loglog(x, ref[-1]["drift"] * 1.5 * (x / x[1]) ** 2, "k--", lw=0.8, label="slope 2")
    ax.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
    ax.set(xlabel="dt (s)", ylabel="max |balance - balance_0| / largest term",
           title="energy-balance drift over one collision")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(OUT / "energy_balance.png", dpi=120)
    plt.close(fig)
    return {"rows": rows}


# -- (c) thesis case 4: free fall with local damping ----------------------------------------
def case4(tmp: Path) -> dict:
    rows = []
    fig, ax = plt.subplots(1, 2, figsize=(11, 4.5))
    for alpha in ALPHAS:
        path = tmp / f"case4_{alpha}.h5"
        r = thesis("case4_local_damping_free_fall.yaml", [f"damping.0.alpha={alpha}"], path)
        with h5py.File(path, "r") as f:
            ts = f["timeseries/history"]
            t, vy = ts["t"][:], ts["particle.0.vy"][:]
        g = 10.0
        expected = -(1.0 - alpha) * g * t
        dev = np.max(np.abs(vy - expected)) / (np.max(np.abs(expected)) or 1.0)
        v_end = r.measured["final.particle.0.vy"]
        v_exp = -(1.0 - alpha) * g * r.sim.n_steps * r.sim.dt
        rows.append({"alpha": alpha, "v_end": v_end, "v_exp": v_exp,
                     "rel": abs(v_end / v_exp - 1.0) if v_exp else abs(v_end), "series_dev": dev})
        line, = ax[0].plot(t * 1e3, -vy * 1e3, "o", mfc="none", ms=4, label=f"engine, alpha = {alpha}")
        ax[0].plot(t * 1e3, (1.0 - alpha) * g * t * 1e3, "-", color=line.get_color(), lw=0.8)
        ax[1].plot((1.0 - alpha) * g * t * 1e3, -vy * 1e3, "o", mfc="none", ms=3, color=line.get_color(),
                   label=f"alpha = {alpha}")
    top = 10.0 * 5000 * 1e-6 * 1e3
    ax[1].plot([0, top], [0, top], "k-", lw=0.8, label="v = (1 - alpha) g t")
    ax[0].set(xlabel="t (ms)", ylabel="-v_y (mm/s)",
              title="free fall with local damping (lines: (1-alpha) g t)")
    ax[1].set(xlabel="(1 - alpha) g t (mm/s)", ylabel="-v_y engine (mm/s)", title="engine vs expectation")
    for a in ax:
        a.grid(alpha=0.3)
        a.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(OUT / "case4_local_damping.png", dpi=120)
    plt.close(fig)
    return {"rows": rows}


# -- (d) thesis case 1: friction work of a dragged ball ------------------------------------
def case1() -> dict:
    rows = []
    for mu_p, mu_w in FRICTIONS:
        r = thesis("case1_friction_energy.yaml",
                   [f"materials.ball.friction={mu_p}", f"materials.wall.friction={mu_w}"])
        sim = r.sim
        slip = 1.0 * sim.n_steps * sim.dt  # vx = 1 m/s held by the constraint
        expected = min(mu_p, mu_w) * sim.state.mass[0] * 10.0 * slip
        got = r.measured["energy.slip"]
        rows.append({"mu_p": mu_p, "mu_w": mu_w, "expected": expected, "got": got,
                     "rel": abs(got / expected - 1.0) if expected else abs(got),
                     "drift": r.measured["energy.balance_error_relative"]})
    fig, ax = plt.subplots(figsize=(5.5, 5))
    e = [r["expected"] for r in rows]
    ax.plot([0, max(e) * 1.05], [0, max(e) * 1.05], "k-", lw=0.8, label="E_f = min(mu_p, mu_w) m g slip")
    ax.plot(e, [r["got"] for r in rows], "o", mfc="none", ms=8, label="engine (energy.slip)")
    labels: dict[float, list[str]] = {}
    for r in rows:  # pairs with the same min(mu_p, mu_w) share one point
        labels.setdefault(round(r["expected"], 9), []).append(f"({r['mu_p']}, {r['mu_w']})")
    for r in rows:
        text = ", ".join(labels.pop(round(r["expected"], 9), []))
        if text:
            ax.annotate(text, (r["expected"], r["got"]), fontsize=7, xytext=(4, -10),
                        textcoords="offset points")
    ax.set(xlabel="min(mu_p, mu_w) m g slip (J)", ylabel="friction work (J)",
           title="thesis case 1: dragged ball, labels (mu_p, mu_w)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(OUT / "case1_friction_energy.png", dpi=120)
    plt.close(fig)
    return {"rows": rows}


# -- table ----------------------------------------------------------------------------------
def _num(x: float) -> str:
    if not math.isfinite(x):
        return "no separation"
    return f"{x:.5f}" if abs(x) >= 1e-3 or x == 0 else f"{x:.2e}"


def _dev(x: float) -> str:
    return f"{x:+.1e}" if math.isfinite(x) else "-"


def table(c2: dict, en: dict, c4: dict, c1: dict) -> str:
    out = ["### (a) Thesis case 2: head-on collision with a normal dashpot", "",
           "e_n and duration against `hooke_dashpot_collision` (duration: overlap t_c with tension, "
           "force duration t_force without).", "",
           "| tension | beta_n | e_n analytic | e_n (dt 1e-6) | dev | e_n (dt 2.5e-7) | dev | "
           "t analytic (s) | rel. dev (dt 1e-6) | rel. dev (dt 2.5e-7) |",
           "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    rows = c2["rows"]
    for tension in (True, False):
        for beta in BETAS:
            a, b = (next(r for r in rows if r["tension"] == tension and r["beta"] == beta and r["dt"] == dt)
                    for dt in DTS_CASE2)
            out.append(f"| {'allowed' if tension else 'disabled'} | {beta:.2f} | {_num(a['e_n_ana'])} | "
                       f"{_num(a['e_n'])} | {_dev(a['de'])} | {_num(b['e_n'])} | {_dev(b['de'])} | "
                       f"{a['t_ana']:.5e} | {_dev(a['dt_rel'])} | {_dev(b['dt_rel'])} |")
    ok = [r for r in rows if r["dt"] == DTS_CASE2[0] and r["beta"] <= 0.8]
    worst_e = max(abs(r["de"]) for r in ok)
    worst_t = max(abs(r["dt_rel"]) for r in ok)
    out += ["", f"Worst case at dt = 1e-6 s for beta_n <= 0.8: |dev e_n| = {worst_e:.2e} "
            f"(tolerance {TOL_EN}: {'PASS' if worst_e <= TOL_EN else 'FAIL'}), |rel. dev t| = "
            f"{worst_t:.2e} (tolerance {TOL_TC}: {'PASS' if worst_t <= TOL_TC else 'FAIL'}).", ""]
    ratios_e, ratios_t = [], []
    for tension in (True, False):
        for beta in BETAS:
            a, b = (next(r for r in rows if r["tension"] == tension and r["beta"] == beta and r["dt"] == dt)
                    for dt in DTS_CASE2)
            if abs(b["de"]) > 0 and math.isfinite(a["de"]) and abs(a["de"]) > 1e-7:
                ratios_e.append(abs(a["de"]) / abs(b["de"]))
            if abs(b["dt_rel"]) > 0 and abs(a["dt_rel"]) > 1e-7:
                ratios_t.append(abs(a["dt_rel"]) / abs(b["dt_rel"]))
    out += [f"Error ratio dev(1e-6) / dev(2.5e-7) (dt ratio 4): e_n median {np.median(ratios_e):.2f} "
            f"(range {min(ratios_e):.2f}-{max(ratios_e):.2f}), duration median "
            f"{np.median(ratios_t):.2f} (range {min(ratios_t):.2f}-{max(ratios_t):.2f}).", ""]

    out += ["### (b) Energy balance over one collision", "",
            "Drift = max over all steps of |balance - balance_0| / largest energy term; final = "
            "(balance_end - balance_0) / largest term, after the contact has ended.", "",
            "| dt (s) | steps per contact | undamped: drift | undamped: final | oblique: drift | "
            "oblique: final | oblique: slip (J) | oblique: dashpot (J) | oblique: psi2 |",
            "|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for dt in DTS_ENERGY:
        a = next(r for r in en["rows"] if not r["oblique"] and r["dt"] == dt)
        b = next(r for r in en["rows"] if r["oblique"] and r["dt"] == dt)
        out.append(f"| {dt:.3g} | {a['steps_per_contact']:.0f} | {a['drift']:.2e} | {a['final']:+.1e} | "
                   f"{b['drift']:.2e} | {b['final']:+.1e} | {b['slip']:.4g} | {b['dashpot']:.4g} | "
                   f"{b['psi2']:.4f} |")
    und = [r for r in en["rows"] if not r["oblique"]]
    obl = [r for r in en["rows"] if r["oblique"]]

    def slope(sel):
        return np.polyfit(np.log([r["dt"] for r in sel]), np.log([r["drift"] for r in sel]), 1)[0]

    a1 = next(r for r in und if r["dt"] == 1e-6)["drift"]
    b1 = next(r for r in obl if r["dt"] == 1e-6)["drift"]
    out += ["", f"Fitted log-log slope: undamped {slope(und):.2f}, oblique {slope(obl):.2f}. At dt = 1e-6 s: "
            f"undamped {a1:.2e} (tolerance {TOL_DRIFT_UNDAMPED:g}: "
            f"{'PASS' if a1 <= TOL_DRIFT_UNDAMPED else 'FAIL'}), oblique {b1:.2e} (tolerance "
            f"{TOL_DRIFT_OBLIQUE:g}: {'PASS' if b1 <= TOL_DRIFT_OBLIQUE else 'FAIL'}).", ""]

    out += ["### (c) Thesis case 4: free fall with local damping", "",
            "| alpha | v_y after 5000 steps (m/s) | -(1 - alpha) g t (m/s) | rel. dev | "
            "max dev over the time series |", "|---:|---:|---:|---:|---:|"]
    for r in c4["rows"]:
        out.append(f"| {r['alpha']} | {r['v_end']:.8g} | {r['v_exp']:.8g} | {r['rel']:.1e} | "
                   f"{r['series_dev']:.1e} |")
    w = max(r["rel"] for r in c4["rows"])
    out += ["", f"Worst relative deviation {w:.1e} (tolerance {TOL_FALL}: "
            f"{'PASS' if w <= TOL_FALL else 'FAIL'}).", ""]

    out += ["### (d) Thesis case 1: friction work of a dragged ball", "",
            "| mu_p | mu_w | min(mu_p, mu_w) m g slip (J) | energy.slip (J) | rel. dev | balance drift |",
            "|---:|---:|---:|---:|---:|---:|"]
    for r in c1["rows"]:
        out.append(f"| {r['mu_p']} | {r['mu_w']} | {r['expected']:.6g} | {r['got']:.6g} | "
                   f"{r['rel']:.1e} | {r['drift']:.1e} |")
    w = max(r["rel"] for r in c1["rows"] if r["expected"] > 0)
    z = [r for r in c1["rows"] if r["expected"] == 0]
    out += ["", f"Worst relative deviation {w:.1e} (tolerance {TOL_FRICTION}: "
            f"{'PASS' if w <= TOL_FRICTION else 'FAIL'})"
            + (f"; with a frictionless surface the slip work is {z[0]['got']:.1e} J." if z else ".")]
    return "\n".join(out) + "\n"


def main() -> None:
    OUT.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory() as tmp:
        parts = []
        for label, fn in (("case 2", case2), ("energy", energy), ("case 4", lambda: case4(Path(tmp))),
                          ("case 1", case1)):
            t1 = time.perf_counter()
            parts.append(fn())
            print(f"{label}: {time.perf_counter() - t1:.1f} s")
    text = table(*parts)
    header = ("<!-- generated by docs/scripts/make_validation_figures.py; do not edit by hand -->\n\n")
    (OUT / "results.md").write_text(header + text)
    if PAGE.exists():
        page = PAGE.read_text()
        block = f"<!-- validation-results:start -->\n{text}<!-- validation-results:end -->"
        new = re.sub(r"<!-- validation-results:start -->.*?<!-- validation-results:end -->",
                     lambda _m: block, page, flags=re.S)
        PAGE.write_text(new)
    print(text)
    print(f"done in {time.perf_counter() - t0:.1f} s; figures in {OUT.relative_to(ROOT)}")


if __name__ == "__main__":
    main()
