"""The slot engine's arrays (struct of arrays) and their growth; bundled for the cycle.

Shapes: D = 2 or 3 (dimension), R = 1 or 3 (rotational components). See engine/bundles.py
for what each array holds and its units.
"""
from __future__ import annotations

import numpy as np

from granflow.engine.bundles import Index, Pairs, Particles, Scalars, Tables, WallPairs, Walls
from granflow.engine.constants import N_CF_PAIR, N_CF_WALL, N_E, N_ES, N_F, N_GEO, N_I
from granflow.engine.layout import N_EV, N_FB
from granflow.engine.loop import N_LINK


def _pairs(cap: int, dim: int, width: int, n_cf: int, npf: int) -> Pairs:
    return Pairs(i=np.zeros(cap, np.int64), j=np.zeros(cap, np.int64), sh=np.zeros((cap, dim)),
                 act=np.zeros(cap, np.int64), hist=np.zeros((cap, width)), t0=np.zeros(cap),
                 t1=np.zeros((cap, 3)), cf=np.zeros((cap, n_cf)), pf=np.zeros((cap, npf)))


def _wpairs(cap: int, width: int, n_cf: int) -> WallPairs:
    return WallPairs(i=np.zeros(cap, np.int64), w=np.zeros(cap, np.int64),
                     act=np.zeros(cap, np.int64), hist=np.zeros((cap, width)), t0=np.zeros(cap),
                     t1=np.zeros((cap, 3)), cf=np.zeros((cap, n_cf)), wf=np.zeros((cap, 3)),
                     wt=np.zeros((cap, 3)))


def _grown(bundle, cap: int):
    fields = {}
    for name, a in zip(bundle._fields, bundle, strict=True):
        new = np.zeros((cap, *a.shape[1:]), a.dtype)
        new[: len(a)] = a
        fields[name] = new
    return type(bundle)(**fields)


# 2D segment end points a and b in a wall's geometry row, and the active flag
_SEGMENT_VIEWS = {"wa": slice(0, 2), "wb": slice(3, 5), "wact": None}


class SlotState:
    """Every array the fused cycle works on, grouped into the bundles it takes."""

    def __init__(self, n: int, n_walls: int, dim: int, width: int, energy: bool, n_mat: int,
                 coef_width: int, n_pdamp_cols: int = 1, events: bool = False,
                 forces: bool = False):
        self.dim = dim
        self.nr = nr = 1 if dim == 2 else 3
        self.width = width
        self.npf = 0  # pair force rows: the fused cycle's width is set by set_pair_force_width
        self.n_cf = (N_CF_PAIR, N_CF_WALL) if energy or events or forces else (0, 0)
        self.P = Particles(
            pos=np.zeros((n, dim)), vel=np.zeros((n, dim)), omg=np.zeros((n, nr)),
            frc=np.zeros((n, dim)), trq=np.zeros((n, nr)), rad=np.zeros(n), mass=np.zeros(n),
            inertia=np.zeros(n), mat=np.zeros(n, np.int64), fix=np.zeros(n, np.int64),
            pos_ref=np.zeros((n, dim)), vel_old=np.zeros((n, dim)), omg_old=np.zeros((n, nr)),
            fdamp=np.zeros((n, dim + nr)))
        nw = max(n_walls, 0)
        self.W = Walls(kind=np.zeros(nw, np.int64), geo=np.zeros((nw, N_GEO)),
                       vel=np.zeros((nw, 3)), vel_old=np.zeros((nw, 3)), base=np.zeros((nw, 3)),
                       mat=np.zeros(nw, np.int64), act=np.ones(nw, np.int64),
                       t_remove=np.full(nw, np.inf), disp=np.zeros(nw), frc=np.zeros((nw, 3)),
                       drv=np.full(nw, -1, np.int64), drow=np.zeros(nw, np.int64))
        cap = max(64, (7 if dim == 3 else 3) * n)
        self.pairs = _pairs(cap, dim, width, self.n_cf[0], self.npf)
        self.spairs = _pairs(cap, dim, width, self.n_cf[0], self.npf)
        wcap = max(16, n // 4)
        self.wpairs = _wpairs(wcap, width, self.n_cf[1])
        self.swpairs = _wpairs(wcap, width, self.n_cf[1])
        self.idx = Index(istart=np.zeros(n + 1, np.int64), jstart=np.zeros(n + 1, np.int64),
                         jrow=np.zeros(cap, np.int64), wstart=np.zeros(n + 1, np.int64),
                         cell_head=np.zeros(max(64, 2 * n), np.int64),
                         cell_next=np.zeros(n, np.int64))
        self.tab = Tables(coef=np.zeros((n_mat, n_mat, coef_width)),
                          wcoef=np.zeros((n_mat, n_mat, coef_width)),
                          mu=np.zeros((n_mat, n_mat)), wmu=np.zeros((n_mat, n_mat)),
                          rng=np.zeros((n_mat, n_mat)), wrng=np.zeros((n_mat, n_mat)),
                          pdc=np.zeros((1, 1)), hist_init=np.zeros(width),
                          drvc=np.zeros((1, 1)), drvfb=np.zeros((1, N_FB)),
                          link=np.zeros(N_LINK, np.int64))
        self.pdc = np.zeros((2, max(1, n_pdamp_cols)))
        self.S = Scalars(f=np.zeros(N_F), i=np.zeros(N_I, np.int64), en_acc=np.zeros(N_E),
                         en_last=np.zeros(N_E), en_state=np.zeros(N_ES),
                         ev=np.zeros((max(256, 2 * cap) if events else 1, N_EV)))

    # convenient names (the same arrays as in the bundles; sim_f / sim_i: the scalars, with
    # the names older code and diagnostics use)
    def __getattr__(self, name):
        if name in ("sim_f", "sim_i"):
            return getattr(self.__dict__["S"], name[-1])
        if name in _SEGMENT_VIEWS:  # 2D walls as segments wa, wb, wact (views of W.geo, W.act)
            W = self.__dict__["W"]
            return W.act if name == "wact" else W.geo[:, _SEGMENT_VIEWS[name]]
        for bundle in ("P", "W"):
            b = self.__dict__.get(bundle)
            if b is not None and name in b._fields:
                return getattr(b, name)
        raise AttributeError(name)

    def args(self) -> tuple:
        return (self.P, self.W, self.pairs, self.spairs, self.wpairs, self.swpairs, self.idx,
                self.tab, self.pdc, self.S)

    def grow_pairs(self, needed: int) -> None:
        cap = max(int(needed * 1.3) + 16, int(len(self.pairs.i) * 1.5))
        self.pairs = _grown(self.pairs, cap)
        self.spairs = _grown(self.spairs, cap)
        self.idx = self.idx._replace(jrow=np.zeros(cap, np.int64))

    def grow_wall_pairs(self, needed: int) -> None:
        cap = max(int(needed * 1.3) + 16, int(len(self.wpairs.i) * 1.5))
        self.wpairs = _grown(self.wpairs, cap)
        self.swpairs = _grown(self.swpairs, cap)

    def grow_cells(self, needed: int) -> None:
        self.idx = self.idx._replace(cell_head=np.zeros(int(needed * 1.3) + 16, np.int64))

    def set_pair_force_width(self, npf: int) -> None:
        """Give ``pairs.pf`` (and the spare list's) ``npf`` columns (fuse.pair_force_width):
        the rows are written before they are read in every step, so nothing is kept."""
        self.npf = npf
        for name in ("pairs", "spairs"):
            b = getattr(self, name)
            if b.pf.shape[1] != npf:
                setattr(self, name, b._replace(pf=np.zeros((len(b.i), npf))))

    def grow_events(self, needed: int) -> None:
        """A larger event buffer (call when it is empty: drained)."""
        ev = np.zeros((max(int(needed * 1.5), 2 * len(self.S.ev)), N_EV))
        self.S = self.S._replace(ev=ev)

    def nbytes(self) -> int:
        total = 0
        for b in (self.P, self.W, self.pairs, self.spairs, self.wpairs, self.swpairs, self.idx,
                  self.tab, self.S):
            total += sum(a.nbytes for a in b)
        return total
