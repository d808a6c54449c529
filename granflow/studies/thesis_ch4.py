"""Thesis chapter 4 regenerated from the engine: ``granflow verify thesis-ch4``.

Every number comes from granflow runs of the thesis example cases (configs/thesis/case1 ...
case5), swept over the parameters of thesis Figures 38-53 and Tables A11-A28, with the
analytic lines of granflow.analysis.analytic drawn in:

- Fig. 38: friction work of a dragged ball vs particle and wall friction (case 1);
- Figs. 40/42: contact time and e_n vs normal damping ratio beta_n up to 0.999, tension allowed
  and disabled, at several dt, with the deviation from the oscillator solution (case 2);
- Figs. 45/46/48/49/53: Psi_2 vs Psi_1 for the variants of Tables A14-A28 (friction 0, 0.5,
  1.0 with shear spring; 1.0 without; normal / shear / both dashpots 0.4 with and without
  shear spring; local damping 0.1, 0.2, 0.4, 0.8; dt = 1e-7), y_1 = 0, 0.1, ..., 0.9, 0.95,
  0.97, 0.99 (case 3), with the sliding and sticking asymptotes;
- Fig. 50: free fall under local damping (case 4);
- Figs. 51/52: contact time and e_n vs local damping alpha, against granflow's closed forms
  (docs/validation/local-damping.md), at several dt (case 5).

Projections: the collision recorder gives e_n and Psi on the first-touch and the separation
normal. For grazing collisions both are biased (the normal turns by ~v_t t_c / d during
contact), so this module also projects on the *mean* normal (the bisector of the two), computed
from the free-flight states before and after the collision (spins are fixed, so the bodies fly
straight): on it a frictionless collision gives Psi_2 = Psi_1 and e_n = 1 to round-off, and the
theory lines are compared on it. Times in s, velocities in m/s.
"""
from __future__ import annotations

import copy
import csv
import math
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from granflow.analysis.analytic import (
    hooke_dashpot_collision,
    local_damping_collision,
    psi_sliding,
    reduced_mass,
    sphere_mass,
    sticking_ratio,
)
from granflow.config import validate
from granflow.config.loader import read_yaml
from granflow.experiment import build_simulation

CONFIGS = Path(__file__).resolve().parents[2] / "configs" / "thesis"
Y1 = (0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 0.95, 0.97, 0.99)
BETAS = (0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 0.95, 0.99, 0.999)
ALPHAS = (0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9)
K_CONTACT = 5e7  # particle kn = ks = 1e8 in series
M_BALL = sphere_mass(0.5, 1.0)
M_EFF = reduced_mass(M_BALL, M_BALL)


@dataclass(frozen=True)
class PsiSeries:
    """One variant of thesis Tables A14-A28."""

    table: str
    label: str
    friction: float = 1.0
    spring: bool = True
    beta_n: float = 0.0
    beta_s: float = 0.0
    alpha: float = 0.0
    dt: float = 1e-6
    figures: tuple[str, ...] = ()

    def theory(self) -> dict[str, float]:
        """Sliding line Psi_2 = Psi_1 - (1 + e_n) mu and sticking slope -e_t0 (non-rotating)."""
        if not self.spring or self.friction == 0.0:
            return {"e_n": 1.0, "slope": 1.0, "intercept": 0.0, "e_t0": math.nan}
        col = hooke_dashpot_collision(K_CONTACT, M_EFF, self.beta_n, tension=True)
        if self.alpha:
            col = local_damping_collision(K_CONTACT, M_EFF, self.alpha)
        e_t0 = sticking_ratio(K_CONTACT, K_CONTACT, M_EFF, col["t_c"], self.beta_s)
        return {"e_n": col["e_n"], "slope": 1.0, "intercept": -(1.0 + col["e_n"]) * self.friction,
                "e_t0": e_t0}


PSI_SERIES = (
    PsiSeries("A14", "mu 0, shear spring", friction=0.0, figures=("45",)),
    PsiSeries("A15", "mu 0.5, shear spring", friction=0.5, figures=("45",)),
    PsiSeries("A16", "mu 1.0, shear spring", friction=1.0, figures=("45", "46", "48", "49", "53")),
    PsiSeries("A17", "mu 1.0, no shear spring", friction=1.0, spring=False, figures=("48",)),
    PsiSeries("A18", "mu 1.0, spring, normal dashpot 0.4", beta_n=0.4, figures=("46",)),
    PsiSeries("A19", "mu 1.0, spring, shear dashpot 0.4", beta_s=0.4, figures=("49",)),
    PsiSeries("A20", "mu 1.0, spring, normal + shear dashpots 0.4", beta_n=0.4, beta_s=0.4,
              figures=("46", "49")),
    PsiSeries("A21", "mu 1.0, no spring, normal dashpot 0.4", spring=False, beta_n=0.4,
              figures=("48",)),
    PsiSeries("A22", "mu 1.0, no spring, shear dashpot 0.4", spring=False, beta_s=0.4,
              figures=("48",)),
    PsiSeries("A23", "mu 1.0, no spring, normal + shear dashpots 0.4", spring=False, beta_n=0.4,
              beta_s=0.4, figures=("48",)),
    PsiSeries("A24", "mu 1.0, spring, local damping 0.1", alpha=0.1, figures=("53",)),
    PsiSeries("A25", "mu 1.0, spring, local damping 0.2", alpha=0.2, figures=("53",)),
    PsiSeries("A26", "mu 1.0, spring, local damping 0.4", alpha=0.4, figures=("53",)),
    PsiSeries("A27", "mu 1.0, spring, local damping 0.8", alpha=0.8, figures=("53",)),
    PsiSeries("A28", "mu 1.0, spring, dt 1e-7", dt=1e-7, figures=("45",)),
)


# -- running one collision --------------------------------------------------------------------
def _case(name: str) -> dict:
    return read_yaml(CONFIGS / name)


def two_ball_raw(y1: float = 0.0, friction: float = 0.0, spring: bool = True, beta_n: float = 0.0,
                 beta_s: float = 0.0, notension: bool = False, alpha: float = 0.0,
                 dt: float = 1e-6, duration: float | None = None) -> dict:
    """Thesis cases 2/3/5 geometry from configs/thesis/case3_psi_collision.yaml."""
    raw = copy.deepcopy(_case("case3_psi_collision.yaml"))
    raw["materials"]["ball"].update(friction=friction, ks=1e8 if spring else 0.0)
    x0 = 0.5 * math.sqrt(1.0 - y1 * y1) + 5e-4
    raw["particles"][0].update(x=-x0, y=y1)
    raw["particles"][1].update(x=x0, y=0.0)
    damping = []
    if beta_n or beta_s or notension:
        damping.append({"kind": "viscous", "beta_n": beta_n, "beta_s": beta_s,
                        "notension": notension})
    if alpha:
        damping.append({"kind": "local", "alpha": alpha})
    raw["damping"] = damping
    if duration is None:
        duration = 1.2e-3
        if beta_n > 0.9 and not notension:  # t_c = pi/omega grows as 1/sqrt(1 - beta^2)
            duration = 2.5e-5 + 1.5 * math.pi / math.sqrt(K_CONTACT / M_EFF * (1 - beta_n**2))
    raw["integration"] = {"dt": dt, "duration": duration}
    raw["diagnostics"] = [{"kind": "collisions"}]
    return raw


def _touch_normal(p1, v1, p2, v2, rsum: float, after: bool) -> np.ndarray:
    """Unit normal (2 -> 1) when the straight-line flights were exactly touching."""
    d = p1 - p2
    u = v1 - v2
    a = float(u @ u)
    b = 2.0 * float(d @ u)
    c = float(d @ d) - rsum * rsum
    disc = math.sqrt(max(b * b - 4 * a * c, 0.0))
    t = (-b + disc) / (2 * a) if after else (-b - disc) / (2 * a)
    dd = d + u * t
    return dd / np.linalg.norm(dd)


def collide(raw: dict) -> dict[str, float]:
    """Run one two-ball collision; e_n and Psi on the first-touch, separation and mean normal,
    and t_c / t_force from the collision recorder."""
    sim = build_simulation(validate(raw))
    st = sim.state
    p0, v0 = st.pos.copy(), st.vel.copy()
    sim.run()
    rec = sim.diagnostics[0]
    tab = rec.table()
    out: dict[str, float] = {"n_collisions": float(len(tab["e_n"]))}
    rsum = float(st.rad[0] + st.rad[1])
    for k in ("t_c", "t_force", "e_n_first", "psi1_first", "psi2_first", "e_n_sep", "psi1_sep",
              "psi2_sep"):
        out[k] = float(tab[k][0]) if len(tab[k]) else math.nan
    if len(tab["e_n"]) == 1 and float(np.dot(st.vel[0] - st.vel[1], st.pos[0] - st.pos[1])) > 0:
        nf = _touch_normal(p0[0], v0[0], p0[1], v0[1], rsum, after=False)
        ns = _touch_normal(st.pos[0], st.vel[0], st.pos[1], st.vel[1], rsum, after=True)
        nm = nf + ns
        nm /= np.linalg.norm(nm)
        tm = np.array([-nm[1], nm[0]])
        u0 = v0[0] - v0[1]
        u1 = st.vel[0] - st.vel[1]
        vn0, vt0 = float(u0 @ nm), float(u0 @ tm)
        vn1, vt1 = float(u1 @ nm), float(u1 @ tm)
        sgn = math.copysign(1.0, vt0) if vt0 != 0 else 1.0
        out.update(e_n=-vn1 / vn0, psi1=abs(vt0) / abs(vn0), psi2=vt1 * sgn / abs(vn0),
                   turn=math.degrees(math.acos(max(-1.0, min(1.0, float(nf @ ns))))))
    else:
        out.update(e_n=0.0 if len(tab["e_n"]) == 0 else out["e_n_first"], psi1=math.nan,
                   psi2=math.nan, turn=math.nan)
    if len(tab["e_n"]) == 0:
        # still touching at the end (beta_n -> 1 with tension: the overlap returns to zero at a
        # vanishing speed): e_n from the final velocities on the first-touch normal
        nf = _touch_normal(p0[0], v0[0], p0[1], v0[1], rsum, after=False)
        out["e_n_first"] = -float((st.vel[0] - st.vel[1]) @ nf) / float((v0[0] - v0[1]) @ nf)
    return out


# -- studies ----------------------------------------------------------------------------------
def restitution_study(betas=BETAS, dts=(1e-6, 2.5e-7)) -> list[dict]:
    """Figs. 40/42: e_n, t_c vs beta_n, both tension modes, each dt, with the analytics."""
    rows = []
    for tension in (True, False):
        for dt in dts:
            for beta in betas:
                r = collide(two_ball_raw(beta_n=beta, notension=not tension, dt=dt))
                ana = hooke_dashpot_collision(K_CONTACT, M_EFF, beta, tension)
                t_meas = r["t_c"] if tension else r["t_force"]
                rows.append({"tension": int(tension), "dt": dt, "beta_n": beta,
                             "e_n": r["e_n_first"], "e_n_theory": ana["e_n"],
                             "t_c": t_meas, "t_c_theory": ana["t_c"],
                             "de_n": r["e_n_first"] - ana["e_n"],
                             "dt_c_rel": t_meas / ana["t_c"] - 1.0})
    return rows


def local_damping_study(alphas=ALPHAS, dts=(1e-6, 2.5e-7, 1e-7)) -> list[dict]:
    """Figs. 51/52: e_n, t_c vs alpha against the closed forms, each dt."""
    rows = []
    for dt in dts:
        for alpha in alphas:
            r = collide(two_ball_raw(alpha=alpha, dt=dt))
            ana = local_damping_collision(K_CONTACT, M_EFF, alpha)
            rows.append({"dt": dt, "alpha": alpha, "e_n": r["e_n_first"],
                         "e_n_theory": ana["e_n"], "t_c": r["t_c"], "t_c_theory": ana["t_c"],
                         "de_n": r["e_n_first"] - ana["e_n"],
                         "dt_c_rel": r["t_c"] / ana["t_c"] - 1.0,
                         "t_c_thesis_eq476": math.pi * math.sqrt(M_EFF / (K_CONTACT * (1 - alpha)))})
    return rows


def psi_study(series=PSI_SERIES, y1s=Y1) -> list[dict]:
    rows = []
    for s in series:
        for y1 in y1s:
            r = collide(two_ball_raw(y1=y1, friction=s.friction, spring=s.spring, beta_n=s.beta_n,
                                     beta_s=s.beta_s, alpha=s.alpha, dt=s.dt))
            rows.append({"table": s.table, "y1": y1, **{k: r[k] for k in (
                "psi1", "psi2", "e_n", "psi1_first", "psi2_first", "e_n_first", "psi1_sep",
                "psi2_sep", "e_n_sep", "turn", "t_c")}})
    return rows


def sliding_fit(rows: list[dict], s: PsiSeries) -> dict[str, float]:
    """Line fit of the sliding points (Psi_1 > 2x the sticking/sliding crossover) against the
    theory: slope 1 and intercept -(1 + e_n) mu. Without spring or friction: Psi_2 = Psi_1."""
    th = s.theory()
    pts = [(r["psi1"], r["psi2"]) for r in rows if r["table"] == s.table and r["psi1"] > 0]
    if math.isnan(th["e_t0"]):
        x0 = 0.0
    else:
        x0 = 2.0 * (1.0 + th["e_n"]) * s.friction / (1.0 + th["e_t0"])
    sel = [(x, y) for x, y in pts if x > x0]
    out = {"table": s.table, "n_fit": len(sel), "slope_theory": th["slope"],
           "intercept_theory": th["intercept"], "e_t0": th["e_t0"], "psi1_min_fit": x0}
    if len(sel) < 2 or s.alpha:
        out.update(slope=math.nan, intercept=math.nan, slope_dev=math.nan, intercept_dev=math.nan)
        if s.alpha and len(sel) >= 2:
            x, y = np.array(sel).T
            out["slope"], out["intercept"] = (float(v) for v in np.polyfit(x, y, 1))
        return out
    x, y = np.array(sel).T
    slope, intercept = (float(v) for v in np.polyfit(x, y, 1))
    scale = abs(th["intercept"]) or 1.0
    out.update(slope=slope, intercept=intercept, slope_dev=slope / th["slope"] - 1.0,
               intercept_dev=(intercept - th["intercept"]) / scale)
    return out


def friction_energy_study(mus=(0.0, 0.25, 0.5, 0.75, 1.0), steps: int = 10000) -> list[dict]:
    """Fig. 38: friction work of the dragged ball (case 1) over particle x wall friction."""
    from granflow.config.loader import apply_overrides

    rows = []
    base = _case("case1_friction_energy.yaml")
    for mp in mus:
        for mw in mus:
            raw = apply_overrides(base, [f"materials.ball.friction={mp}",
                                         f"materials.wall.friction={mw}",
                                         f"integration.steps={steps}"])
            raw.pop("checks", None)
            sim = build_simulation(validate(raw))
            sim.run()
            slip = 1.0 * steps * sim.dt
            rows.append({"mu_p": mp, "mu_w": mw, "E_f": sim.energies()["slip"],
                         "E_f_theory": min(mp, mw) * sim.state.mass[0] * 10.0 * slip})
    return rows


def free_fall_study(alphas=(0.0, 0.2, 0.4, 0.6, 0.8, 1.0 - 1e-9)) -> list[dict]:
    """Fig. 50: velocity of a freely falling ball under local damping (case 4)."""
    rows = []
    base = _case("case4_local_damping_free_fall.yaml")
    for a in alphas:
        raw = copy.deepcopy(base)
        raw["damping"][0]["alpha"] = min(a, 0.999999)
        raw.pop("checks", None)
        raw["diagnostics"] = []
        sim = build_simulation(validate(raw))
        for k in range(0, 5001, 250):
            if k:
                sim.advance(250)
            rows.append({"alpha": a, "t": sim.time, "vy": float(sim.state.vel[0, 1]),
                         "vy_theory": -(1 - a) * 10.0 * sim.time})
    return rows


# -- output -----------------------------------------------------------------------------------
@dataclass
class Ch4Result:
    restitution: list[dict] = field(default_factory=list)
    local: list[dict] = field(default_factory=list)
    psi: list[dict] = field(default_factory=list)
    fits: list[dict] = field(default_factory=list)
    friction: list[dict] = field(default_factory=list)
    free_fall: list[dict] = field(default_factory=list)
    seconds: float = 0.0
    figures: list[str] = field(default_factory=list)


def run(out: str | Path | None = None, quick: bool = False, echo=print) -> Ch4Result:
    """Run every study (``quick``: coarse subsets, for tests) and write figures and tables."""
    t0 = time.perf_counter()
    res = Ch4Result()
    if quick:
        betas, dts = (0.0, 0.4, 0.8, 0.999), (1e-6, 5e-7)
        alphas, ldts = (0.0, 0.4, 0.8), (1e-6, 5e-7)
        series = [s for s in PSI_SERIES if s.table in ("A14", "A16", "A17", "A18", "A26")]
        y1s = (0.0, 0.3, 0.6, 0.9, 0.95, 0.99)
        mus, steps = (0.0, 0.5, 1.0), 2000
    else:
        betas, dts = BETAS, (1e-6, 2.5e-7)
        alphas, ldts = ALPHAS, (1e-6, 2.5e-7, 1e-7)
        series, y1s = PSI_SERIES, Y1
        mus, steps = (0.0, 0.25, 0.5, 0.75, 1.0), 10000
    echo("thesis ch4: e_n and t_c vs beta_n (Figs. 40, 42)")
    res.restitution = restitution_study(betas, dts)
    echo("thesis ch4: local damping collisions (Figs. 51, 52)")
    res.local = local_damping_study(alphas, ldts)
    echo(f"thesis ch4: Psi_1-Psi_2 study, {len(series)} variants x {len(y1s)} offsets")
    res.psi = psi_study(series, y1s)
    res.fits = [sliding_fit(res.psi, s) for s in series]
    echo("thesis ch4: friction work (Fig. 38) and free fall (Fig. 50)")
    res.friction = friction_energy_study(mus, steps)
    res.free_fall = free_fall_study()
    res.seconds = time.perf_counter() - t0
    if out is not None:
        out = Path(out)
        out.mkdir(parents=True, exist_ok=True)
        res.figures = _figures(res, series, out)
        _tables(res, out)
        echo(f"thesis ch4: wrote {len(res.figures)} figures and results.csv/results.md to {out}")
    return res


def _write_csv(path: Path, rows: list[dict]) -> None:
    if not rows:
        return
    with path.open("w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        for r in rows:
            w.writerow({k: (f"{v:.8g}" if isinstance(v, float) else v) for k, v in r.items()})


def _tables(res: Ch4Result, out: Path) -> None:
    _write_csv(out / "restitution.csv", res.restitution)
    _write_csv(out / "local_damping.csv", res.local)
    _write_csv(out / "psi.csv", res.psi)
    _write_csv(out / "psi_fits.csv", res.fits)
    _write_csv(out / "friction_energy.csv", res.friction)
    lines = ["# Thesis chapter 4 regenerated (`granflow verify thesis-ch4`)", "",
             f"Run time {res.seconds:.0f} s. All values from granflow runs; theory from "
             "granflow.analysis.analytic. CSV files beside this one hold every row.", "",
             "## e_n and t_c vs beta_n (Figs. 40, 42)", "",
             "| tension | dt (s) | beta_n | e_n | e_n theory | diff | t_c (s) | t_c theory "
             "| rel. diff |",
             "|---|---|---|---|---|---|---|---|---|"]
    for r in res.restitution:
        lines.append(f"| {'yes' if r['tension'] else 'no'} | {r['dt']:.3g} | {r['beta_n']:g} | "
                     f"{r['e_n']:.5f} | {r['e_n_theory']:.5f} | {r['de_n']:+.2e} | "
                     f"{r['t_c']:.5e} | {r['t_c_theory']:.5e} | {r['dt_c_rel']:+.2e} |")
    lines += ["", "## Local damping collision vs closed form (Figs. 51, 52)", "",
              "| dt (s) | alpha | e_n | e_n closed form | diff | t_c (s) | t_c closed form "
              "| rel. diff | thesis Eq. 4.76 |",
              "|---|---|---|---|---|---|---|---|---|"]
    for r in res.local:
        lines.append(f"| {r['dt']:.3g} | {r['alpha']:g} | {r['e_n']:.5f} | {r['e_n_theory']:.5f} | "
                     f"{r['de_n']:+.2e} | {r['t_c']:.5e} | {r['t_c_theory']:.5e} | "
                     f"{r['dt_c_rel']:+.2e} | {r['t_c_thesis_eq476']:.4e} |")
    lines += ["", "## Psi_2 vs Psi_1: sliding-branch fits (mean normal)", "",
              "| table | variant | points | slope | theory | dev | intercept | theory "
              "| dev (of intercept) | e_t0 |",
              "|---|---|---|---|---|---|---|---|---|---|"]
    labels = {s.table: s.label for s in PSI_SERIES}
    for f in res.fits:
        lines.append(f"| {f['table']} | {labels[f['table']]} | {f['n_fit']} | {f['slope']:.4f} | "
                     f"{f['slope_theory']:.4f} | {f['slope_dev']:+.2e} | {f['intercept']:.4f} | "
                     f"{f['intercept_theory']:.4f} | {f['intercept_dev']:+.2e} | {f['e_t0']:.4f} |")
    lines += ["", "## Psi_1, Psi_2 per collision (mean / first-touch / separation normal)", "",
              "| table | y_1 | Psi_1 | Psi_2 | e_n | Psi_2 first | e_n first | Psi_2 sep | e_n sep "
              "| normal turn (deg) |",
              "|---|---|---|---|---|---|---|---|---|---|"]
    for r in res.psi:
        lines.append(f"| {r['table']} | {r['y1']:g} | {r['psi1']:.4f} | {r['psi2']:.4f} | "
                     f"{r['e_n']:.4f} | {r['psi2_first']:.4f} | {r['e_n_first']:.4f} | "
                     f"{r['psi2_sep']:.4f} | {r['e_n_sep']:.4f} | {r['turn']:.3f} |")
    lines += ["", "## Friction work of the dragged ball (Fig. 38)", "",
              "| mu_p | mu_w | E_f (J) | min(mu_p, mu_w) m g s (J) |", "|---|---|---|---|"]
    for r in res.friction:
        lines.append(f"| {r['mu_p']:g} | {r['mu_w']:g} | {r['E_f']:.5f} | {r['E_f_theory']:.5f} |")
    (out / "results.md").write_text("\n".join(lines) + "\n")


def _figures(res: Ch4Result, series, out: Path) -> list[str]:  # noqa: C901 - one figure each
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    written = []

    def save(fig, name):
        fig.tight_layout()
        fig.savefig(out / name, dpi=110)
        plt.close(fig)
        written.append(name)

    # Fig. 38
    fig, ax = plt.subplots(figsize=(6, 4))
    mus = sorted({r["mu_w"] for r in res.friction})
    for mw in mus:
        rr = [r for r in res.friction if r["mu_w"] == mw]
        ax.plot([r["mu_p"] for r in rr], [r["E_f"] for r in rr], "o", label=f"mu_wall {mw:g}")
        ax.plot([r["mu_p"] for r in rr], [r["E_f_theory"] for r in rr], "-", color="0.5", lw=0.8)
    ax.set_xlabel("particle friction mu_p")
    ax.set_ylabel("friction work E_f [J]")
    ax.set_title("Fig. 38: friction work, lines min(mu_p, mu_w) m g s")
    ax.legend(fontsize=7)
    save(fig, "fig38_friction_energy.png")

    # Figs. 40 / 42 with deviation panels
    for key, theory, name, ylabel in (
            ("t_c", "t_c_theory", "fig40_contact_time_vs_beta.png", "contact time [s]"),
            ("e_n", "e_n_theory", "fig42_restitution_vs_beta.png", "e_n")):
        fig, (a, b) = plt.subplots(2, 1, figsize=(6.5, 6.5), sharex=True,
                                   gridspec_kw={"height_ratios": [2, 1]})
        for tension, color in ((1, "C0"), (0, "C1")):
            rr = [r for r in res.restitution if r["tension"] == tension]
            dts = sorted({r["dt"] for r in rr}, reverse=True)
            fine = np.linspace(0, 0.999, 400)
            th = [hooke_dashpot_collision(K_CONTACT, M_EFF, x, bool(tension))[key] for x in fine]
            a.plot(fine, th, "-", color=color, lw=1, label=f"theory, tension {'on' if tension else 'off'}")
            r0 = [r for r in rr if r["dt"] == dts[0]]
            a.plot([r["beta_n"] for r in r0], [r[key] for r in r0], "o", color=color, ms=4,
                   label=f"granflow dt {dts[0]:g} s")
            for dt, mk in zip(dts, ("o", "s", "^", "v"), strict=False):
                r1 = [r for r in rr if r["dt"] == dt]
                dev = [(r[key] - r[theory]) / (r[theory] if key == "t_c" else 1.0) for r in r1]
                b.plot([r["beta_n"] for r in r1], dev, mk + "-", color=color, ms=3, lw=0.7,
                       label=f"tension {'on' if tension else 'off'}, dt {dt:g}")
        if key == "t_c":
            a.axhline(math.sqrt(M_BALL / 1e8), ls=":", color="0.4", label="t_crit (PFC)")
            a.set_yscale("log")
        a.set_ylabel(ylabel)
        a.legend(fontsize=7)
        a.set_title(("Fig. 40" if key == "t_c" else "Fig. 42") + ": head-on collision, normal dashpot")
        b.axhline(0, color="k", lw=0.5)
        b.set_xlabel("normal critical damping ratio beta_n")
        b.set_ylabel("relative deviation" if key == "t_c" else "e_n - theory")
        b.set_yscale("symlog", linthresh=1e-5)
        b.legend(fontsize=6, ncol=2)
        save(fig, name)

    # Psi figures
    present = {r["table"] for r in res.psi}
    figs = {"45": "Fig. 45: friction", "46": "Fig. 46: normal viscous damping",
            "48": "Fig. 48: tangential spring", "49": "Fig. 49: shear viscous damping",
            "53": "Fig. 53: local damping"}
    for fig_id, title in figs.items():
        members = [s for s in series if fig_id in s.figures and s.table in present]
        if not members:
            continue
        fig, ax = plt.subplots(figsize=(6.5, 5))
        xs = np.linspace(0, 8.0, 300)
        for k, s in enumerate(members):
            rr = [r for r in res.psi if r["table"] == s.table and r["psi1"] == r["psi1"]]
            color = f"C{k}"
            ax.plot([r["psi1"] for r in rr], [r["psi2"] for r in rr], "osD^v<>p"[k % 8],
                    color=color, ms=5 if k else 4, mfc="none" if k else color,
                    label=f"{s.table} {s.label}")
            th = s.theory()
            if s.alpha:
                continue
            if math.isnan(th["e_t0"]):
                ax.plot(xs, xs, "-", color=color, lw=0.7)
            else:
                ax.plot(xs, [max(psi_sliding(x, th["e_n"], s.friction), -th["e_t0"] * x)
                             if th["e_t0"] > 0 else psi_sliding(x, th["e_n"], s.friction)
                             for x in xs], "-", color=color, lw=0.7)
        ax.axhline(0, color="k", lw=0.4)
        ax.set_xlabel("Psi_1 = v_t / v_n (before)")
        ax.set_ylabel("Psi_2 = v_t' / v_n")
        ax.set_title(title + " (lines: sliding and sticking asymptotes)")
        ax.legend(fontsize=6)
        save(fig, f"fig{fig_id}_psi.png")

    # projections: why e_n > 1 in the thesis' grazing collisions
    rr = [r for r in res.psi if r["table"] == "A14" and r["psi1"] > 0]
    if rr:
        fig, ax = plt.subplots(figsize=(6, 4))
        for key, lab in (("e_n", "mean normal"), ("e_n_first", "first-touch normal"),
                         ("e_n_sep", "separation normal (thesis)")):
            ax.plot([r["psi1"] for r in rr], [r[key] for r in rr], "o-", ms=4, lw=0.7, label=lab)
        ax.set_xlabel("Psi_1")
        ax.set_ylabel("e_n (frictionless, undamped)")
        ax.set_title("normal projection in grazing collisions")
        ax.legend(fontsize=7)
        save(fig, "psi_projection_e_n.png")

    # Fig. 50
    fig, ax = plt.subplots(figsize=(6, 4))
    for k, a in enumerate(sorted({r["alpha"] for r in res.free_fall})):
        rr = [r for r in res.free_fall if r["alpha"] == a]
        ax.plot([r["t"] for r in rr], [r["vy"] for r in rr], "o", ms=3, color=f"C{k}",
                label=f"alpha {a:.2g}")
        ax.plot([r["t"] for r in rr], [r["vy_theory"] for r in rr], "-", lw=0.7, color=f"C{k}")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("v_y [m/s]")
    ax.set_title("Fig. 50: free fall with local damping, lines -(1 - alpha) g t")
    ax.legend(fontsize=7)
    save(fig, "fig50_local_damping_free_fall.png")

    # Figs. 51 / 52
    for key, theory, name, ylabel, figname in (
            ("t_c", "t_c_theory", "fig51_local_damping_contact_time.png", "contact time [s]", "Fig. 51"),
            ("e_n", "e_n_theory", "fig52_local_damping_restitution.png", "e_n", "Fig. 52")):
        fig, (a, b) = plt.subplots(2, 1, figsize=(6.5, 6.5), sharex=True,
                                   gridspec_kw={"height_ratios": [2, 1]})
        fine = np.linspace(0, 0.95, 300)
        a.plot(fine, [local_damping_collision(K_CONTACT, M_EFF, x)[key] for x in fine], "-",
               label="granflow closed form")
        if key == "t_c":
            a.plot(fine, [math.pi * math.sqrt(M_EFF / (K_CONTACT * (1 - x))) for x in fine], "--",
                   color="0.5", label="thesis Eq. 4.76 (does not hold)")
        dts = sorted({r["dt"] for r in res.local}, reverse=True)
        r0 = [r for r in res.local if r["dt"] == dts[0]]
        a.plot([r["alpha"] for r in r0], [r[key] for r in r0], "o", ms=4,
               label=f"granflow dt {dts[0]:g} s")
        for dt, mk in zip(dts, ("o", "s", "^", "v"), strict=False):
            r1 = [r for r in res.local if r["dt"] == dt]
            dev = [(r[key] - r[theory]) / (r[theory] if key == "t_c" else 1.0) for r in r1]
            b.plot([r["alpha"] for r in r1], dev, mk + "-", ms=3, lw=0.7, label=f"dt {dt:g}")
        a.set_ylabel(ylabel)
        a.legend(fontsize=7)
        a.set_title(f"{figname}: head-on collision with local damping")
        b.axhline(0, color="k", lw=0.5)
        b.set_yscale("symlog", linthresh=1e-5)
        b.set_xlabel("local damping alpha")
        b.set_ylabel("relative deviation" if key == "t_c" else "e_n - closed form")
        b.legend(fontsize=7)
        save(fig, name)
    return written
