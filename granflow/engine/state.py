"""The engine's struct-of-arrays state and its growable contact buffers.

Particles: ``pos``/``vel`` (N, 2) in m and m/s, ``omg`` (N,) rad/s, ``rad`` m, ``mass`` kg,
``inertia`` kg m^2, ``mat`` material index, ``fix`` FIX_* bits. Walls are segments ``wa``-``wb``
(m) with velocity ``wvel`` (m/s, at the current half step); ``wfrc`` is the force the particles
exert on each segment at the last force evaluation (N), ``wf`` the force on the particle of each
ball-wall pair, ``drv_fb`` what each wall-driver row sees of its walls (FB_* columns).
Contact lists (``p_*`` ball-ball, ``q_*`` ball-wall) hold candidate pairs with per-contact
history ``*_hist`` (columns owned by the contact model), activity flag, creation time, last
time of positive normal force, stored forces and normal; ``s_*``/``r_*`` are same-sized
scratch buffers used by rebuilds.
"""
from __future__ import annotations

import numpy as np

from granflow.engine.layout import N_CF, N_E, N_ES, N_EV, N_FB, N_SIM_F, N_SIM_I

PAIR_FIELDS = ("i", "j", "sh", "act", "hist", "t0", "tf", "cf", "nrm")
WPAIR_FIELDS = ("i", "w", "act", "hist", "t0", "tf", "cf", "nrm")


def _pair_buffers(cap: int, width: int, with_shift: bool, n_cf: int, n_nrm: int
                  ) -> dict[str, np.ndarray]:
    b = {
        "i": np.zeros(cap, np.int64),
        "j" if with_shift else "w": np.zeros(cap, np.int64),
        "act": np.zeros(cap, np.int64),
        "hist": np.zeros((cap, width)),
        "t0": np.zeros(cap),
        "tf": np.zeros(cap),
        "cf": np.zeros((cap, n_cf)),
        "nrm": np.zeros((cap, n_nrm)),
    }
    if with_shift:
        b["sh"] = np.zeros((cap, 2))
    return b


def _grown(buf: dict[str, np.ndarray], cap: int) -> dict[str, np.ndarray]:
    out = {}
    for k, a in buf.items():
        new = np.zeros((cap, *a.shape[1:]), a.dtype)
        new[: len(a)] = a
        out[k] = new
    return out


class EngineState:
    """All arrays the kernel works on, in the order ``run_chunk`` takes them."""

    def __init__(self, n_particles: int, n_walls: int, history_width: int,
                 energy: bool = True, events: bool = True, n_driver_rows: int = 1):
        # stored forces and normals are only kept when energy bookkeeping or contact events
        # need them (zero-width columns otherwise: no memory, and the kernel never reads them)
        n_cf = N_CF if energy else 0
        n_nrm = 2 if energy or events else 0
        n = n_particles
        self.pos = np.zeros((n, 2))
        self.vel = np.zeros((n, 2))
        self.omg = np.zeros(n)
        self.frc = np.zeros((n, 2))
        self.trq = np.zeros(n)
        self.rad = np.zeros(n)
        self.mass = np.zeros(n)
        self.inertia = np.zeros(n)
        self.mat = np.zeros(n, np.int64)
        self.fix = np.zeros(n, np.int64)
        self.pos_ref = np.zeros((n, 2))
        self.vel_old = np.zeros((n, 2))
        self.omg_old = np.zeros(n)
        self.fdamp = np.zeros((n, 3))
        nw = n_walls
        self.wa = np.zeros((nw, 2))
        self.wb = np.zeros((nw, 2))
        self.wvel = np.zeros((nw, 2))
        self.wvel_old = np.zeros((nw, 2))
        self.wbase = np.zeros((nw, 2))
        self.wmat = np.zeros(nw, np.int64)
        self.wact = np.ones(nw, np.int64)
        self.wdrv_kind = -np.ones(nw, np.int64)
        self.wdrv_row = np.zeros(nw, np.int64)
        self.wt_remove = np.full(nw, np.inf)
        self.wdisp = np.zeros(nw)
        self.wfrc = np.zeros((nw, 2))
        self.drv_fb = np.zeros((max(1, n_driver_rows), N_FB))
        cap = max(64, 3 * n)
        self.pairs = _pair_buffers(cap, history_width, True, n_cf, n_nrm)
        self.spairs = _pair_buffers(cap, history_width, True, n_cf, n_nrm)
        wcap = max(16, n // 4)
        self.wpairs = _pair_buffers(wcap, history_width, False, n_cf, n_nrm)
        self.swpairs = _pair_buffers(wcap, history_width, False, n_cf, n_nrm)
        self.wf = np.zeros((wcap, 2))
        self.cell_head = np.zeros(max(64, 2 * n), np.int64)
        self.cell_next = np.zeros(n, np.int64)
        self.hist_init = np.zeros(history_width)
        self.pf = np.zeros((cap, 4))  # per pair: force on i (fx, fy), tangential force, rolling torque
        self.istart = np.zeros(n + 1, np.int64)
        self.jstart = np.zeros(n + 1, np.int64)
        self.jlist = np.zeros(cap, np.int64)
        self.wstart = np.zeros(n + 1, np.int64)
        self.events = np.zeros((max(256, 2 * cap) if events else 1, N_EV))
        self.sim_f = np.zeros(N_SIM_F)
        self.sim_i = np.zeros(N_SIM_I, np.int64)
        self.en_acc = np.zeros(N_E)
        self.en_last = np.zeros(N_E)
        self.en_state = np.zeros(N_ES)

    # -- growth (called when the kernel reports a buffer too small) -------------------------
    def grow_pairs(self, needed: int) -> None:
        cap = max(int(needed * 1.3) + 16, int(len(self.pairs["i"]) * 1.5))
        self.pairs = _grown(self.pairs, cap)
        self.spairs = _grown(self.spairs, cap)
        self.pf = np.zeros((cap, 4))
        self.jlist = np.zeros(cap, np.int64)

    def grow_wall_pairs(self, needed: int) -> None:
        cap = max(int(needed * 1.3) + 16, int(len(self.wpairs["i"]) * 1.5))
        self.wpairs = _grown(self.wpairs, cap)
        self.swpairs = _grown(self.swpairs, cap)
        self.wf = np.zeros((cap, 2))

    def grow_cells(self, needed: int) -> None:
        self.cell_head = np.zeros(int(needed * 1.3) + 16, np.int64)

    def grow_events(self, needed: int) -> None:
        self.events = np.zeros((max(int(needed * 1.5), 2 * len(self.events)), N_EV))

    def kernel_args(self, tables) -> tuple:
        p, s, q, r = self.pairs, self.spairs, self.wpairs, self.swpairs
        return (
            self.pos, self.vel, self.omg, self.frc, self.trq, self.rad, self.mass, self.inertia,
            self.mat, self.fix, self.pos_ref, self.vel_old, self.omg_old, self.fdamp,
            self.wa, self.wb, self.wvel, self.wvel_old, self.wbase, self.wmat, self.wact,
            self.wdrv_kind, self.wdrv_row, self.wt_remove, self.wdisp, self.wfrc, self.drv_fb,
            *(p[k] for k in PAIR_FIELDS), *(s[k] for k in PAIR_FIELDS),
            *(q[k] for k in WPAIR_FIELDS), *(r[k] for k in WPAIR_FIELDS),
            self.cell_head, self.cell_next, self.hist_init,
            self.pf, self.wf, self.istart, self.jstart, self.jlist, self.wstart,
            *tables,
            self.events, self.sim_f, self.sim_i, self.en_acc, self.en_last, self.en_state,
        )

    def nbytes(self) -> int:
        total = 0
        for v in self.__dict__.values():
            if isinstance(v, np.ndarray):
                total += v.nbytes
            elif isinstance(v, dict):
                total += sum(a.nbytes for a in v.values())
        return total
