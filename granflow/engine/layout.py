"""Index constants of the engine's state arrays (numba freezes them into the kernel).

The engine keeps all state in struct-of-arrays numpy data; scalars that the kernel changes
live in two small arrays, ``sim_f`` (float64) and ``sim_i`` (int64), indexed by these names.
"""

# sim_f: float64 scalars
F_T = 0            # simulated time t (s), the time of the positions
F_DT = 1           # time step (s)
F_GX = 2           # gravity x (m/s^2)
F_GY = 3           # gravity y (m/s^2)
F_SKIN = 4         # Verlet skin (m)
F_PX_LO = 5        # periodic interval in x (used when I_PER_X)
F_PX_HI = 6
F_PY_LO = 7
F_PY_HI = 8
F_RANGE = 9        # largest interaction range beyond touching (m)
F_RMAX = 10        # largest particle radius (m)
F_STRAIN = 11      # elastic energy stored in contacts at the last force evaluation (J)
F_MU_ROLL = 12     # rolling-resistance coefficient mu_r (0: off)
F_SINK_Y = 13      # particles whose centre falls below this height are removed (-inf: never)
N_SIM_F = 14

# sim_i: int64 scalars
I_STEP = 0         # steps done
I_NPAIRS = 1       # ball-ball candidate pairs in the Verlet list
I_NWPAIRS = 2      # ball-wall candidate pairs
I_NEVENTS = 3      # contact events waiting in the event buffer
I_STATUS = 4       # why the last chunk stopped (STATUS_*)
I_NREBUILDS = 5    # neighbour-list rebuilds so far
I_PER_X = 6        # 1 if periodic in x
I_PER_Y = 7        # 1 if periodic in y
I_REBUILD = 8      # 1: rebuild the neighbour lists before the next force evaluation
I_LOST = 9         # active contacts that vanished from a rebuilt list (must stay 0)
I_NEEDED = 10      # capacity asked for when a buffer was too small
I_NCONTACTS = 11   # active ball-ball contacts at the last force evaluation
I_NWCONTACTS = 12  # active ball-wall contacts at the last force evaluation
I_RESORT_AT = 13   # > 0: stop (STATUS_RESORT) before the rebuild once I_NREBUILDS reaches it
N_SIM_I = 14

STATUS_DONE = 0
STATUS_GROW_PAIRS = 1
STATUS_GROW_WPAIRS = 2
STATUS_GROW_CELLS = 3
STATUS_EVENTS_FULL = 4
STATUS_BOX_TOO_SMALL = 5
STATUS_RESORT = 6  # time to re-sort particles by cell (at a rebuild, so runs stay deterministic)

# wall-driver feedback row (drv_fb): what a feedback driver (e.g. a servo) sees of its walls
FB_FX = 0          # total force of the particles on the driver's walls, x (N)
FB_FY = 1          # ... y (N)
FB_LENGTH = 2      # total length of the driver's wall segments (m)
FB_CONTACTS = 3    # active particle contacts on the driver's walls
FB_FZ = 4          # ... z (N; 3D)
FB_AREA = 5        # total area of the driver's walls (m^2; 3D, inf for a plane; 0 in 2D)
N_FB = 6

# particle fixity bits
FIX_VX = 1
FIX_VY = 2
FIX_SPIN = 4
FIX_REMOVED = 8    # fell below the sink: frozen, out of the neighbour search (all FIX_* set)
FIX_ALL = 15

# per-contact stored forces (for energy bookkeeping and output)
CF_FN = 0          # elastic normal force (N)
CF_FN_DAMP = 1     # normal dashpot force (N)
CF_FT = 2          # elastic tangential force (N)
CF_FT_DAMP = 3     # tangential dashpot force (N)
N_CF = 4

# contact events: one row per creation or deletion
EV_TYPE = 0        # 0 creation, 1 deletion
EV_KIND = 1        # 0 ball-ball, 1 ball-wall
EV_I = 2
EV_J = 3           # particle j, or wall segment index
EV_T = 4           # time (s)
EV_NX = 5          # unit normal (from j to i)
EV_NY = 6
EV_VIX = 7
EV_VIY = 8
EV_WI = 9
EV_VJX = 10
EV_VJY = 11
EV_WJ = 12
EV_T_FORCE = 13    # deletion: last time the total normal force was > 0 (s)
EV_T_CREATED = 14  # deletion: creation time of the contact (s)
EV_DELTA = 15      # overlap at the event (m; > 0 at creation, <= 0 at deletion, nan: removal)
# 3D (slot engine; zero in 2D rows): the normal's z, the velocities' z, the spins' x and y
# (EV_WI and EV_WJ are the z components, the only ones in 2D)
EV_NZ = 16
EV_VIZ = 17
EV_VJZ = 18
EV_WIX = 19
EV_WIY = 20
EV_WJX = 21
EV_WJY = 22
N_EV = 23

# energy terms: accumulated work (J); report acc - last/2 (time-centred), see engine/step.py
E_GRAVITY = 0      # work done by gravity
E_WALLS = 1        # work done by walls on particles
E_CONSTRAINT = 2   # work done by velocity constraints (fixed components)
E_DASHPOT = 3      # energy dissipated by contact dashpots
E_LOCAL = 4        # energy dissipated by particle (local) damping
E_SLIP = 5         # energy dissipated by friction slip (no time-centring needed)
N_E = 6
ES_KINETIC = 0     # kinetic energy at the force time, time-centred (J)
ES_STRAIN = 1      # elastic energy in contacts at the force time (J)
N_ES = 2
