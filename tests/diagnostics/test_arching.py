"""The arch finder and the contact network on hand-built packings (no simulation)."""
from __future__ import annotations

import math

import numpy as np
import pytest

from granflow.analysis import contact_network as cn
from granflow.analysis.arches import find_arch

R = 0.015      # m, disk radius
HALF = 0.15    # m, half the opening between the walls


def _walls():
    """Two vertical walls x = -HALF and x = +HALF from y = 0 to 0.6 m."""
    a = np.array([[-HALF, 0.6], [HALF, 0.0]])
    b = np.array([[-HALF, 0.0], [HALF, 0.6]])
    return cn.WallSegments(a, b, ("left", "right"))


def _arch(y0: float):
    """Disk centres on a half circle over the opening, each disk overlapping the next by
    about 1 % of the radius, the end disks touching the walls at height y0."""
    rc = HALF - 0.999 * R
    n = math.ceil(math.pi / (2 * math.asin(0.99 * R / rc))) + 1
    ang = np.linspace(math.pi, 0.0, n)
    return np.stack([rc * np.cos(ang), y0 + rc * np.sin(ang)], axis=1)


def _packing():
    """An arch (disks 0..k-1) at y0 = 0.1 m, a straight chain across the opening higher up
    (touching both walls), a few disks resting on the arch's crown, and loose disks falling
    below it (touching nothing)."""
    arch = _arch(0.10)
    k = len(arch)
    xs = np.arange(-HALF + 0.999 * R, HALF - 0.999 * R + 1e-9, 1.98 * R)
    xs = np.linspace(-HALF + 0.999 * R, HALF - 0.999 * R, len(xs) + 1)
    row = np.stack([xs, np.full(len(xs), 0.45)], axis=1)
    crown = arch[k // 2] + np.array([[0.0, 1.98 * R], [1.98 * R * 0.8, 1.98 * R * 0.6 + 0.03]])
    loose = np.array([[0.0, 0.04], [0.06, 0.03], [-0.08, 0.05]])
    pos = np.concatenate([arch, row, crown, loose])
    return pos, np.full(len(pos), R), k


def test_hand_built_arch_is_found_with_its_span():
    pos, rad, k = _packing()
    walls = _walls()
    net = cn.contact_network(pos, rad, walls)
    arch = find_arch(pos, rad, net, walls, ["left"], ["right"], line_y=0.0)
    assert arch is not None
    assert arch.particles.tolist() == list(range(k))  # the lowest chain: the arch, in order
    # its ends touch the walls at y0 = 0.1 m: the span is the opening's width
    assert arch.span == pytest.approx(2 * HALF, abs=1e-9)
    np.testing.assert_allclose(arch.ends, [[-HALF, 0.10], [HALF, 0.10]], atol=1e-9)
    assert arch.base == pytest.approx(0.10, abs=1e-9)
    assert arch.height == pytest.approx(pos[:k, 1].max(), rel=1e-12)  # its highest disk
    assert arch.height > 0.10 + HALF - 2 * R
    assert arch.supported == 0.0  # nothing under a free arch


def test_no_arch_without_a_chain_between_the_abutments():
    pos, rad, k = _packing()
    walls = _walls()
    gap = pos.copy()
    gap[k // 2, 0] += 3 * R  # break the arch at its crown
    keep = np.ones(len(pos), bool)
    keep[k:] = False  # and leave out the higher chain
    net = cn.contact_network(gap, rad, walls)
    assert find_arch(gap, rad, net, walls, ["left"], ["right"], 0.0, eligible=keep) is None
    # the higher chain alone is found when the search reaches it, and not below it
    arch = find_arch(gap, rad, net, walls, ["left"], ["right"], 0.0)
    assert arch is not None and arch.base == pytest.approx(0.45)
    assert find_arch(gap, rad, net, walls, ["left"], ["right"], 0.0, search_height=0.4) is None


def test_arch_resting_on_a_bed_is_marked_supported():
    pos, rad, k = _packing()
    walls = _walls()
    bed = pos[:k] - np.array([0.0, 1.98 * R])  # a second arch right under the first
    both = np.concatenate([pos[:k], bed])
    net = cn.contact_network(both, np.full(len(both), R), walls)
    top = find_arch(both, np.full(len(both), R), net, walls, ["left"], ["right"], 0.0,
                    eligible=np.arange(len(both)) < k)
    assert top is not None and top.supported > 0.8


def test_cell_list_pairs_equal_the_kd_tree_pairs():
    rng = np.random.default_rng(3)
    pos = rng.uniform(0, 0.5, (600, 2))
    rad = rng.uniform(0.008, 0.02, 600)
    want = cn.overlapping_pairs(pos, rad)
    i, j = cn._cell_pairs(pos, 2 * rad.max())
    lo, hi = np.minimum(i, j), np.maximum(i, j)
    gap = rad[lo] + rad[hi] - np.hypot(*(pos[lo] - pos[hi]).T)
    got = sorted(zip(lo[gap > 0].tolist(), hi[gap > 0].tolist(), strict=True))
    assert got == sorted(zip(want[0].tolist(), want[1].tolist(), strict=True))
    assert len(got) > 100
    # brute force, for the count
    d = np.hypot(*(pos[:, None, :] - pos[None, :, :]).transpose(2, 0, 1))
    assert len(got) == int(np.triu(d < rad[:, None] + rad[None, :], 1).sum())


def test_wall_contacts_closest_points_and_overlaps():
    walls = _walls()
    pos = np.array([[-HALF + 0.5 * R, 0.2], [0.0, 0.2], [HALF - 0.9 * R, 0.3]])
    wi, ws, pts, ov = cn.wall_contacts(pos, np.full(3, R), walls)
    assert wi.tolist() == [0, 2] and ws.tolist() == [0, 1]
    np.testing.assert_allclose(pts, [[-HALF, 0.2], [HALF, 0.3]])
    np.testing.assert_allclose(ov, [0.5 * R, 0.1 * R])


def _slab_run(f0: float, kc: float):
    """Three hexagonal rows of disks (10, 9, 10) bridging two vertical walls 0.3 m apart, the
    bottom row's centres at y = 0.1 m, under gravity, for 0.3 s (Luding law, local damping),
    on the slot engine (the short form translated to slots)."""
    from granflow.config import validate
    from granflow.engine.slot_simulation import SlotSimulation

    r = 0.01501  # the rows of 10 overlap each other and the walls by 0.02 mm
    parts = []
    for row, y in enumerate((0.1, 0.1 + 0.0259, 0.1 + 2 * 0.0259)):
        xs = np.arange(9 if row == 1 else 10) * 0.03 - (0.12 if row == 1 else 0.135)
        parts += [{"x": float(x), "y": y, "radius": r, "material": "powder"} for x in xs]
    mat = {"friction": 0.5, "k1": 1e6, "k2": 2e6, "kc": kc, "ks": 1e6}
    raw = {"gravity": [0.0, -9.81],
           "materials": {"powder": {"density": 723.25, **mat}, "wall": dict(mat)},
           "particles": parts,
           "walls": [{"id": "left", "points": [[-HALF, 0.6], [-HALF, -0.2]], "material": "wall"},
                     {"id": "right", "points": [[HALF, -0.2], [HALF, 0.6]], "material": "wall"}],
           "contact_model": {"kind": "luding", "f0": f0},
           "damping": [{"kind": "local", "alpha": 0.7}],
           "integration": {"dt": 1e-5, "duration": 0.3},
           "diagnostics": [{"kind": "arching", "line_y": 0.0, "every": 5e-3,
                            "rate_threshold": 10.0, "window": 0.05,
                            "abutments": [["left", "right"]]}]}
    sim = SlotSimulation(validate(raw))  # the short form, translated to slots
    sim.run()
    return sim.diagnostics[0].measured(), sim.diagnostics[0], len(parts)


def test_cohesive_slab_is_an_arch_and_without_cohesion_it_falls():
    """With Bo = f0 / (m g) = 50 the slab hangs on the walls: the outlet below is blocked from
    the first window on and the arch is the bottom row, spanning the 0.3 m between the walls;
    without cohesion it falls through and nothing arches."""
    m, diag, n = _slab_run(f0=5.0, kc=1e5)  # m g = 0.1 N
    assert m["arching.arched"] == 1 and m["arching.blocked_at_end"] == 1
    assert m["arching.discharged"] == 0
    arch = diag.arches[0]["arch"]
    assert sorted(arch["particles"]) == list(range(10))  # the bottom row
    assert m["arching.span"] == pytest.approx(2 * HALF, abs=1e-3)
    assert m["arching.supported"] == 0.0
    assert m["arching.t_first_arch"] == 0.0
    m, diag, n = _slab_run(f0=0.0, kc=0.0)
    # it falls (slowed by the local damping, which takes 70 % of a free fall's acceleration):
    # by 0.3 s the bottom row at least is through
    assert m["arching.arched"] == 0 and 10 <= m["arching.discharged"] <= n
