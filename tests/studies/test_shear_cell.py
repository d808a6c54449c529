"""The simulated vibrating shear tester (granflow.studies.shear_cell, the shear_lid driver and
the shear_cell diagnostic): its lid driver against the formulas of its docstring, the scaling's
dimensionless numbers against a change of particle size, the trial table through the
``granflow shear`` reader, and a small run on the 3D slot engine holding its pre-shear stress."""
from __future__ import annotations

import csv
import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
import yaml

from granflow.config.loader import read_yaml, validate
from granflow.engine.layout import FB_FX, FB_FZ, N_FB
from granflow.studies import shear, shear_cell
from granflow.studies.shear_data import load_dataset

SMALL = Path(__file__).resolve().parents[2] / "configs" / "shear_cell" / "small.yaml"


def _lid(**kw):
    from granflow_plugins.walls.shear_lid import ShearLid, ShearLidParams

    p = ShearLidParams(**{"walls": ["lid"], "area": 2.0e-4, "direction": [0.0, 0.0, -1.0],
                          "gain": 1e-6, "shear_gain": 2e-6, "max_speed": 0.05,
                          "stages": [{"until": 1.0, "stress": 1000.0},
                                     {"until": 2.0, "stress": 1000.0, "value": 0.003},
                                     {"stress": 400.0, "mode": "stress", "value": 0.0}], **kw})
    return ShearLid, p, ShearLid.pack(p)


def _fb(fx=0.0, fz=0.0):
    fb = np.zeros(N_FB)
    fb[FB_FX], fb[FB_FZ] = fx, fz
    return fb


def test_shear_lid_stages_servo_and_vibration():
    cls, p, c = _lid(v_peak=0.02, vibration_start=1.0, frequency=50.0)
    area = p.area
    # stage 0: servo only; sigma = 600 Pa of a 1000 Pa target -> advances (down) at gain * 400
    v = cls.velocity(0.5, c, _fb(fz=600.0 * area))
    assert v[2] == pytest.approx(-1e-6 * 400.0, rel=1e-12)
    assert v[0] == 0.0 and v[1] == 0.0
    # above the target it backs off
    assert cls.velocity(0.5, c, _fb(fz=1500.0 * area))[2] == pytest.approx(1e-6 * 500.0, rel=1e-12)
    # stage 1: constant shear speed, plus vibration in y started at t = 1 s
    t = 1.0 + 0.3 / 50.0
    v = cls.velocity(t, c, _fb(fx=-50.0 * area, fz=1000.0 * area))
    assert v[0] == pytest.approx(0.003, rel=1e-12)
    assert v[1] == pytest.approx(0.02 * math.cos(2 * math.pi * 50.0 * 0.3 / 50.0), rel=1e-12)
    assert v[2] == pytest.approx(0.0, abs=1e-15)
    # stage 2: shear servo to tau = 0: a resistance tau = -(F . s)/A = 300 Pa moves the lid back
    v = cls.velocity(2.5, c, _fb(fx=-300.0 * area, fz=400.0 * area))
    assert v[0] == pytest.approx(-2e-6 * 300.0, rel=1e-12)
    # both servos clip at max_speed
    v = cls.velocity(2.5, c, _fb(fx=-1e9 * area, fz=1e9 * area))
    assert v[0] == pytest.approx(-0.05) and v[2] == pytest.approx(0.05)
    assert cls.stage_of(p, 0.99) == 0 and cls.stage_of(p, 1.0) == 1 and cls.stage_of(p, 9.0) == 2


def test_shear_lid_approach_until_a_tenth_of_the_target():
    cls, p, c = _lid(approach_speed=0.08)
    assert cls.velocity(0.1, c, _fb(fz=50.0 * p.area))[2] == pytest.approx(-0.08)
    assert cls.velocity(0.1, c, _fb(fz=200.0 * p.area))[2] == pytest.approx(-1e-6 * 800.0)
    assert cls.velocity(1.5, c, _fb())[2] == pytest.approx(-1e-6 * 1000.0)  # not after stage 0


@pytest.mark.parametrize("bad, match", [
    ({"shear_direction": [0.0, 0.5, 0.5]}, "normal to direction"),
    ({"stages": [{"stress": 1.0}, {"stress": 2.0}]}, "only the last stage"),
    ({"stages": [{"until": 2.0, "stress": 1.0}, {"until": 1.0, "stress": 1.0}, {"stress": 1.0}]},
     "must be after"),
    ({"shear_gain": 0.0}, "needs shear_gain"),
])
def test_shear_lid_refuses_bad_parameters(bad, match):
    with pytest.raises(ValueError, match=match):
        _lid(**bad)


def test_scaling_numbers_do_not_depend_on_particle_size():
    a = shear_cell.ShearCellSpec()
    b = replace(a, d=4.0 * a.d)
    na, nb = a.numbers(), b.numbers()
    for key in ("kappa", "coh0", "coh_eff", "inertial_number", "v_peak_over_v_shear"):
        assert na[key] == pytest.approx(nb[key], rel=1e-12), key
    # overlaps under sigma_pre scale with d: sigma d^2 / k1 / d = 1 / kappa
    assert a.sigma_ref * a.d**2 / a.k1 / a.d == pytest.approx(1.0 / a.kappa)
    # the Bond number is the one that is not kept (module docstring): it goes as 1/d
    assert nb["bond"] == pytest.approx(na["bond"] / 4.0, rel=1e-12)
    assert shear_cell.limestone_numbers()["bond"] > 1e5


def test_shipped_configs_are_the_builders_and_validate():
    for name, spec in shear_cell.shipped_specs().items():
        path = SMALL.parent / name
        built = shear_cell.config(spec, *shear_cell.shipped_part(name))
        assert yaml.safe_load(path.read_text()) == built, f"{path} is stale: regenerate it"
    cfg = validate(read_yaml(SMALL), str(SMALL))
    assert cfg.dimension == 3
    lid = cfg.wall_drivers[0]
    assert [s.stress for s in lid.stages] == [2650.0, 2650.0, 1810.0, 1810.0]


def test_trial_table_is_read_by_the_shear_analysis(tmp_path):
    sigma_pre, tau_pre = 2650.0, 2400.0
    rows = []
    for k, (s, tp) in enumerate([(2232.0, 2300.0), (1810.0, 2050.0), (1390.0, 1800.0),
                                 (1111.0, 1600.0)]):
        m = {"shear_cell.sigma_pre": sigma_pre + k, "shear_cell.tau_pre": tau_pre - k,
             "shear_cell.sigma": s, "shear_cell.tau_peak": tp, "shear_cell.rho_b": 1400.0,
             "shear_cell.porosity": 0.48}
        rows.append(shear_cell.trial_row(m, v_peak=0.01))
    path = shear_cell.trial_table(rows, tmp_path / "sim_yield_locus_10mms_YL1.csv")
    ds = load_dataset(path)
    (locus,) = ds.yield_loci
    assert locus.yield_locus == 1 and locus.v_peak_mm_s == pytest.approx(10.0)
    assert locus.sigma == pytest.approx([2.232, 1.810, 1.390, 1.111])
    assert locus.tau_pre == pytest.approx([2.4, 2.399, 2.398, 2.397])
    assert locus.a_e == pytest.approx(0.01 * 2 * math.pi * 50.0)
    res = shear.analyse(ds)
    (r,) = res.loci
    # the straight locus through the four points: tau_c and phi_i of an ordinary least squares
    slope, icpt = np.polyfit([2.232, 1.810, 1.390, 1.111], [2.3, 2.05, 1.8, 1.6], 1)
    assert r.values["tau_c"] == pytest.approx(icpt, rel=1e-9)
    assert r.values["phi_i"] == pytest.approx(math.atan(slope), rel=1e-9)


def test_trial_row_names_what_is_missing():
    m = {f"shear_cell.{k}": 1.0 for k in ("sigma_pre", "tau_pre", "sigma", "rho_b", "porosity")}
    with pytest.raises(KeyError, match="'shear_cell.tau_peak' not measured"):
        shear_cell.trial_row(m, v_peak=0.0)


def test_small_cell_holds_its_preshear_stress(tmp_path):
    """Issue 15's acceptance test: a small cell (264 spheres between sawtooth walls, 3e5 steps,
    about 35 s of cycling; the kernel is the one test_shipped_configs compiles for small.yaml,
    on one thread) reaches a steady pre-shear normal stress within 5 % of its servo target,
    and shears inside the bed, not at its walls."""
    from granflow.experiment import run_experiment

    raw = {**read_yaml(SMALL), "threads": 1}
    cfg = validate(raw, str(SMALL))
    res = run_experiment(cfg, tmp_path / "run.h5", echo=lambda *a, **k: None, progress=False)
    m = res.measured
    target = m["shear_cell.sigma_pre_target"]
    # the servo holds the steady pre-shear normal stress within 5 % of its target, and it is
    # steady: a straight line through it moves by less than 10 % across the window it is
    # averaged over (sigma fluctuates by about 2 % in a cell this small; measured: +3.8 %;
    # a servo still approaching its target, as the first cell's was at 0.2 strain, moves 15 %)
    assert abs(m["shear_cell.sigma_pre"] - target) < 0.05 * target
    assert abs(m["shear_cell.sigma_pre_drift"]) < 0.10
    # the walls' grooves carry the layers next to them: most of the lid's velocity is taken
    # up inside the bed (planes with friction 2 slipped by 0.06-0.28 at each wall)
    assert abs(m["shear_cell.slip_lid"]) < 0.15 and abs(m["shear_cell.slip_base"]) < 0.15
    assert m["shear_cell.contacts_pre"] > 0
    # and the sheared sample carries a shear stress, of the order of its normal stress
    assert 0.1 * target < m["shear_cell.tau_pre"] < 2.0 * target
    # the shear stage runs at its own (lower) normal stress: the servo's lag through failure
    # stays within 10 % (measured: +3.0 %)
    sigma_t = m["shear_cell.sigma_target"]
    assert abs(m["shear_cell.sigma"] - sigma_t) < 0.1 * sigma_t
    assert 0.3 < m["shear_cell.porosity"] < 0.8
    # the trial's row of the yield-locus table (a locus needs two normal stresses, so the
    # reader itself is exercised in test_trial_table_is_read_by_the_shear_analysis)
    row = shear_cell.trial_row(m, v_peak=0.0)
    path = shear_cell.trial_table([row], tmp_path / "sim_yield_locus_0mms_YL1.csv")
    with path.open(newline="") as fh:
        (back,) = list(csv.DictReader(fh))
    assert float(back["sigma_pre_kPa"]) == pytest.approx(m["shear_cell.sigma_pre"] / 1e3, rel=1e-5)
    assert float(back["tau_kPa"]) == pytest.approx(m["shear_cell.tau_peak"] / 1e3, rel=1e-5)


def test_sweep_warm_key_of_a_slot_engine_config():
    """granflow sweep compiles a config's kernel once per cache, keyed by what decides it; a
    slot-engine config (contact:, no contact_model) used to fail there."""
    from granflow.sweep.execute import warm_key

    cfg = validate(read_yaml(SMALL), str(SMALL))
    key = warm_key(cfg, "0")
    assert "shear_lid" in key and "luding" in key and "geometric" in key
    other = validate({**read_yaml(SMALL), "contact": {**read_yaml(SMALL)["contact"],
                                                      "friction_rule": "min"}}, str(SMALL))
    assert warm_key(other, "0") != key


def test_preshear_and_shear_parts_of_a_trial():
    """The split trial (config part "preshear", then "shear" from its checkpoint) is the whole
    trial's config, cut at the end of the pre-shear."""
    spec = shear_cell.shipped_specs()["small.yaml"]
    whole = shear_cell.config(spec)
    pre = shear_cell.config(spec, "preshear", "p")
    sh = shear_cell.config(spec, "shear", "p")
    t0, t1, t2, t3 = spec.stage_ends
    assert pre["integration"]["duration"] == pytest.approx(t1, rel=1e-8)
    assert pre["output"] == {"path": "p.h5"}
    assert sh["start_from"] == {"checkpoint": "p.checkpoint.h5", "time": "continue"}
    assert "pack" not in sh
    assert sh["integration"]["duration"] == pytest.approx(t3 - t1, rel=1e-8)
    for part in (pre, sh):
        rest = {k: v for k, v in part.items() if k not in ("integration", "output", "start_from")}
        assert rest == {k: v for k, v in whole.items() if k in rest}
    with pytest.raises(ValueError, match="part 'bad' is not one of"):
        shear_cell.config(spec, "bad")


def test_table_of_a_sweep_takes_the_preshear_from_its_fills(tmp_path):
    import h5py

    fills = []
    for seed, tau_pre in ((1, 2100.0), (2, 2500.0)):
        out = tmp_path / f"f{seed}" / "run.h5"
        out.parent.mkdir()
        with h5py.File(out, "w") as f:
            g = f.create_group("summary")
            for k, v in {"sigma_pre": 2650.0 + seed, "tau_pre": tau_pre, "rho_b": 1300.0,
                         "porosity": 0.5}.items():
                g.attrs[f"shear_cell.{k}"] = v
        fills.append({"run_id": f"f{seed}", "status": "ok", "action": "", "pack.seed": seed,
                      "wall_s": 1.0, "error": "", "output": str(out)})
    with (tmp_path / "fills.csv").open("w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(fills[0]))
        w.writeheader()
        w.writerows(fills)
    runs = [{"run_id": f"k{k}", "status": "ok", "pack.seed": seed, "shear_cell.sigma": s,
             "shear_cell.tau_peak": 0.9 * s} for k, (seed, s) in
            enumerate([(1, 2232.0), (2, 2232.0), (1, 1111.0), (2, 1111.0)])]
    with (tmp_path / "summary.csv").open("w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(runs[0]))
        w.writeheader()
        w.writerows(runs)
    path = shear_cell.table_from_sweep(tmp_path / "summary.csv",
                                       tmp_path / "sim_yield_locus_0mms_YL1.csv", v_peak=0.0)
    with path.open(newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert [float(r["tau_pre_kPa"]) for r in rows] == pytest.approx([2.1, 2.5, 2.1, 2.5])
    assert [float(r["sigma_pre_kPa"]) for r in rows] == pytest.approx([2.651, 2.652, 2.651, 2.652])
    assert [float(r["tau_kPa"]) for r in rows] == pytest.approx([2.0088, 2.0088, 0.9999, 0.9999])


def test_servo_gains_keep_the_stability_rules():
    """The shipped cells' normal servo is inside shear_lid's two stability limits for the lid
    contacts it was measured to have, the shear servo has the normal gain (on sawtooth faces a
    shear motion meets the normal stiffness), and the factors follow the rule's formulas."""
    for name, spec in shear_cell.shipped_specs().items():
        f = spec.servo_factors()
        assert f["stiffness"] < 0.5 and f["dashpot"] < 1.0, (name, f)
        lid = shear_cell.config(spec, *shear_cell.shipped_part(name))["wall_drivers"][0]
        assert lid["gain"] == pytest.approx(spec.gain, rel=1e-8)
        assert lid["shear_gain"] == lid["gain"]
    spec = shear_cell.ShearCellSpec()
    k_w = 0.5 * spec.k1 * spec.k2_k1
    n_per_area = spec.lid_contacts / spec.d**2
    assert spec.servo_factors()["stiffness"] == pytest.approx(
        spec.gain * k_w * n_per_area * spec.dt, rel=1e-12)
    # doubling the gain doubles both factors; eight times the shipped gain breaks both rules
    big = replace(spec, gain_factor=8 * 0.15)
    assert big.servo_factors()["stiffness"] > 0.5 and big.servo_factors()["dashpot"] > 1.0
