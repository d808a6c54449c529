"""porosity: the exact disk-polygon areas, a square lattice of touching disks (porosity
1 - pi/4 exactly, also for windows cutting through disks), and the diagnostic in a run."""
from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest
from granflow_plugins.diagnostics.porosity import Porosity, PorosityParams, disk_polygon_area

from tests.diagnostics import R, ball, base, simulate

SQUARE = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])


def segment_area(r, d):
    """Area of the part of a disk of radius r beyond a chord at distance d from its centre."""
    return r * r * math.acos(d / r) - d * math.sqrt(r * r - d * d)


def test_disk_polygon_area_known_cases():
    r = 0.1
    full = math.pi * r * r
    cases = [((0.5, 0.5), full),                       # inside
             ((2.0, 2.0), 0.0),                        # outside
             ((0.5, 0.0), full / 2),                   # centre on an edge
             ((0.0, 0.0), full / 4),                   # centre on a corner
             ((0.5, 0.03), full - segment_area(r, 0.03)),
             ((0.5, -0.04), segment_area(r, 0.04)),
             # near a corner; the two chords do not meet inside the disk (0.08^2 + 0.07^2 > r^2)
             ((1.0 - 0.08, 1.0 - 0.07), full - segment_area(r, 0.08) - segment_area(r, 0.07))]
    centres = np.array([c for c, _ in cases])
    got = disk_polygon_area(centres, np.full(len(cases), r), SQUARE)
    for (c, want), g in zip(cases, got, strict=True):
        assert g == pytest.approx(want, rel=1e-12, abs=1e-15), c
    # orientation does not matter
    assert np.allclose(disk_polygon_area(centres, np.full(len(cases), r), SQUARE[::-1]), got,
                       rtol=1e-12, atol=1e-15)


def test_disk_polygon_area_nonconvex_against_a_fine_grid():
    ell = np.array([[0, 0], [2, 0], [2, 1], [1, 1], [1, 2], [0, 2]], float)  # an L
    centres = np.array([[1.05, 1.05], [0.95, 1.1], [1.0, 0.5], [1.9, 0.95]])
    radii = np.array([0.2, 0.3, 0.25, 0.15])
    got = disk_polygon_area(centres, radii, ell)
    from granflow.geometry.polygon import contains

    h = 1e-3  # midpoint grid: error ~ perimeter * h, far below the 2 % allowed
    for c, r, g in zip(centres, radii, got, strict=True):
        xs = np.arange(c[0] - r + h / 2, c[0] + r, h)
        ys = np.arange(c[1] - r + h / 2, c[1] + r, h)
        X, Y = np.meshgrid(xs, ys)
        pts = np.column_stack([X.ravel(), Y.ravel()])
        pts = pts[np.hypot(pts[:, 0] - c[0], pts[:, 1] - c[1]) <= r]
        assert g == pytest.approx(np.count_nonzero(contains(ell, pts)) * h * h, rel=0.02)


def lattice_sim(region, n=12):
    """A fake sim holding an n x n square lattice of touching disks (d = 2 R, cells of
    (2R)^2 from the origin)."""
    i, j = np.meshgrid(np.arange(n), np.arange(n))
    pos = np.column_stack([(i.ravel() + 0.5) * 2 * R, (j.ravel() + 0.5) * 2 * R])
    st = SimpleNamespace(pos=pos, rad=np.full(len(pos), R))
    sim = SimpleNamespace(state=st, dt=1e-5, n_steps=100, time=0.0, regions={"box": region})
    return sim


@pytest.mark.parametrize("offset", [(0.0, 0.0), (0.3, 0.0), (0.37, 0.71)])
def test_square_lattice_porosity_is_one_minus_pi_over_4(offset):
    # a window of 8 x 8 cells anywhere inside the 12 x 12 lattice holds exactly 64 disks'
    # worth of area (periodic pattern): porosity 1 - pi/4 for every offset, the cut disks
    # included; allowed 1e-12 (round-off)
    cell = 2 * R
    x0, y0 = (2 + offset[0]) * cell, (2 + offset[1]) * cell
    win = [[x0, y0], [x0 + 8 * cell, y0], [x0 + 8 * cell, y0 + 8 * cell], [x0, y0 + 8 * cell]]
    sim = lattice_sim(win)
    d = Porosity(PorosityParams(region="box", every_steps=10), sim)
    d.start(sim)
    phi, _, cut = d.porosity_now(sim)
    assert phi == pytest.approx(1 - math.pi / 4, abs=1e-12)
    if offset != (0.0, 0.0):
        assert cut > 0
    assert d.measured()["porosity.final"] == pytest.approx(1 - math.pi / 4, abs=1e-12)


def test_unknown_region_names_the_known_ones():
    sim = lattice_sim(SQUARE.tolist())
    with pytest.raises(ValueError, match=r"region 'vessel'.*known: box"):
        Porosity(PorosityParams(region="vessel"), sim)


def test_porosity_in_a_run():
    # 4 x 3 touching disks at rest (no gravity) in a 4 x 3 cell window: 1 - pi/4
    cell = 2 * R
    parts = [ball((i + 0.5) * cell, (j + 0.5) * cell) for i in range(4) for j in range(3)]
    win = [[0, 0], [4 * cell, 0], [4 * cell, 3 * cell], [0, 3 * cell]]
    raw = base(parts, diagnostics=[{"kind": "porosity", "region": win, "every_steps": 5}],
               duration=2e-4, gravity=[0.0, 0.0])
    sim = simulate(raw)
    d = sim.diagnostics[0]
    assert len(d.rows) == 1 + sim.n_steps // 5           # at the start, then every 5 steps
    assert d.measured()["porosity.final"] == pytest.approx(1 - math.pi / 4, abs=1e-12)
    assert "porosity" in d.report()[0]


def test_excluded_regions_leave_the_areas():
    # an 8 x 8 cell window with a 2 x 2 cell hole (both at arbitrary offsets on the lattice):
    # region area 60 cells, porosity still 1 - pi/4 exactly (periodic pattern)
    cell = 2 * R
    x0, y0 = 2.3 * cell, 2.55 * cell
    win = [[x0, y0], [x0 + 8 * cell, y0], [x0 + 8 * cell, y0 + 8 * cell], [x0, y0 + 8 * cell]]
    hx, hy = x0 + 3.1 * cell, y0 + 2.7 * cell
    hole = [[hx, hy], [hx + 2 * cell, hy], [hx + 2 * cell, hy + 2 * cell], [hx, hy + 2 * cell]]
    sim = lattice_sim(win)
    sim.regions["hole"] = np.array(hole)
    sim.regions["baffle"] = np.array([[hx, hy], [hx, hy + cell]])    # zero area: ignored
    d = Porosity(PorosityParams(region="box", exclude=["hole", "baffle"]), sim)
    assert d.region_area == pytest.approx(60 * cell * cell, rel=1e-12)
    assert d.porosity_now(sim)[0] == pytest.approx(1 - math.pi / 4, abs=1e-12)
    outside = [[0.0, 0.0], [cell, 0.0], [cell, cell]]
    with pytest.raises(ValueError, match=r"exclude\[0\].*must lie inside"):
        Porosity(PorosityParams(region="box", exclude=[outside]), sim)
    with pytest.raises(ValueError, match=r"exclude\[1\].*overlaps exclude\[0\]"):
        Porosity(PorosityParams(region="box", exclude=["hole", hole]), sim)


def test_hopper_vessel_minus_insert_is_the_fill_area():
    from granflow.studies.hopper import HopperGeometry

    geo = HopperGeometry()
    sim = lattice_sim(SQUARE.tolist())
    sim.regions = geo.regions()
    d = Porosity(PorosityParams(region="vessel", exclude=["insert", "baffle"]), sim)
    assert d.region_area == pytest.approx(geo.fill_area(), rel=1e-12)
    # the 12 x 12 lattice (0..0.12 m) lies in the vessel's vertical bottom section
    solid = 144 * math.pi * R * R
    assert d.porosity_now(sim)[0] == pytest.approx(1 - solid / geo.fill_area(), rel=1e-12)
