"""The ball-wall candidates found through the wall bins (granflow/engine/wall_bins.py) are
exactly those of testing every wall row against every particle (the nearest periodic copy's
distance below R + range + skin), in the same (particle, wall) order: random wall soups of
every kind, some straddling the periodic boundary, in open and periodic 2D and 3D domains."""
from __future__ import annotations

import numpy as np
import pytest

from granflow.engine import constants as K
from granflow.engine.bundles import search_bundles
from granflow.engine.wall_bins import find_wall_pairs_binned
from granflow.engine.walls import image_point, wall_normal

RANGE, SKIN = 0.0005, 0.001


def _walls(rng, dim, box, n):
    """(kinds, geometry rows) of n random walls of the dimension inside (and across) box."""
    kinds, rows = [], []
    span = box[1] - box[0]
    for k in range(n):
        g = np.zeros(12)
        p = rng.uniform(box[0] - 0.1 * span, box[1] + 0.1 * span)
        if dim == 2:
            kinds.append(K.WALL_SEGMENT)
            q = p + rng.normal(0.0, 0.05, 2)
            g[0:2], g[3:5] = p, q
        else:
            kind = [K.WALL_TRIANGLE] * 6 + [K.WALL_PLANE, K.WALL_CYLINDER, K.WALL_ANNULUS,
                                            K.WALL_CONE]
            kind = kind[k % len(kind)]
            kinds.append(kind)
            axis = rng.normal(size=3)
            axis /= np.linalg.norm(axis)
            if kind == K.WALL_TRIANGLE:
                g[0:3] = p
                g[3:6] = p + rng.normal(0.0, 0.04, 3)
                g[6:9] = p + rng.normal(0.0, 0.04, 3)
            elif kind == K.WALL_PLANE:
                g[0:3], g[3:6] = p, axis
            elif kind == K.WALL_CYLINDER:  # finite or infinite
                g[0:3], g[3:6], g[6] = p, axis, 0.03
                g[7] = 0.05 if k % 2 else np.inf
            elif kind == K.WALL_ANNULUS:
                g[0:3], g[3:6], g[6], g[7] = p, axis, 0.01, 0.04
            else:  # cone: radius 0.02 + 0.3 s for -0.05 <= s <= 0.05
                g[0:3], g[3:6], g[6], g[7], g[8], g[9] = p, axis, 0.02, 0.3, -0.05, 0.05
        rows.append(g)
    return np.array(kinds, np.int64), np.array(rows)


def _brute(P, W, f, iv):
    out = []
    dim = P.pos.shape[1]
    for i in range(len(P.rad)):
        if P.fix[i] & K.FIX_REMOVED:
            continue
        pz = P.pos[i, 2] if dim == 3 else 0.0
        for w in range(len(W.kind)):
            q = image_point(W.kind[w], W.geo, w, P.pos[i, 0], P.pos[i, 1], pz, f, iv)
            if wall_normal(W.kind[w], W.geo, w, *q)[3] < P.rad[i] + RANGE + SKIN:
                out.append((i, w))
    return out


@pytest.mark.parametrize("dim, periodic", [(2, ()), (2, (0,)), (3, ()), (3, (0, 1))])
def test_binned_wall_candidates_equal_testing_every_wall(dim, periodic):
    rng = np.random.default_rng(7 + dim + len(periodic))
    box = (np.zeros(dim), np.full(dim, 0.3))
    n = 400
    pos = rng.uniform(box[0], box[1], (n, dim))
    rad = rng.uniform(0.004, 0.006, n)
    fix = np.zeros(n, np.int64)
    fix[::37] = K.FIX_REMOVED  # removed particles have no candidates
    kind, geo = _walls(rng, dim, box, 300 if dim == 3 else 120)
    act = np.ones(len(kind), np.int64)
    act[5] = 0  # a removed wall neither
    P, W = search_bundles(pos, rad, kind, geo, fix=fix, act=act)
    f = np.zeros(K.N_F)
    iv = np.zeros(K.N_I, np.int64)
    f[K.F_RMAX], f[K.F_RANGE], f[K.F_SKIN] = rad.max(), RANGE, SKIN
    for a in periodic:
        iv[K.I_PER + a] = 1
        f[K.F_PLO + a], f[K.F_PHI + a] = 0.0, 0.3
    want = [(i, w) for i, w in _brute(P, W, f, iv) if W.act[w]]
    out_i = np.zeros(len(want) + 10, np.int64)
    out_w = np.zeros(len(want) + 10, np.int64)
    count = find_wall_pairs_binned(P, W, f, iv, out_i, out_w)
    assert len(want) > 50  # the soup is dense enough to test something
    assert count == len(want)
    assert list(zip(out_i[:count].tolist(), out_w[:count].tolist(), strict=True)) == want
    # a buffer too small: the count is still returned (the caller grows it)
    assert find_wall_pairs_binned(P, W, f, iv, out_i[:3], out_w[:3]) == len(want)
