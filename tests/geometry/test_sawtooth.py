"""Sawtooth walls (granflow.geometry.sawtooth): the triangles tile the periodic cell without
gaps or overlaps, their faces have the stated slope and height, shared edges are shared
exactly (so the engine merges contacts across them), and bad sizes are refused by name."""
from __future__ import annotations

import math

import numpy as np
import pytest

from granflow.geometry.sawtooth import sawtooth_triangles

LX, LY, PITCH, H = 6e-3, 5e-3, 2e-3, 1e-3


def _cross(t):
    return np.cross(t[:, 1] - t[:, 0], t[:, 2] - t[:, 0])


@pytest.mark.parametrize("facing", [1, -1])
def test_sawtooth_tiles_the_cell(facing):
    crest = 0.004
    tri = sawtooth_triangles(LX, LY, PITCH, H, crest, facing, max_piece=2e-3, shift_x=0.5e-3)
    # 3 teeth x 2 faces x 3 pieces along y (5 mm in pieces of at most 2 mm) x 2 triangles
    assert tri.shape == (3 * 2 * 3 * 2, 3, 3)
    # the projections onto the x-y plane cover the cell's area once
    proj = 0.5 * np.abs(_cross(tri)[:, 2]).sum()
    assert proj == pytest.approx(LX * LY, rel=1e-12)
    # the true area is the projected one over cos(slope), slope atan(2 H / pitch)
    area = 0.5 * np.linalg.norm(_cross(tri), axis=1).sum()
    assert area == pytest.approx(LX * LY / math.cos(math.atan(2 * H / PITCH)), rel=1e-12)
    z = tri[:, :, 2]
    assert z.max() == pytest.approx(max(crest, crest - facing * H))
    assert z.min() == pytest.approx(min(crest, crest - facing * H))
    # the first vertex is on a crest (the shear_cell diagnostic's reference point)
    assert tri[0, 0, 2] == crest and tri[0, 0, 0] == pytest.approx(0.5e-3)
    # no piece is longer than max_piece along y, nor than half a pitch along x
    assert np.ptp(tri[:, :, 1], axis=1).max() <= 2e-3 + 1e-15
    assert np.ptp(tri[:, :, 0], axis=1).max() == pytest.approx(0.5 * PITCH)


def test_sawtooth_triangles_share_their_edges():
    tri = sawtooth_triangles(LX, LY, PITCH, H, 0.0, 1, max_piece=2e-3)
    edges: dict[tuple, int] = {}
    for t in tri:
        for a, b in ((0, 1), (1, 2), (2, 0)):
            key = tuple(sorted((tuple(np.round(t[a], 12)), tuple(np.round(t[b], 12)))))
            edges[key] = edges.get(key, 0) + 1
    # inside the cell every edge belongs to two triangles; the ones on the cell's boundary
    # (x = 0 or LX, y = 0 or LY) to one, their partner being the periodic copy
    def on_boundary(e):
        (x0, y0, _), (x1, y1, _) = e
        return ((x0 == x1 and x0 in (0.0, round(LX, 12)))
                or (y0 == y1 and y0 in (0.0, round(LY, 12))))
    assert all(n == 2 for e, n in edges.items() if not on_boundary(e))
    assert all(n == 1 for e, n in edges.items() if on_boundary(e))


@pytest.mark.parametrize("kw, match", [
    ({"pitch": 2.5e-3}, "whole number of teeth"),
    ({"height": 0.0}, "height must be"),
    ({"max_piece": math.inf}, "max_piece must be"),
    ({"facing": 0}, "facing must be"),
])
def test_sawtooth_refuses_bad_sizes(kw, match):
    args = {"length_x": LX, "length_y": LY, "pitch": PITCH, "height": H, "crest_z": 0.0,
            "facing": 1, "max_piece": 2e-3, **kw}
    with pytest.raises(ValueError, match=match):
        sawtooth_triangles(**args)
