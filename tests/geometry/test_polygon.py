"""Polygon helpers: areas, containment, distances and intersections against hand results."""
from __future__ import annotations

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from granflow.geometry import polygon

SQUARE = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
# an L shape (non-convex), counter-clockwise, area 3
ELL = np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [1.0, 1.0], [1.0, 2.0], [0.0, 2.0]])


def test_area_either_orientation_and_segment():
    assert polygon.area(SQUARE) == pytest.approx(1.0)
    assert polygon.area(SQUARE[::-1]) == pytest.approx(1.0)
    assert polygon.signed_area(SQUARE[::-1]) == pytest.approx(-1.0)
    assert polygon.area(ELL) == pytest.approx(3.0)
    assert polygon.area([[0, 0], [0, 1]]) == 0.0
    assert polygon.area([[0, 0], [2, 0], [0, 3]]) == pytest.approx(3.0)


def test_bad_shapes_rejected():
    with pytest.raises(ValueError, match="k >= 2"):
        polygon.as_polygon([[0.0, 0.0]])
    with pytest.raises(ValueError, match="finite"):
        polygon.as_polygon([[0.0, 0.0], [np.nan, 1.0], [1.0, 1.0]])


def test_contains_even_odd():
    pts = np.array([[0.5, 0.5], [1.5, 0.5], [1.5, 1.5], [0.5, 1.5], [-0.1, 0.5], [2.1, 0.5]])
    assert polygon.contains(ELL, pts).tolist() == [True, True, False, True, False, False]
    assert polygon.contains(SQUARE, [0.5, 0.5]).tolist() == [True]
    assert not polygon.contains([[0, 0], [0, 1]], [[0.0, 0.5]]).any()


def test_distance_to_boundary():
    pts = np.array([[0.5, 0.5], [0.5, 0.1], [2.0, 0.5], [2.0, 2.0], [1.5, 1.5]])
    d = polygon.distance_to_boundary(SQUARE, pts)
    assert d == pytest.approx([0.5, 0.1, 1.0, np.sqrt(2.0), np.sqrt(0.5)])
    # the reflex corner of the L
    assert polygon.distance_to_boundary(ELL, [[1.5, 1.5], [1.2, 1.3]]) == pytest.approx([0.5, 0.2])
    # a segment: distance to the segment only (no closing edge)
    seg = [[0.0, 0.0], [0.0, 1.0]]
    assert polygon.distance_to_boundary(seg, [[0.3, 0.5], [0.0, 1.5]]) == pytest.approx([0.3, 0.5])


def test_bounding_box():
    assert polygon.bounding_box(ELL) == (0.0, 0.0, 2.0, 2.0)


@pytest.mark.parametrize("q, expected", [
    (SQUARE + [0.5, 0.5], 0.25),                  # overlapping corners
    (SQUARE + [3.0, 0.0], 0.0),                   # disjoint
    (SQUARE * 0.5 + [0.25, 0.25], 0.25),          # nested
    (SQUARE + [1.0, 0.0], 0.0),                   # touching along an edge, outside
    (np.array([[0.0, 0.0], [0.5, 0.0], [0.5, 1.0], [0.0, 1.0]]), 0.5),   # shares three edges
    (SQUARE * 3 - 0.5, 1.0),                      # contains the square
])
def test_intersection_area_squares(q, expected):
    assert polygon.intersection_area(SQUARE, q) == pytest.approx(expected, abs=1e-12)
    assert polygon.intersection_area(q[::-1], SQUARE) == pytest.approx(expected, abs=1e-12)


def test_intersection_area_nonconvex():
    # the L against the square [0.5, 1.5]^2: pieces [0.5,1.5]x[0.5,1] plus [0.5,1]x[1,1.5]
    assert polygon.intersection_area(ELL, SQUARE + 0.5) == pytest.approx(0.5 + 0.25)
    # a half triangle sharing its vertical edge with the L's left side
    tri = np.array([[0.0, 0.2], [0.5, 0.2], [0.0, 0.8]])
    assert polygon.intersection_area(ELL, tri) == pytest.approx(polygon.area(tri))


def _monte_carlo(p, q, n=200_000, seed=1):
    rng = np.random.default_rng(seed)
    x0, y0, x1, y1 = polygon.bounding_box(p)
    pts = rng.uniform([x0, y0], [x1, y1], (n, 2))
    frac = np.mean(polygon.contains(p, pts) & polygon.contains(q, pts))
    return frac * (x1 - x0) * (y1 - y0)


def test_intersection_area_triangle_vs_monte_carlo():
    q = np.array([[0.3, -0.5], [2.5, 1.6], [-0.4, 1.7]])
    assert polygon.intersection_area(ELL, q) == pytest.approx(_monte_carlo(ELL, q), abs=0.02)


coord = st.floats(-2.0, 2.0, allow_nan=False)


@settings(max_examples=60, deadline=None)
@given(st.lists(st.tuples(coord, coord), min_size=30, max_size=30))
def test_numba_kernels_agree_with_numpy(pts):
    pts = np.array(pts)
    verts = np.ascontiguousarray(np.vstack([ELL, [[0.0, 0.0], [0.0, 1.0]]]))
    inside = polygon.contains(ELL, pts)
    dist = polygon.distance_to_boundary(ELL, pts)
    dseg = polygon.distance_to_boundary(verts[6:], pts)
    for (x, y), c, d, ds in zip(pts, inside, dist, dseg, strict=True):
        if d > 1e-9:       # on the boundary either answer is fine
            assert polygon.contains_nb(verts, 0, 6, x, y) == c
        assert polygon.distance_nb(verts, 0, 6, x, y) == pytest.approx(d, abs=1e-12)
        assert polygon.distance_nb(verts, 6, 8, x, y) == pytest.approx(ds, abs=1e-12)
        assert not polygon.contains_nb(verts, 6, 8, x, y)


def _clip_convex(subject, clip):
    """Sutherland-Hodgman: ``subject`` (any simple polygon) clipped by the convex
    counter-clockwise polygon ``clip``; exact for a convex subject."""
    out = [np.asarray(v, float) for v in subject]
    k = len(clip)
    for i in range(k):
        a, b = clip[i], clip[(i + 1) % k]

        def side(p, a=a, b=b):
            return (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0])

        pts, out = out, []
        for j, cur in enumerate(pts):
            prev = pts[j - 1]
            sc, sp = side(cur), side(prev)
            if sc >= 0:
                if sp < 0:
                    out.append(prev + (cur - prev) * sp / (sp - sc))
                out.append(cur)
            elif sp >= 0:
                out.append(prev + (cur - prev) * sp / (sp - sc))
        if not out:
            return 0.0
    return polygon.area(np.array(out)) if len(out) >= 3 else 0.0


@settings(max_examples=60, deadline=None)
@given(st.lists(st.tuples(coord, coord), min_size=3, max_size=3),
       st.floats(0.0, 2 * np.pi), st.floats(0.1, 3.0))
@example(tri=[(1.0, 0.0), (5e-324, 0.0), (5e-324, 1.0)], angle=0.0, size=0.25)  # subnormal x
@example(tri=[(0.0, -1e-05), (1.0, 1.0), (0.0, 0.0)], angle=0.0, size=2.0)  # thin: round-off
@example(tri=[(0.0, 0.0), (0.0, 1e-05), (1.0, 1.0)], angle=0.0, size=1.0)
def test_intersection_area_equals_convex_clipping_to_round_off(tri, angle, size):
    """shapely's intersection of a triangle with a rotated rectangle against an independent
    exact construction (both convex): equal to 1e-12 of the triangle's area, or to the
    round-off of an area computed from coordinates of size L (16 eps L^2: a thin triangle of
    area 5e-6 with unit coordinates differs by 3e-17, above 1e-12 of its area)."""
    tri = np.array(tri)
    if polygon.area(tri) < 1e-6:
        return
    c, s = np.cos(angle), np.sin(angle)
    rect = np.array([[-1.0, -0.5], [1.0, -0.5], [1.0, 0.5], [-1.0, 0.5]]) * size
    rect = rect @ np.array([[c, s], [-s, c]])
    expected = _clip_convex(tri, rect)
    extent = max(np.abs(tri).max(), np.abs(rect).max())
    tol = 1e-12 * polygon.area(tri) + 16 * np.finfo(float).eps * extent**2
    assert abs(polygon.intersection_area(tri, rect) - expected) <= tol
    assert abs(polygon.intersection_area(rect[::-1], tri[::-1]) - expected) <= tol


def test_intersection_area_refuses_a_polygon_with_crossing_edges():
    bow_tie = np.array([[0.0, 0.0], [1.0, 1.0], [1.0, 0.0], [0.0, 1.0]])
    with pytest.raises(ValueError, match="not simple"):
        polygon.intersection_area(bow_tie, SQUARE)
    assert polygon.intersection_area(np.array([[0.0, 0.0], [1.0, 1.0]]), SQUARE) == 0.0
