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
(cap, NPF) the pair's force on i (D), lever-free torque part n x F_t (R), slot torque (R), and
half the overlap (for the contact-point lever arm).

``WallPairs``: i, w, act, hist, t0, t1, cf, wf (cap, 3) the wall's force on particle i (N) and
wt (cap, 3) its torque on i (N m; 2D: column 0, about z).

``Index``: the per-particle CSR index of the pair lists and the linked cells.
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
Index = namedtuple("Index", "istart jstart jlist wstart cell_head cell_next")
Tables = namedtuple("Tables", "coef wcoef mu wmu rng wrng pdc hist_init drvc drvfb link")
Scalars = namedtuple("Scalars", "f i en_acc en_last en_state ev")
