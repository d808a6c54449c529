"""Arches over an outlet in a 2D packing, found in its contact network.

An arch is a chain of touching disks from one abutment (a wall, or a group of walls) to
another that holds the material above an opening. In a stalled bed every wall touching the bed
is linked to every other through the network, so the arch is taken as the **lowest** such
chain: among all chains of disks in contact that start at a disk touching abutment A and end at
a disk touching abutment B, the one whose disks' summed heights above the outlet line are
smallest (Dijkstra on the contact graph with node cost y - line_y; only disks above the line
and below ``line_y + search_height`` take part). The chain's

* ``span`` (m) is the distance between its two abutment contact points (for an arch between
  two vertical walls at the same height: the opening's width);
* ``height`` (m) is its highest disk centre above the line, ``base`` the lowest;
* ``supported`` is the fraction of its disks that rest on another disk outside the chain (a
  contact whose normal points down within 45 degrees of vertical): about 0 for a free arch
  over a void, near 1 for a chain through a bed that is held further down.

Lengths in m; ``particles`` are indices into the arrays given.
"""
from __future__ import annotations

import heapq
import math
from dataclasses import dataclass

import numpy as np

from granflow.analysis.contact_network import Network, WallSegments

__all__ = ["Arch", "find_arch"]


@dataclass(frozen=True)
class Arch:
    """The lowest chain between two abutments (see the module docstring)."""

    abutments: tuple[str, str]
    particles: np.ndarray         # disk indices along the chain, from A to B
    ends: np.ndarray              # (2, 2) contact points on abutment A and on abutment B (m)
    span: float                   # |ends[1] - ends[0]| (m)
    base: float                   # lowest disk centre above the line (m)
    height: float                 # highest disk centre above the line (m)
    supported: float              # fraction of the chain's disks resting on a disk below it

    def as_dict(self) -> dict:
        """Plain data (for checkpoints and HDF5 attributes)."""
        return {"abutments": list(self.abutments), "particles": self.particles.tolist(),
                "ends": self.ends.tolist(), "span": self.span, "base": self.base,
                "height": self.height, "supported": self.supported}


def find_arch(pos: np.ndarray, rad: np.ndarray, net: Network, walls: WallSegments,
              abutment_a, abutment_b, line_y: float, search_height: float | None = None,
              eligible: np.ndarray | None = None, names: tuple[str, str] | None = None
              ) -> Arch | None:
    """The lowest chain of disks in contact from a disk touching any wall of ``abutment_a`` (wall
    ids) to one touching ``abutment_b``; None when there is none. ``eligible`` (bool (N,)) drops
    disks that cannot take part (removed ones, say)."""
    pos = np.asarray(pos, float).reshape(-1, 2)
    rad = np.asarray(rad, float).reshape(-1)
    n = len(pos)
    ok = pos[:, 1] > line_y
    if search_height is not None:
        ok &= pos[:, 1] < line_y + search_height
    if eligible is not None:
        ok &= np.asarray(eligible, bool)
    seg_a, seg_b = set(walls.of(abutment_a).tolist()), set(walls.of(abutment_b).tolist())
    touch_a = _touching(net, seg_a, ok)
    touch_b = _touching(net, seg_b, ok)
    if not touch_a or not touch_b:
        return None
    cost = np.maximum(pos[:, 1] - line_y, 0.0) + 1e-6 * float(rad.max())
    adj: dict[int, list[int]] = {}
    keep = ok[net.i] & ok[net.j]
    for a, b in zip(net.i[keep].tolist(), net.j[keep].tolist(), strict=True):
        adj.setdefault(a, []).append(b)
        adj.setdefault(b, []).append(a)
    path = _lowest_path(touch_a, set(touch_b), adj, cost)
    if path is None:
        return None
    ends = np.array([touch_a[path[0]], touch_b[path[-1]]])
    chain = np.array(path, np.int64)
    y = pos[chain, 1] - line_y
    return Arch(tuple(names or (_label(abutment_a), _label(abutment_b))), chain, ends,
                float(np.hypot(*(ends[1] - ends[0]))), float(y.min()), float(y.max()),
                _supported(pos, net, chain, n))


def _label(ids) -> str:
    ids = [ids] if isinstance(ids, str) else list(ids)
    return "+".join(ids)


def _touching(net: Network, segments: set[int], ok: np.ndarray) -> dict[int, np.ndarray]:
    """Disk -> its contact point on the abutment (the lowest one if it touches several)."""
    out: dict[int, np.ndarray] = {}
    for k in range(len(net.wi)):
        d = int(net.wi[k])
        if int(net.ws[k]) in segments and ok[d]:
            p = net.wpoint[k]
            if d not in out or p[1] < out[d][1]:
                out[d] = p
    return out


def _lowest_path(sources: dict[int, np.ndarray], targets: set[int], adj: dict[int, list[int]],
                 cost: np.ndarray) -> list[int] | None:
    """Dijkstra from all sources at once; a path's cost is the sum of its disks' costs."""
    best: dict[int, float] = {}
    prev: dict[int, int] = {}
    heap = [(float(cost[s]), s) for s in sources]
    for c, s in heap:
        best[s] = c
    heapq.heapify(heap)
    while heap:
        c, u = heapq.heappop(heap)
        if c > best.get(u, math.inf):
            continue
        if u in targets:
            path = [u]
            while path[-1] in prev:
                path.append(prev[path[-1]])
            return path[::-1]
        for v in adj.get(u, ()):
            nc = c + float(cost[v])
            if nc < best.get(v, math.inf):
                best[v] = nc
                prev[v] = u
                heapq.heappush(heap, (nc, v))
    return None


def _supported(pos: np.ndarray, net: Network, chain: np.ndarray, n: int) -> float:
    """Fraction of the chain's disks with a contact to a disk outside the chain whose centre
    lies below, within 45 degrees of the vertical."""
    inside = np.zeros(n, bool)
    inside[chain] = True
    rests = np.zeros(n, bool)
    for upper, lower in ((net.i, net.j), (net.j, net.i)):
        d = pos[lower] - pos[upper]
        down = (d[:, 1] < 0) & (-d[:, 1] >= np.abs(d[:, 0]))
        sel = inside[upper] & ~inside[lower] & down
        rests[upper[sel]] = True
    return float(rests[chain].mean()) if len(chain) else 0.0
