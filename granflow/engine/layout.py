"""Row layouts of the slot engine's feedback and event tables (the state's scalar and bit
constants are in engine/constants.py).

``Tables.drvfb`` has one row per wall driver that reads its walls' forces (``FB_*``);
``Scalars.ev`` one row per contact creation or deletion (``EV_*``), drained by Python.
"""

# wall-driver feedback row (drv_fb): what a feedback driver (e.g. a servo) sees of its walls
FB_FX = 0          # total force of the particles on the driver's walls, x (N)
FB_FY = 1          # ... y (N)
FB_LENGTH = 2      # total length of the driver's wall segments (m)
FB_CONTACTS = 3    # active particle contacts on the driver's walls
FB_FZ = 4          # ... z (N; 3D)
FB_AREA = 5        # total area of the driver's walls (m^2; 3D, inf for a plane; 0 in 2D)
N_FB = 6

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
