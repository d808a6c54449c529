"""The state bundles the slot engine's cycle takes: named tuples of numpy arrays.

Instead of dozens of positional arrays, ``loop.run_chunk`` takes a handful of bundles whose
fields numba resolves by name at compile time (no cost at run time). D is the dimension (2 or
3), R the number of rotational components (1 in 2D: the spin about z; 3 in 3D).

``Particles``: pos (N, D) m, vel (N, D) m/s (half step), omg (N, R) rad/s, frc (N, D) N,
trq (N, R) N m, rad m, mass kg, inertia kg m^2, mat (material index), fix (FIX_* bits), pos_ref
(positions at the last rebuild), vel_old / omg_old (the previous half step, for the energy
pass), fdamp (N, D + R) particle-damping forces and moments.

``Walls``: kind (WALL_*), geo (nw, NGEO) the wall's geometry (see engine/walls.py), vel
(nw, 3) m/s, vel_old, base (the constant velocity), mat, act (1 while present), t_remove (s),
disp (distance moved since the last rebuild, m), frc (nw, 3) the particles' force on it (N),
drv the place of its driver in the fused cycle (-1: none), drow its row of Tables.drvc.

``Pairs`` (ball-ball candidates, sorted by (i, j)): i, j, sh (cap, D) the periodic shift of j,
act, hist (cap, width) the sub-models' history, t0 creation time, t1 (cap, 3) the contact's
tangent (3D; carried step to step), cf (cap, NCF) stored quantities for the energy pass, pf
(cap, NPF), the parallel cycle's force rows: row Index.jrow[k] holds pair k's force on i (D),
lever-free torque part n x F_t (R), slot torque (R), and half the overlap (for the
contact-point lever arm); zero while the pair does not touch.

``WallPairs``: i, w, act, hist, t0, t1, cf, wf (cap, 3) the wall's force on particle i (N) and
wt (cap, 3) its torque on i (N m; 2D: column 0, about z).

``Index``: the per-particle CSR index of the pair lists (istart, jstart, wstart; jrow[k] the
row of pair k among the pairs of its second particle j, jstart[j] <= jrow[k] < jstart[j + 1])
and the linked cells.
``Tables``: per material pair coefficients of all slots (coef, wcoef), friction (mu, wmu),
interaction ranges (rng, wrng), particle-damping coefficients, fresh history row, and the
wall drivers' packed parameters (drvc, a row per config entry), what a feedback driver
sees of its walls (drvfb, FB_* columns of engine/layout.py) and link, what the step loop
needs of the fused cycle: its functions' addresses and its flags (engine/loop.py; filled by
fuse.bind).
``Scalars``: f (float64 scalars, F_*), i (int64 scalars, I_*), the energy accumulators, and
ev, the contact events not yet drained (rows EV_* of engine/layout.py; one row when the
config records none).
"""
from __future__ import annotations

from collections import namedtuple

Particles = namedtuple("Particles", "pos vel omg frc trq rad mass inertia mat fix pos_ref "
                       "vel_old omg_old fdamp")
Walls = namedtuple("Walls", "kind geo vel vel_old base mat act t_remove disp frc drv drow")
Pairs = namedtuple("Pairs", "i j sh act hist t0 t1 cf pf")
WallPairs = namedtuple("WallPairs", "i w act hist t0 t1 cf wf wt")
Index = namedtuple("Index", "istart jstart jrow wstart cell_head cell_next")
Tables = namedtuple("Tables", "coef wcoef mu wmu rng wrng pdc hist_init drvc drvfb link")
Scalars = namedtuple("Scalars", "f i en_acc en_last en_state ev")


def search_bundles(pos, rad, kind, geo, fix=None, act=None):
    """Particles and Walls bundles holding just what the neighbour searches read (positions
    (N, D) m, radii m, fixity bits; wall kinds, geometry rows, presence), the other fields
    zero: for tests and benchmarks of the searches alone. The engine's own bundle types, so
    numba's cached search functions see no foreign type."""
    import numpy as np

    n, dim = pos.shape
    nr = 3 if dim == 3 else 1
    nw = len(kind)
    z = np.zeros
    P = Particles(pos=pos, vel=z((n, dim)), omg=z((n, nr)), frc=z((n, dim)), trq=z((n, nr)),
                  rad=rad, mass=np.ones(n), inertia=np.ones(n), mat=z(n, np.int64),
                  fix=z(n, np.int64) if fix is None else fix, pos_ref=pos.copy(),
                  vel_old=z((n, dim)), omg_old=z((n, nr)), fdamp=z((n, dim + nr)))
    W = Walls(kind=kind, geo=geo, vel=z((nw, 3)), vel_old=z((nw, 3)), base=z((nw, 3)),
              mat=z(nw, np.int64), act=np.ones(nw, np.int64) if act is None else act,
              t_remove=np.full(nw, np.inf), disp=z(nw), frc=z((nw, 3)),
              drv=np.full(nw, -1, np.int64), drow=z(nw, np.int64))
    return P, W
