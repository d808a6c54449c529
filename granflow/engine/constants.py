"""Index constants of the slot engine's scalars and stored columns (numba freezes them).

Vectors have D = 2 or 3 components; rotations R = 1 (2D, about z) or 3. Periodic intervals
and gravity always have three entries (z unused in 2D).
"""

# Scalars.f: float64 scalars
F_T = 0            # time of the positions (s)
F_DT = 1           # time step (s)
F_GX = 2           # gravity (m/s^2), three components
F_GY = 3
F_GZ = 4
F_SKIN = 5         # Verlet skin (m)
F_PLO = 6          # periodic intervals: lower bounds x, y, z (6, 7, 8), upper (9, 10, 11)
F_PHI = 9
F_RANGE = 12       # largest interaction range beyond touching (m)
F_RMAX = 13        # largest radius (m)
F_STRAIN = 14      # elastic energy stored in contacts at the last force evaluation (J)
F_SINK = 15        # particles below this height (last axis) are removed (-inf: never)
N_F = 16

# Scalars.i: int64 scalars
I_STEP = 0
I_NPAIRS = 1
I_NWPAIRS = 2
I_STATUS = 3
I_NREBUILDS = 4
I_PER = 5          # periodic flags x, y, z (5, 6, 7)
I_REBUILD = 8
I_LOST = 9
I_NEEDED = 10
I_NCONTACTS = 11
I_NWCONTACTS = 12
I_RESORT_AT = 13
I_NEVENTS = 14     # contact events in Scalars.ev not yet drained
N_I = 15

STATUS_DONE = 0
STATUS_GROW_PAIRS = 1
STATUS_GROW_WPAIRS = 2
STATUS_GROW_CELLS = 3
STATUS_EVENTS_FULL = 4  # Scalars.ev may not hold this step's events: drain or grow it
STATUS_BOX_TOO_SMALL = 5
STATUS_RESORT = 6

# fixity bits (velocity components held; spin: all rotational components)
FIX_VX = 1
FIX_VY = 2
FIX_VZ = 16
FIX_SPIN = 4
FIX_REMOVED = 8
FIX_ALL = 31

# Pairs.cf (stored when energy bookkeeping or contact events are on): normal (3), dashpot
# force on i (3, global), lever arms of i and j (m), the last time the total normal force was
# positive (s, for the contact events), the total contact force on i (3, N: stored when a
# diagnostic asks for contact forces); WallPairs.cf: normal (3), dashpot force (3), lever of
# i, -, the total force on i (3), and that time (s). The ball-wall force is also in
# WallPairs.wf, always.
CF_N = 0
CF_FD = 3
CF_LI = 6
CF_LJ = 7
CF_FTOT = 8
CF_TF_PAIR = 8
CF_TF_WALL = 11
CF_F = 9
N_CF_PAIR = 12
N_CF_WALL = 12

# energy accumulators (J): works reported time-centred (acc - last/2), as in engine/step.py
E_GRAVITY = 0
E_WALLS = 1
E_CONSTRAINT = 2
E_DASHPOT = 3
E_LOCAL = 4
E_SLIP = 5         # friction, plastic rolling and twisting (step increments)
E_NORMAL = 6       # normal-law dissipation: hysteresis, plasticity (step increments)
E_SLOT_DAMP = 7    # viscous terms inside rolling / twisting slots (step increments)
N_E = 8
ES_KINETIC = 0
ES_STRAIN = 1
N_ES = 2

# wall kinds (Walls.geo columns in engine/walls.py)
WALL_SEGMENT = 0   # 2D: a (0, 1), b (3, 4)
WALL_PLANE = 1     # point (0:3), unit normal (3:6): one-sided, particles on the normal's side
WALL_TRIANGLE = 2  # vertices (0:3), (3:6), (6:9): two-sided
WALL_CYLINDER = 3  # axis point (0:3), unit axis (3:6), radius 6, half length 7 (inf: infinite)
WALL_ANNULUS = 4   # centre (0:3), unit normal (3:6), inner radius 6, outer radius 7
WALL_CONE = 5      # apex-side point (0:3), unit axis (3:6), radius at point 6, radius slope 7
                   # (dr/ds along the axis), axial extent [8, 9]
N_GEO = 12
