"""The shear-tester calibration workflow (granflow.studies.shear_calibration): its objective
against the thesis' loci, and a Nelder-Mead search through the sweep interface, resumable,
with a stand-in for the engine (a linear yield locus from the parameters) so that it runs in
seconds."""
from __future__ import annotations

import csv

import numpy as np
import pytest
import yaml

from granflow.studies import shear_calibration as cal
from granflow.studies import shear_cell

pytest.importorskip("scipy")


def test_objective_of_the_measured_loci_themselves_is_zero_and_scales():
    meas = cal.targets()
    assert meas[1]["sigma_pre"] == pytest.approx(2.650, abs=2e-3)
    assert [round(s, 2) for s, _ in meas[2]["points"]] == [1.53, 1.81, 2.51, 3.35]
    assert cal.objective(meas, meas) == 0.0
    scaled = {yl: {**m, "tau_pre": 1.1 * m["tau_pre"],
                   "points": [(s, 1.1 * t) for s, t in m["points"]]} for yl, m in meas.items()}
    assert cal.objective(scaled, meas) == pytest.approx(0.1, rel=1e-12)
    missing = {1: {**meas[1], "points": meas[1]["points"][1:]}}
    with pytest.raises(ValueError, match="no simulated shear point near sigma"):
        cal.objective(missing, meas)


def fake_runner(calls):
    """Writes the sweep's summary.csv as if each trial gave tau = c + (mu + mu_r) sigma (kPa),
    c = 0.2 + 0.4 coh0 + 0.05 kc/k1: the calibration's target is mu + mu_r and c of the thesis."""
    def run(sweep_file, spec):
        calls.append(sweep_file)
        body = yaml.safe_load(sweep_file.read_text())
        stresses = body["parameters"]["wall_drivers.0.stages.3.stress"]
        c = 0.2 + 0.4 * spec.coh0 + 0.05 * spec.kc_k1
        slope = spec.friction + spec.mu_r
        out = sweep_file.parent / body["directory"]
        out.mkdir(parents=True, exist_ok=True)
        cols = ["run_id", "status"] + [f"shear_cell.{k}" for k in (
            "sigma_pre", "tau_pre", "sigma", "tau_peak", "rho_b", "porosity")]
        with (out / "summary.csv").open("w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow(cols)
            for k, s in enumerate(stresses):
                for seed in (1, 2):
                    sp = spec.sigma_pre / 1e3
                    w.writerow([f"k{k}{seed}", "ok", spec.sigma_pre, 1e3 * (c + 0.9 * slope * sp),
                                s, 1e3 * (c + slope * s / 1e3), 1500.0, 0.45])
    return run


def test_calibration_descends_and_resumes_without_running_again(tmp_path):
    calls = []
    c = cal.Calibration(tmp_path, runner=fake_runner(calls))
    x0 = np.full(4, 0.05)  # a weak, frictionless corner of the box
    res = c.run(x0=x0, max_evals=30)
    start = c.evaluate(c.params_of(x0))
    assert res.fun < 0.3 * start
    assert all(lo <= res.params[k] <= hi for k, (lo, hi) in cal.BOUNDS.items())
    n = len(calls)
    assert n == 2 * c.runs  # one sweep per locus and evaluation
    # the evaluation folder holds the generated configs, the sweeps and the trial tables
    key = cal.digest(res.params)
    assert (tmp_path / key / "sim_yield_locus_0mms_YL2.csv").exists()
    assert yaml.safe_load((tmp_path / key / "yl1.yaml").read_text())["base"] == "trial_yl1.yaml"
    cfg = yaml.safe_load((tmp_path / key / "trial_yl1.yaml").read_text())
    assert cfg["materials"]["powder"]["friction"] == pytest.approx(res.params["friction"])
    # a restarted search replays its path from evaluations.json: nothing runs
    again = cal.Calibration(tmp_path, runner=fake_runner(calls))
    res2 = again.run(x0=x0, max_evals=30)
    assert len(calls) == n and again.runs == 0
    assert res2.fun == res.fun and res2.params == res.params


def test_locus_sweep_matches_the_shipped_sweep_files():
    from pathlib import Path

    root = Path(__file__).resolve().parents[2] / "configs" / "sweeps"
    for yl in (1, 2):
        shipped = yaml.safe_load((root / f"shear_cell_yl{yl}.yaml").read_text())
        made = cal.locus_sweep(yl, shipped["base"])
        assert made["parameters"] == shipped["parameters"]
        assert made["seeds"] == shipped["seeds"] and made["seed_key"] == shipped["seed_key"]
    assert shear_cell.THESIS_LOCI[1][0] == pytest.approx(2.650)
