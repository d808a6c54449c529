"""Input validation: bad shear data gives a clear error naming the locus (table) and row."""
from __future__ import annotations

import math
import textwrap

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from granflow.studies import shear

HEADER = "sigma_pre_kPa,tau_pre_kPa,sigma_kPa,tau_kPa"
GOOD_ROWS = [
    (3.0, 2.4, 2.5, 2.5),
    (3.0, 2.5, 2.0, 2.2),
    (3.0, 2.4, 1.5, 1.9),
    (3.0, 2.5, 1.0, 1.6),
]


def write_csv(path, rows, header=HEADER):
    path.write_text(header + "\n" + "\n".join(",".join(str(c) for c in r) for r in rows) + "\n")
    return path


def test_good_table_loads(tmp_path):
    ds = shear.load_dataset(write_csv(tmp_path / "tableA2_locus_5mms_YL2.csv", GOOD_ROWS))
    (locus,) = ds.yield_loci
    assert locus.source == "A2"
    assert locus.yield_locus == 2
    assert locus.v_peak_mm_s == 5.0
    assert list(locus.rows) == [1, 2, 3, 4]


def test_fewer_than_two_shear_points(tmp_path):
    rows = [GOOD_ROWS[0], (3.0, 2.5, "", "")]
    with pytest.raises(shear.ShearDataError) as exc:
        shear.load_dataset(write_csv(tmp_path / "mylocus.csv", rows))
    msg = str(exc.value)
    assert "mylocus" in msg and "row" in msg and "fewer than two shear points" in msg


def test_preshear_point_above_the_locus(tmp_path):
    # shear points on tau = 1 + 0.5 sigma (3.0 kPa at sigma = 4); the pre-shear point is above
    rows = [(4.0, 3.5, 1.0, 1.5), (4.0, 3.5, 2.0, 2.0), (4.0, 3.5, 3.0, 2.5)]
    with pytest.raises(shear.ShearDataError) as exc:
        shear.analyse(shear.load_dataset(write_csv(tmp_path / "high.csv", rows)))
    msg = str(exc.value)
    assert "yield locus high" in msg and "row(s) 1-3" in msg and "above" in msg


def test_preshear_point_below_the_shear_points(tmp_path):
    # pre-shear normal stress (2.0) below the shear normal stress of row 2 (2.5)
    rows = [(2.0, 2.0, 1.0, 1.5), (2.0, 2.0, 2.5, 2.2), (2.0, 2.0, 1.5, 1.7)]
    with pytest.raises(shear.ShearDataError) as exc:
        shear.load_dataset(write_csv(tmp_path / "low.csv", rows))
    msg = str(exc.value)
    assert "yield locus low" in msg and "row 2" in msg and "pre-shear" in msg


@settings(max_examples=40, deadline=None)
@given(row=st.integers(0, 3), col=st.integers(0, 3), value=st.floats(-100.0, -1e-6))
def test_negative_stress_names_row(row, col, value):
    rows = [list(r) for r in GOOD_ROWS]
    rows[row][col] = value
    names = HEADER.split(",")
    cols = {n: np.array([r[i] for r in rows], dtype=float) for i, n in enumerate(names)}
    with pytest.raises(shear.ShearDataError) as exc:
        shear.yield_locus_from_columns(cols, "NEG")
    msg = str(exc.value)
    assert "yield locus NEG" in msg
    assert f"row {row + 1}:" in msg and "negative" in msg


@pytest.mark.parametrize("drop", HEADER.split(","))
def test_missing_column(tmp_path, drop):
    names = HEADER.split(",")
    keep = [i for i, n in enumerate(names) if n != drop]
    rows = [[r[i] for i in keep] for r in GOOD_ROWS]
    path = write_csv(tmp_path / "miss.csv", rows, ",".join(names[i] for i in keep))
    with pytest.raises(shear.ShearDataError) as exc:
        shear.load_dataset(path)
    msg = str(exc.value)
    assert "miss" in msg and "header row" in msg and drop in msg


def test_non_numeric_cell(tmp_path):
    rows = [list(r) for r in GOOD_ROWS]
    rows[2][3] = "1.9x"
    with pytest.raises(shear.ShearDataError) as exc:
        shear.load_dataset(write_csv(tmp_path / "text.csv", rows))
    msg = str(exc.value)
    assert "row 3" in msg and "tau_kPa" in msg


def test_half_a_point(tmp_path):
    rows = [list(r) for r in GOOD_ROWS]
    rows[1][3] = ""
    with pytest.raises(shear.ShearDataError, match="row 2: shear point has only one"):
        shear.load_dataset(write_csv(tmp_path / "half.csv", rows))


def test_identical_normal_stresses(tmp_path):
    rows = [(3.0, 2.4, 2.0, 2.1), (3.0, 2.4, 2.0, 2.2)]
    with pytest.raises(shear.ShearDataError, match="same normal stress"):
        shear.load_dataset(write_csv(tmp_path / "flat.csv", rows))


def test_masses_converted_with_eq_3_16(tmp_path):
    # thesis Eq. 3.16 with the Table 4 cell, written out here independently
    def sigma(m, rho):
        return (m + 0.4844 + 0.1287 + 0.0741 + 7.088e-3 * 1.6e-2 * rho) * 9.81 / 7.088e-3 / 1e3

    rows = [(1.1, 2.4, 0.8, 2.5, 960), (1.1, 2.3, 0.5, 2.1, 950), (1.1, 2.4, 0.2, 1.9, 970)]
    path = write_csv(tmp_path / "mass.csv", rows, "m_pre_kg,tau_pre_kPa,m_kg,tau_kPa,rho_b_kg_m3")
    (locus,) = shear.load_dataset(path).yield_loci
    assert locus.sigma == pytest.approx([sigma(0.8, 960), sigma(0.5, 950), sigma(0.2, 970)])
    assert locus.sigma_pre == pytest.approx([sigma(1.1, r[4]) for r in rows])


def test_forces_converted_with_eq_3_17():
    assert shear.shear_stress_kpa(7.088) == pytest.approx(1.0)


def test_bulk_density_eq_3_15():
    assert shear.bulk_density(0.3228 + 2.056e-4 * 957) == pytest.approx(957)


def test_masses_need_bulk_density(tmp_path):
    header = "m_pre_kg,tau_pre_kPa,m_kg,tau_kPa"
    path = write_csv(tmp_path / "m.csv", [(1.1, 2.4, 0.8, 2.5)], header)
    with pytest.raises(shear.ShearDataError, match="rho_b_kg_m3"):
        shear.load_dataset(path)


def test_yaml_manifest_with_inline_points(tmp_path):
    points = "\n".join(
        f"      - {{sigma_pre_kPa: {a}, tau_pre_kPa: {b}, sigma_kPa: {c}, tau_kPa: {d}}}"
        for a, b, c, d in GOOD_ROWS
    )
    (tmp_path / "shear.yaml").write_text(textwrap.dedent("""\
        dataset: demo
        frequency_hz: 40
        yield_loci:
          - source: L1
            yield_locus: 1
            v_peak_mm_s: 3
            points:
        """) + points + "\n")
    ds = shear.load_dataset(tmp_path)
    assert ds.name == "demo" and ds.frequency_hz == 40
    assert ds.yield_loci[0].source == "L1" and ds.yield_loci[0].v_peak_mm_s == 3


def test_yaml_inline_bad_row_named(tmp_path):
    (tmp_path / "m.yaml").write_text(textwrap.dedent("""\
        yield_loci:
          - source: L7
            points:
              - {sigma_pre_kPa: 3, tau_pre_kPa: 2.4, sigma_kPa: 2, tau_kPa: 2.1}
              - {sigma_pre_kPa: 3, tau_pre_kPa: 2.4, sigma_kPa: 1, tau_kPa: -1.6}
        """))
    with pytest.raises(shear.ShearDataError, match=r"yield locus L7, row 2: negative shear"):
        shear.load_dataset(tmp_path / "m.yaml")


WALL_HEADER = "m_m_kg,sigma_w_kPa,row,sigma_pre_kPa,tau_pre_kPa,tau_min_kPa,tau_max_kPa,a_m_s2"


def test_wall_table_split_and_v_peak(tmp_path):
    rows = [(2.0, 3.9, 1, 19.3, 11.8, 2.7, 2.6, 0), (2.0, 3.9, 2, "", "", 2.3, 2.3, 3.19),
            (1.0, 2.5, 1, 19.3, 11.7, 1.8, 1.7, 0), (1.0, 2.5, 2, "", "", 1.6, 1.6, 1.0)]
    ds = shear.load_dataset(write_csv(tmp_path / "tableA9_wall.csv", rows, WALL_HEADER))
    assert [w.sigma_w for w in ds.wall] == [3.9, 2.5]
    assert ds.wall[0].v_peak_mm_s[1] == pytest.approx(3.19 / (2 * math.pi * 50) * 1e3)
    assert list(ds.wall[1].rows) == [3, 4]


def test_wall_without_static_reading(tmp_path):
    rows = [(2.0, 3.9, 1, 19.3, 11.8, 2.7, 2.6, 0.5), (2.0, 3.9, 2, "", "", 2.3, 2.3, 3.19)]
    ds = shear.load_dataset(write_csv(tmp_path / "w.csv", rows, WALL_HEADER))
    with pytest.raises(shear.ShearDataError, match=r"wall table w .*rows 1-2: no unvibrated"):
        shear.analyse(ds)


def test_wall_negative_stress_row(tmp_path):
    rows = [(2.0, 3.9, 1, 19.3, 11.8, 2.7, 2.6, 0), (2.0, 3.9, 2, "", "", -2.3, 2.3, 3.19)]
    with pytest.raises(shear.ShearDataError, match=r"wall table w .*row 2: negative"):
        shear.load_dataset(write_csv(tmp_path / "w.csv", rows, WALL_HEADER))


def test_duplicate_loci_detected():
    cols = {n: np.array([r[i] for r in GOOD_ROWS], dtype=float)
            for i, n in enumerate(HEADER.split(","))}
    a = shear.yield_locus_from_columns(cols, "X1")
    b = shear.yield_locus_from_columns(cols, "X2")
    cols2 = dict(cols, tau_kPa=cols["tau_kPa"] + 0.001)
    c = shear.yield_locus_from_columns(cols2, "X3")
    pairs = shear.find_duplicate_loci([a, b, c])
    assert [(p.source, q.source) for p, q in pairs] == [("X1", "X2")]
    res = shear.analyse(shear.ShearDataset("d", yield_loci=[a, b, c]))
    assert any("X2" in w and "X1" in w and "defect" in w for w in res.warnings)
