"""Particle generation: target porosity (checked independently of the generator's bookkeeping),
no overlaps before expansion, containment, reproducibility, Eq. 5.9 count, errors."""
from __future__ import annotations

import math
import re

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from pydantic import ValidationError

from granflow.geometry import (
    GenerateSpec,
    GenerationError,
    ListRadius,
    NormalRadius,
    generate,
    polygon,
)
from granflow.studies.hopper import HopperGeometry

UNIFORM = {"kind": "uniform", "lo": 0.004, "hi": 0.006}
SQUARE = [(0.0, 0.0), (0.2, 0.0), (0.2, 0.2), (0.0, 0.2)]


def thesis_spec(**kw):
    base = {"region": "vessel", "exclude": ["insert", "baffle"], "radius": UNIFORM,
            "porosity": 0.2, "material": "glass"}
    return GenerateSpec(**{**base, **kw})


@pytest.fixture(scope="module")
def hopper():
    return HopperGeometry()


@pytest.fixture(scope="module")
def thesis(hopper):
    return generate(thesis_spec(), hopper.regions())


def overlapping_pairs(x, y, r, chunk=512):
    """Brute force: number of pairs (i < j) with |ci - cj| < ri + rj."""
    n, bad = x.size, 0
    for s in range(0, n, chunk):
        e = min(s + chunk, n)
        d2 = (x[s:e, None] - x[None, :]) ** 2 + (y[s:e, None] - y[None, :]) ** 2
        lim = (r[s:e, None] + r[None, :]) ** 2
        upper = np.arange(s, e)[:, None] < np.arange(n)[None, :]
        bad += int(np.count_nonzero((d2 < lim) & upper))
    return bad


def test_thesis_porosity_independently(thesis):
    # the fill area from the hopper's own polygons, not from the generator
    vessel = np.array([(-0.15, 0.0), (-0.15, 0.10), (-0.525, 0.85), (-0.525, 1.25),
                       (0.525, 1.25), (0.525, 0.85), (0.15, 0.10), (0.15, 0.0)])
    insert = np.array([(-0.17, 0.47), (0.0, 0.60), (0.17, 0.47)])
    a = polygon.area(vessel) - polygon.area(insert)
    n = 1.0 - np.sum(math.pi * np.asarray(thesis.r_final) ** 2) / a
    assert abs(n - 0.2) < 0.005
    n0 = 1.0 - np.sum(math.pi * np.asarray(thesis.r_initial) ** 2) / a
    assert thesis.porosity_initial == pytest.approx(n0, abs=1e-12)
    assert thesis.multiplier == pytest.approx(math.sqrt(0.8 / (1.0 - n0)))
    np.testing.assert_allclose(thesis.r_final, thesis.multiplier * np.asarray(thesis.r_initial))


def test_thesis_default_count_is_eq_5_9(thesis):
    a = 0.4 * 1.05 + 0.5 * (1.05 - 0.30) * 0.75 + 0.30 * (0.75 + 0.10) - 0.5 * 0.34 * 0.13
    expected = int(a * (1 - 0.2) / (math.pi * 0.005 ** 2))
    assert thesis.count == expected == len(thesis.x)
    assert 9500 <= expected <= 9520
    assert thesis.area == pytest.approx(a, rel=1e-12)


def test_no_overlap_before_expansion(thesis):
    assert overlapping_pairs(np.asarray(thesis.x), np.asarray(thesis.y),
                             np.asarray(thesis.r_initial)) == 0


def test_initial_disks_inside_vessel_outside_insert_and_baffle(thesis, hopper):
    reg = hopper.regions()
    pts = np.column_stack([thesis.x, thesis.y])
    r = np.asarray(thesis.r_initial)
    assert polygon.contains(reg["vessel"], pts).all()
    assert np.all(polygon.distance_to_boundary(reg["vessel"], pts) >= r * (1 - 1e-12))
    assert not polygon.contains(reg["insert"], pts).any()
    assert np.all(polygon.distance_to_boundary(reg["insert"], pts) >= r * (1 - 1e-12))
    assert np.all(polygon.distance_to_boundary(reg["baffle"], pts) >= r * (1 - 1e-12))
    # the drawn radii, scaled by initial_scale
    assert np.all((r >= 0.004 / 1.5 * (1 - 1e-12)) & (r <= 0.006 / 1.5 * (1 + 1e-12)))


def test_spatial_order_and_particles(thesis):
    assert np.all(np.diff(thesis.y) >= 0)
    parts = thesis.particles()
    assert len(parts) == thesis.count
    assert parts[0] == {"x": thesis.x[0], "y": thesis.y[0], "radius": thesis.r_final[0],
                        "material": "glass"}
    s = thesis.summary()
    assert str(thesis.count) in s and "n0 =" in s and "M =" in s and "4-6 mm" in s


def test_reproducible_from_seed(hopper):
    spec = thesis_spec(region="vessel", count=800)
    a, b = generate(spec, hopper.regions()), generate(spec, hopper.regions())
    for name in ("x", "y", "r_initial", "r_final"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name))
    c = generate(spec.model_copy(update={"seed": 1}), hopper.regions())
    assert not np.array_equal(a.x, c.x)
    assert not np.array_equal(np.sort(a.r_initial), np.sort(c.r_initial))


def test_half_hopper_and_explicit_polygon():
    half = HopperGeometry(half=True)
    res = generate(thesis_spec(exclude=["insert"], count=600), half.regions())
    assert res.area == pytest.approx(0.5 * HopperGeometry().fill_area())
    assert np.all(np.asarray(res.x) - np.asarray(res.r_initial) >= -1e-12)
    assert abs(res.porosity - 0.2) < 1e-9
    sq = generate(thesis_spec(region=SQUARE, exclude=[], count=50), {})
    assert sq.area == pytest.approx(0.04)
    assert np.all((np.asarray(sq.x) > 0) & (np.asarray(sq.x) < 0.2))


def test_exclusion_partly_outside_counts_only_inside():
    ex = [(0.1, 0.1), (0.3, 0.1), (0.3, 0.3), (0.1, 0.3)]
    res = generate(thesis_spec(region=SQUARE, exclude=[ex], count=20), {})
    assert res.area == pytest.approx(0.04 - 0.01)
    pts = np.column_stack([res.x, res.y])
    assert not polygon.contains(ex, pts).any()


def test_overlapping_exclusions_rejected():
    a = [(0.02, 0.02), (0.1, 0.02), (0.1, 0.1), (0.02, 0.1)]
    b = [(0.05, 0.05), (0.15, 0.05), (0.15, 0.15), (0.05, 0.15)]
    with pytest.raises(GenerationError, match="overlap"):
        generate(thesis_spec(region=SQUARE, exclude=[a, b], count=5), {})


def test_unknown_region_lists_known_names(hopper):
    with pytest.raises(GenerationError, match=r"unknown region 'silo' \(known: baffle, insert, "
                       r"vessel\)"):
        generate(thesis_spec(region="silo"), hopper.regions())
    with pytest.raises(GenerationError, match=r"exclude\[1\]: unknown region 'lid'"):
        generate(thesis_spec(exclude=["insert", "lid"]), hopper.regions())


def test_impossible_request_raises():
    spec = thesis_spec(region=SQUARE, exclude=[], radius={"kind": "uniform", "lo": 0.01,
                       "hi": 0.01}, porosity=0.05, initial_scale=1.0, max_attempts=300)
    with pytest.raises(GenerationError) as err:
        generate(spec, {})
    msg = str(err.value)
    assert re_placed(msg, of=int(0.04 * 0.95 / (math.pi * 1e-4)))
    for hint in ("initial_scale", "fewer disks", "higher porosity", "300 attempts"):
        assert hint in msg


def re_placed(msg, of):
    m = re.search(r"placed (\d+) of (\d+) disks", msg)
    return m is not None and int(m.group(1)) < of == int(m.group(2))


def test_normal_distribution_bounds_and_mean():
    d = NormalRadius(kind="normal", mean=0.005, std=0.002, lo=0.004, hi=0.009)
    r = d.draw(np.random.default_rng(3), 200_000)
    assert r.size == 200_000 and r.min() >= 0.004 and r.max() <= 0.009
    assert d.mean_radius() == pytest.approx(r.mean(), abs=4 * r.std() / math.sqrt(r.size))
    assert d.mean_radius() > 0.005          # truncation cuts more below the mean than above
    res = generate(thesis_spec(region=SQUARE, exclude=[], radius=d.model_dump(), count=200), {})
    drawn = np.asarray(res.r_initial) * 1.5      # initial_scale 1/1.5
    assert drawn.min() >= 0.004 * (1 - 1e-12) and drawn.max() <= 0.009 * (1 + 1e-12)


def test_list_distribution_values():
    d = ListRadius(kind="list", values=[0.003, 0.005])
    r = d.draw(np.random.default_rng(0), 1000)
    assert set(r.tolist()) == {0.003, 0.005}
    assert d.mean_radius() == pytest.approx(0.004)
    cyc = ListRadius(kind="list", values=[0.003, 0.004, 0.005], cycle=True)
    assert cyc.draw(np.random.default_rng(0), 5).tolist() == [0.003, 0.004, 0.005, 0.003, 0.004]
    res = generate(thesis_spec(region=SQUARE, exclude=[], radius=d.model_dump(), count=100), {})
    drawn = np.round(np.asarray(res.r_initial) * 1.5, 12)
    assert set(drawn.tolist()) <= {0.003, 0.005}


def test_count_default_uses_the_distribution_mean():
    d = {"kind": "list", "values": [0.002, 0.004]}
    res = generate(thesis_spec(region=SQUARE, exclude=[], radius=d, porosity=0.3), {})
    assert res.count == int(0.04 * 0.7 / (math.pi * 0.003 ** 2))


value = st.one_of(st.sampled_from([math.nan, math.inf, -1.0, 0.0, 1.0, 2.0]),
                  st.floats(-0.01, 0.02, allow_nan=False))


@settings(max_examples=300, deadline=None)
@given(st.one_of(
    st.fixed_dictionaries({"kind": st.just("uniform")}, optional={"lo": value, "hi": value}),
    st.fixed_dictionaries({"kind": st.just("normal")},
                          optional={"mean": value, "std": value, "lo": value, "hi": value}),
    st.fixed_dictionaries({"kind": st.sampled_from(["list", "gamma"])},
                          optional={"values": st.lists(value, max_size=4),
                                    "cycle": st.booleans()})),
    st.fixed_dictionaries({}, optional={
        "porosity": value, "count": st.integers(-2, 5), "initial_scale": value,
        "seed": st.integers(-2, 3), "max_attempts": st.integers(-1, 3),
        "material": st.sampled_from(["", "glass"]),
        "region": st.sampled_from(["", "vessel", [(0, 0), (1, 1)], [(0, 0), (1, 1), (2, 2)],
                                   SQUARE]),
        "exclude": st.sampled_from([[], [""], [[(0, 0), (1, 0)]], ["insert"]])}))
def test_invalid_parameters_give_validation_errors(radius, kw):
    try:
        spec = GenerateSpec(**{"region": "vessel", "material": "glass", "porosity": 0.5,
                               "radius": radius, **kw})
    except ValidationError:
        return
    lo, hi = spec.radius.bounds()
    assert 0 < lo <= spec.radius.mean_radius() <= hi
    r = spec.radius.draw(np.random.default_rng(0), 50)
    assert r.min() >= lo and r.max() <= hi
    assert 0 < spec.porosity < 1 and 0 < spec.initial_scale <= 1 and spec.max_attempts > 0
