"""End to end: ``granflow shear`` on the packaged thesis data and on bad data."""
from __future__ import annotations

import csv
import json
import math

import numpy as np
import pytest

from granflow.cli import main
from granflow.studies import shear
from granflow.studies.shear_report import FIGURES

LOCUS_FIELDS = ("source", "v_peak_mm_s", "yield_locus", "sigma_M", "sigma_R", "sigma_c",
                "sigma_1", "sigma_2", "tau_c", "ff_c", "phi_e", "phi_i")


@pytest.fixture(scope="module")
def thesis_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("shear")
    import contextlib
    import io

    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        rc = main(["shear", "--example", "thesis", "--out", str(out), "--json"])
    return rc, json.loads(buf.getvalue()), out


def _read(name):
    with (shear.example_path("thesis") / name).open() as fh:
        rows = list(csv.DictReader(fh))
    return {k: np.array([float(r[k]) if r[k] else np.nan for r in rows]) for k in rows[0]}


def test_thesis_json_fields(thesis_run):
    rc, data, _ = thesis_run
    assert rc == 0
    loci = data["yield_loci"]
    assert [e["source"] for e in loci] == ["A2", "A3", "A4", "A5", "A6", "A7"]
    assert [e["yield_locus"] for e in loci] == [1, 2, 1, 2, 1, 2]
    assert [e["v_peak_mm_s"] for e in loci] == [0, 0, 10, 10, 20, 20]
    for e in loci:
        for key in LOCUS_FIELDS:
            assert e[key] is not None, key
        assert e["sigma_M"] == pytest.approx((e["sigma_1"] + e["sigma_2"]) / 2)
        assert e["sigma_R"] == pytest.approx((e["sigma_1"] - e["sigma_2"]) / 2)
        assert e["ff_c"] == pytest.approx(e["sigma_1"] / e["sigma_c"])
        assert math.sin(e["phi_e"]) == pytest.approx(e["sigma_R"] / e["sigma_M"])
        assert 0 < e["phi_i"] < math.pi / 2 and 0 < e["phi_e"] < math.pi / 2  # radians
    assert {w["sigma_w"] for w in data["wall"]} == {13.706, 10.909, 6.713, 3.915, 2.517, 1.538}
    for w in data["wall"]:
        assert {"sigma_w", "beta_w", "gamma_w"} <= set(w)
    assert data["flow_function"] and data["flowability_classes"]
    assert any("A4" in w and "A2" in w for w in data["warnings"])


def test_thesis_loci_match_independent_construction(thesis_run):
    """Re-derive every locus from the CSVs with numpy/scipy: least-squares line, then the Mohr
    circle through the pre-shear point found by root-finding on the tangent point."""
    from scipy import optimize
    _, data, _ = thesis_run
    for e in data["yield_loci"]:
        cols = _read(e["file"])
        m, a = np.polyfit(cols["sigma_kPa"], cols["tau_kPa"], 1)
        sp, tp = cols["sigma_pre_kPa"].mean(), cols["tau_pre_kPa"].mean()

        def centre_radius(s_t, a=a, m=m):
            f = a + m * s_t
            return s_t + f * m, f * math.hypot(1, m)

        def miss(s_t, sp=sp, tp=tp):
            c, r = centre_radius(s_t)
            return math.hypot(sp - c, tp) - r

        s_t = optimize.brentq(miss, -a / m + 1e-9, sp)
        c, r = centre_radius(s_t)
        sigma_c = 2 * a * math.cos(math.atan(m)) / (1 - math.sin(math.atan(m)))
        assert e["tau_c"] == pytest.approx(a, rel=1e-9)
        assert e["phi_i"] == pytest.approx(math.atan(m), rel=1e-9)
        assert e["sigma_1"] == pytest.approx(c + r, rel=1e-7)
        assert e["sigma_2"] == pytest.approx(c - r, rel=1e-6)
        assert e["sigma_c"] == pytest.approx(sigma_c, rel=1e-9)
        assert e["phi_e"] == pytest.approx(math.asin(r / c), rel=1e-7)


def test_thesis_wall_matches_curve_fit(thesis_run):
    """Low loads (<= 3.9 kPa, where the thesis finds the criterion valid): compare with scipy."""
    from scipy import optimize
    _, data, _ = thesis_run
    for w in data["wall"]:
        if w["sigma_w"] > 4.0:
            continue
        cols = _read(w["file"])
        sel = cols["sigma_w_kPa"] == w["sigma_w"]
        tau = (cols["tau_min_kPa"][sel] + cols["tau_max_kPa"][sel]) / 2
        v = cols["a_m_s2"][sel] / (2 * math.pi * 50)  # m/s
        tau0 = tau[v == 0].mean()

        def model(v, beta, gamma, tau0=tau0):
            return 1 - beta / tau0 * (1 - np.exp(-v / gamma))

        (beta, gamma), _ = optimize.curve_fit(model, v, tau / tau0, p0=(tau0 / 2, 0.005))
        assert w["identifiable"]
        assert w["beta_w"] == pytest.approx(beta, rel=1e-4)
        assert w["gamma_w"] == pytest.approx(gamma, rel=1e-4)
        assert w["beta_w_ci95"][0] < w["beta_w"] < w["beta_w_ci95"][1]


def test_thesis_report_files(thesis_run):
    _, data, out = thesis_run
    for name in FIGURES.values():
        assert (out / name).stat().st_size > 1000, name
    saved = json.loads((out / "results.json").read_text())
    assert saved["yield_loci"] == data["yield_loci"]
    with (out / "yield_loci.csv").open() as fh:
        assert len(list(csv.DictReader(fh))) == 6
    assert "| A7 |" in (out / "results.md").read_text()


def test_thesis_text_summary(capsys):
    assert main(["shear", "--example", "thesis"]) == 0
    text = capsys.readouterr().out
    assert "A7" in text and "very cohesive" in text and "beta_w" in text


def test_folder_without_manifest(tmp_path, capsys):
    src = shear.example_path("thesis")
    for name in ("tableA2_yield_locus_0mms_YL1.csv", "tableA3_yield_locus_0mms_YL2.csv",
                 "tableA2_A7_average_deviation.csv"):
        (tmp_path / name).write_text((src / name).read_text())
    assert main(["shear", str(tmp_path), "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert [(e["source"], e["yield_locus"], e["v_peak_mm_s"]) for e in data["yield_loci"]] == [
        ("A2", 1, 0.0), ("A3", 2, 0.0)]
    assert any("average_deviation" in n for n in data["notes"])


def test_bad_data_exit_code_and_message(tmp_path, capsys):
    bad = tmp_path / "broken.csv"
    bad.write_text("sigma_pre_kPa,tau_pre_kPa,sigma_kPa,tau_kPa\n3,2.4,2.5,2.5\n3,2.5,-2,2.2\n")
    assert main(["shear", str(bad)]) == 2
    err = capsys.readouterr().err
    assert "broken" in err and "row 2" in err and "Traceback" not in err


def test_missing_column_exit_code(tmp_path, capsys):
    bad = tmp_path / "nocol.csv"
    bad.write_text("sigma_pre_kPa,tau_pre_kPa,sigma_kPa\n3,2.4,2.5\n3,2.5,2\n")
    assert main(["shear", str(bad)]) == 2
    assert "tau_kPa" in capsys.readouterr().err


def test_needs_data_or_example(capsys):
    assert main(["shear"]) == 2
    assert main(["shear", "x", "--example", "thesis"]) == 2
