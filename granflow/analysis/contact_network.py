"""The contact network of a 2D packing from geometry alone: which disks overlap each other and
which touch a wall segment, independent of the engine that made the packing.

Post-processing (arch detection, force-chain pictures) needs the contacts at one instant. The
two cycle engines keep their pair lists in different layouts and with a neighbour-search skin
(pairs listed that do not touch), so the network is found again here from positions, radii
and the wall segments: a pair is in contact when its overlap ``r_i + r_j - |x_i - x_j| > 0``,
a disk touches a segment when its centre is closer than its radius. Pairs come from scipy's
``cKDTree`` when scipy is installed, else from a numpy cell list (same result).

``state_walls(sim)`` is the one engine-dependent accessor: the wall segments present now, with
the wall id of each, from the engine's state. Lengths in m, forces in N.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["Network", "WallSegments", "contact_network", "overlapping_pairs", "state_walls",
           "wall_contacts"]


@dataclass(frozen=True)
class WallSegments:
    """2D wall segments: end points ``a``, ``b`` (S, 2) m and the wall id of each."""

    a: np.ndarray
    b: np.ndarray
    wall: tuple[str, ...]

    def of(self, ids) -> np.ndarray:
        """Indices of the segments that belong to any of the wall ids ``ids``."""
        ids = set(ids)
        return np.array([k for k, w in enumerate(self.wall) if w in ids], np.int64)


@dataclass(frozen=True)
class Network:
    """Contacts at one instant: disk pairs ``i < j`` with their ``overlap`` (m), and disk-wall
    contacts: disk ``wi``, segment ``ws``, the closest point ``wpoint`` (K, 2) on the segment
    and the ``woverlap`` (m)."""

    i: np.ndarray
    j: np.ndarray
    overlap: np.ndarray
    wi: np.ndarray
    ws: np.ndarray
    wpoint: np.ndarray
    woverlap: np.ndarray


def state_walls(sim) -> WallSegments:
    """The wall segments present now (removed walls left out) of a 2D run: the wall rows
    ``W.geo`` (a at columns 0:2, b at 3:5) with ``wall_ids``. Moving walls are where the
    engine has them at this instant."""
    st = sim.state
    if st.pos.shape[1] != 2:
        raise ValueError("state_walls: 2D runs only (3D walls are not segments)")
    W = st.W
    a, b, act, ids = W.geo[:, 0:2], W.geo[:, 3:5], W.act, sim.wall_ids
    keep = np.flatnonzero(np.asarray(act) != 0)
    return WallSegments(np.array(a[keep], float), np.array(b[keep], float),
                        tuple(ids[k] for k in keep))


def overlapping_pairs(pos: np.ndarray, rad: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(i, j, overlap) of every pair i < j of disks that overlap (overlap > 0, m)."""
    pos = np.asarray(pos, float).reshape(-1, 2)
    rad = np.asarray(rad, float).reshape(-1)
    n = len(pos)
    if n < 2:
        e = np.zeros(0, np.int64)
        return e, e, np.zeros(0)
    reach = 2.0 * float(rad.max())
    try:
        from scipy.spatial import cKDTree
    except ImportError:
        i, j = _cell_pairs(pos, reach)
    else:
        ij = cKDTree(pos).query_pairs(reach, output_type="ndarray")
        i, j = ij[:, 0].astype(np.int64), ij[:, 1].astype(np.int64)
    lo, hi = np.minimum(i, j), np.maximum(i, j)
    gap = rad[lo] + rad[hi] - np.hypot(*(pos[lo] - pos[hi]).T)
    keep = gap > 0
    order = np.lexsort((hi[keep], lo[keep]))
    return lo[keep][order], hi[keep][order], gap[keep][order]


def _cell_pairs(pos: np.ndarray, reach: float) -> tuple[np.ndarray, np.ndarray]:
    """Candidate pairs (each once) closer than ``reach``: disks binned into square cells of
    side ``reach``, every cell compared with itself and four of its neighbours."""
    cell = np.floor((pos - pos.min(axis=0)) / reach).astype(np.int64)
    ncol = int(cell[:, 0].max()) + 3
    key = (cell[:, 1] + 1) * ncol + cell[:, 0] + 1
    order = np.argsort(key, kind="stable")
    skey = key[order]
    out_i, out_j = [], []
    for dk in (0, 1, ncol - 1, ncol, ncol + 1):
        lo = np.searchsorted(skey, skey + dk, "left")
        hi = np.searchsorted(skey, skey + dk, "right")
        counts = hi - lo
        a = np.repeat(np.arange(len(skey)), counts)
        b = np.concatenate([np.arange(s, e) for s, e in zip(lo, hi, strict=True)]) if len(a) \
            else np.zeros(0, np.int64)
        if dk == 0:
            keep = b > a
            a, b = a[keep], b[keep]
        out_i.append(order[a])
        out_j.append(order[b])
    i, j = np.concatenate(out_i), np.concatenate(out_j)
    near = np.hypot(*(pos[i] - pos[j]).T) < reach
    return i[near], j[near]


def wall_contacts(pos: np.ndarray, rad: np.ndarray, walls: WallSegments):
    """(disk, segment, closest point (K, 2), overlap) of every disk that touches a segment
    (distance from its centre to the segment below its radius)."""
    pos = np.asarray(pos, float).reshape(-1, 2)
    rad = np.asarray(rad, float).reshape(-1)
    wi, ws, pts, ov = [], [], [], []
    for s in range(len(walls.a)):
        a, e = walls.a[s], walls.b[s] - walls.a[s]
        t = np.clip((pos - a) @ e / max(float(e @ e), 1e-300), 0.0, 1.0)
        p = a + t[:, None] * e
        gap = rad - np.hypot(*(pos - p).T)
        hit = np.flatnonzero(gap > 0)
        wi.append(hit)
        ws.append(np.full(len(hit), s, np.int64))
        pts.append(p[hit])
        ov.append(gap[hit])
    if not wi:
        return np.zeros(0, np.int64), np.zeros(0, np.int64), np.zeros((0, 2)), np.zeros(0)
    return (np.concatenate(wi).astype(np.int64), np.concatenate(ws), np.concatenate(pts),
            np.concatenate(ov))


def contact_network(pos: np.ndarray, rad: np.ndarray, walls: WallSegments) -> Network:
    """Disk-disk and disk-wall contacts of the packing (see the module docstring)."""
    i, j, ov = overlapping_pairs(pos, rad)
    wi, ws, wp, wov = wall_contacts(pos, rad, walls)
    return Network(i, j, ov, wi, ws, wp, wov)
