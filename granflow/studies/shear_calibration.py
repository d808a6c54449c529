"""Calibration of the simulated shear tester's material against the thesis' unvibrated yield
loci YL1 and YL2 (Tables A2, A3; issue 15 part 3; docs/studies/shear-cell.md).

* Parameters and bounds (:data:`BOUNDS`, fields of :class:`~granflow.studies.shear_cell.
  ShearCellSpec`): kc/k1 in [0.2, 5], coh0 = f0/(sigma_ref d^2) in [0, 2], friction mu in
  [0.3, 0.9], rolling mu_r in [0, 0.3]; everything else stays as the shipped spec.
* Objective (:func:`objective`): the root mean square of tau_sim/tau_meas - 1 over the measured
  points of both loci: each shear point (the mean of its trials against the mean of the
  thesis' readings at that normal stress) and each locus' pre-shear point.
* Optimiser: Nelder-Mead (scipy.optimize.minimize) on the parameters scaled to [0, 1],
  started from the middle of the box (or ``x0``); points outside the box are clipped onto it.
* ``runner(sweep_file, spec)`` runs a locus' sweep (default: ``granflow sweep`` here).
* Resumable: every evaluation is one ``granflow sweep`` per locus in a folder named by the
  parameters' digest, so a rerun skips its finished runs and resumes interrupted ones; the
  objective of each finished evaluation is kept in ``evaluations.json``, so a restarted
  optimiser (deterministic from the same start) replays its path without running anything.

One evaluation is 16 trials (about a minute each at 331 particles on one core): plan a search
for a cluster (``runner`` with ``--scheduler``). Units: kPa in the objective, as the tables.
"""
from __future__ import annotations

import hashlib
import json
import math
import subprocess
import sys
from collections.abc import Callable
from dataclasses import replace
from pathlib import Path

import numpy as np
import yaml

from granflow.studies import shear_cell
from granflow.studies.shear_data import load_dataset, load_example

BOUNDS: dict[str, tuple[float, float]] = {"kc_k1": (0.2, 5.0), "coh0": (0.0, 2.0),
                                          "friction": (0.3, 0.9), "mu_r": (0.0, 0.3)}
THESIS_SOURCES = {1: "A2", 2: "A3"}
STRESS_MATCH = 0.15  # kPa: trials and readings within this of each other are one point


def targets() -> dict[int, dict]:
    """Per locus: the thesis' mean pre-shear point and mean tau per normal stress (kPa)."""
    loci = {lc.source: lc for lc in load_example("thesis").yield_loci}
    out = {}
    for yl, src in THESIS_SOURCES.items():
        lc = loci[src]
        out[yl] = {"sigma_pre": float(np.mean(lc.sigma_pre)), "tau_pre": float(np.mean(lc.tau_pre)),
                   "points": _grouped(lc.sigma, lc.tau)}
    return out


def _grouped(sigma: np.ndarray, tau: np.ndarray) -> list[tuple[float, float]]:
    """(mean sigma, mean tau) of the readings at each normal stress."""
    order = np.argsort(sigma)
    groups: list[list[int]] = []
    for k in order:
        if groups and abs(sigma[k] - sigma[groups[-1][0]]) < STRESS_MATCH:
            groups[-1].append(k)
        else:
            groups.append([k])
    return [(float(np.mean(sigma[g])), float(np.mean(tau[g]))) for g in groups]


def objective(simulated: dict[int, dict], measured: dict[int, dict]) -> float:
    """RMS of tau_sim/tau_meas - 1 over every measured shear point (matched by normal stress)
    and pre-shear point of the loci in ``simulated`` (both in the layout of :func:`targets`).
    A measured point with no simulated one within STRESS_MATCH kPa is an error."""
    errors = []
    for yl, sim in simulated.items():
        meas = measured[yl]
        errors.append(sim["tau_pre"] / meas["tau_pre"] - 1.0)
        for s, t in meas["points"]:
            near = [ts for ss, ts in sim["points"] if abs(ss - s) < STRESS_MATCH]
            if not near:
                raise ValueError(f"YL{yl}: no simulated shear point near sigma = {s:.3f} kPa "
                                 f"(have {[round(p[0], 3) for p in sim['points']]})")
            errors.append(float(np.mean(near)) / t - 1.0)
    return float(math.sqrt(np.mean(np.square(errors))))


def summarise_table(path: str | Path) -> dict:
    """A simulated trial table (shear_cell.trial_table) in the layout of :func:`targets`."""
    (lc,) = load_dataset(path).yield_loci
    return {"sigma_pre": float(np.mean(lc.sigma_pre)), "tau_pre": float(np.mean(lc.tau_pre)),
            "points": _grouped(lc.sigma, lc.tau)}


def digest(params: dict[str, float]) -> str:
    return hashlib.sha256(json.dumps(params, sort_keys=True).encode()).hexdigest()[:10]


def locus_sweep(yl: int, base: str) -> dict:
    """The sweep of one locus (as configs/sweeps/shear_cell_yl<n>.yaml) on a given base config."""
    stresses = [round(s * 1e3, 1) for s in shear_cell.THESIS_LOCI[yl][1]]
    return {"base": base, "mode": "zip",
            "parameters": {"wall_drivers.0.stages.2.stress": stresses,
                           "wall_drivers.0.stages.3.stress": stresses},
            "seeds": [1, 2], "seed_key": "pack.seed",
            "outputs": [f"shear_cell.{k}" for k in ("sigma_pre", "tau_pre", "sigma", "tau_peak",
                                                     "rho_b", "porosity")],
            "directory": "runs", "threads_per_worker": 1, "retries": 1}


def run_sweep_cli(sweep_file: Path, spec: shear_cell.ShearCellSpec) -> None:
    """The default runner: ``granflow sweep FILE`` in the file's folder (a failed run leaves a
    row of status failed; the table then lacks that point and the objective says which)."""
    subprocess.run([sys.executable, "-m", "granflow", "sweep", sweep_file.name],
                   cwd=sweep_file.parent, check=False)


class Calibration:
    """Evaluations of the objective, cached in ``root/evaluations.json`` (resumable)."""

    def __init__(self, root: str | Path,
                 runner: Callable[[Path, shear_cell.ShearCellSpec], None] = run_sweep_cli,
                 loci=(1, 2), spec: shear_cell.ShearCellSpec | None = None):
        self.root = Path(root)
        self.root.mkdir(parents=True, exist_ok=True)
        self.runner = runner
        self.loci = tuple(loci)
        self.spec = spec or shear_cell.ShearCellSpec()
        self.measured = targets()
        self.cache_path = self.root / "evaluations.json"
        self.cache: dict[str, dict] = (json.loads(self.cache_path.read_text())
                                       if self.cache_path.exists() else {})
        self.runs = 0  # evaluations actually run (not replayed) in this session

    def evaluate(self, params: dict[str, float]) -> float:
        key = digest(params)
        if key in self.cache:
            return self.cache[key]["objective"]
        folder = self.root / key
        simulated = {}
        for yl in self.loci:
            pre, shears = shear_cell.THESIS_LOCI[yl]
            spec = replace(self.spec, sigma_pre=pre * 1e3, sigma_shear=shears[0] * 1e3, **params)
            base = shear_cell.write_config(spec, folder / f"trial_yl{yl}.yaml")
            sweep = folder / f"yl{yl}.yaml"
            body = locus_sweep(yl, base.name) | {"directory": f"runs_yl{yl}"}
            sweep.write_text(yaml.safe_dump(body, sort_keys=False))
            self.runner(sweep, spec)
            table = shear_cell.table_from_sweep(folder / f"runs_yl{yl}" / "summary.csv",
                                                folder / f"sim_yield_locus_0mms_YL{yl}.csv", 0.0)
            simulated[yl] = summarise_table(table)
        value = objective(simulated, self.measured)
        self.cache[key] = {"params": params, "objective": value, "simulated": simulated}
        self.cache_path.write_text(json.dumps(self.cache, indent=1, sort_keys=True))
        self.runs += 1
        return value

    def params_of(self, u: np.ndarray) -> dict[str, float]:
        """Parameters from a point of the unit cube (clipped onto it), rounded to 4 digits so
        that replayed points hit the cache."""
        out = {}
        for x, (name, (lo, hi)) in zip(np.clip(u, 0.0, 1.0), BOUNDS.items(), strict=True):
            out[name] = float(f"{lo + x * (hi - lo):.4g}")
        return out

    def run(self, x0: np.ndarray | None = None, max_evals: int = 40):
        """Nelder-Mead from x0 (unit cube; default its middle); returns scipy's result with the
        best parameters as ``result.params``."""
        from scipy.optimize import minimize

        u0 = np.full(len(BOUNDS), 0.5) if x0 is None else np.asarray(x0, float)
        res = minimize(lambda u: self.evaluate(self.params_of(u)), u0, method="Nelder-Mead",
                       options={"maxfev": max_evals, "xatol": 1e-3, "fatol": 1e-3,
                                "initial_simplex": _simplex(u0)})
        res.params = self.params_of(res.x)
        return res


def _simplex(u0: np.ndarray, step: float = 0.25) -> np.ndarray:
    """A starting simplex of a quarter of the box along each axis (towards the box's inside)."""
    pts = [u0]
    for k in range(len(u0)):
        p = u0.copy()
        p[k] += step if p[k] + step <= 1.0 else -step
        pts.append(p)
    return np.array(pts)


def main(argv: list[str] | None = None) -> int:
    import argparse

    ap = argparse.ArgumentParser(prog="python -m granflow.studies.shear_calibration",
                                 description=__doc__.splitlines()[0])
    ap.add_argument("root", help="folder of the evaluations (resumable)")
    ap.add_argument("--max-evals", type=int, default=40)
    ap.add_argument("--loci", type=int, nargs="+", default=[1, 2])
    a = ap.parse_args(argv)
    cal = Calibration(a.root, loci=a.loci)
    res = cal.run(max_evals=a.max_evals)
    print(f"best objective {res.fun:.4f} at {res.params} ({len(cal.cache)} evaluations, "
          f"{cal.runs} run in this session)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
