"""Contact creation/deletion records written by the kernel into a preallocated buffer.

One row per event, columns EV_* of engine/layout.py: type (0 creation, 1 deletion), kind (0
ball-ball, 1 ball-wall), i, j (particle j or wall row), time (s), the unit normal (from j to i),
both bodies' velocities (m/s) and spins (rad/s; a wall's spin is 0), at deletion the last time
the total normal force was positive and the creation time (s), and the overlap (m; nan: the
contact ended because its wall was removed). ``record_slot`` writes them in 2D and 3D
(3-vectors; 2D rows have zero z components and the spin about z in EV_WI / EV_WJ).
"""
from __future__ import annotations

from numba import njit

from granflow.engine import constants as K
from granflow.engine.layout import (
    EV_DELTA,
    EV_I,
    EV_J,
    EV_KIND,
    EV_NX,
    EV_NY,
    EV_NZ,
    EV_T,
    EV_T_CREATED,
    EV_T_FORCE,
    EV_TYPE,
    EV_VIX,
    EV_VIY,
    EV_VIZ,
    EV_VJX,
    EV_VJY,
    EV_VJZ,
    EV_WI,
    EV_WIX,
    EV_WIY,
    EV_WJ,
    EV_WJX,
    EV_WJY,
)


@njit(cache=True, error_model="numpy", _nrt=False)
def record_slot(ev, iv, etype, kind, i, j, t, n, vi, wi, vj, wj, t_force, t_created, delta):
    """Append one event row of the slot engine: n, vi, wi, vj, wj are 3-tuples (2D: z of n
    and v zero, spins (0, 0, w)). The cycle checks for room before each step
    (STATUS_EVENTS_FULL); a row that would not fit is not written."""
    k = iv[K.I_NEVENTS]
    if k >= ev.shape[0]:
        return
    ev[k, EV_TYPE] = etype
    ev[k, EV_KIND] = kind
    ev[k, EV_I] = i
    ev[k, EV_J] = j
    ev[k, EV_T] = t
    ev[k, EV_NX], ev[k, EV_NY], ev[k, EV_NZ] = n
    ev[k, EV_VIX], ev[k, EV_VIY], ev[k, EV_VIZ] = vi
    ev[k, EV_WIX], ev[k, EV_WIY], ev[k, EV_WI] = wi
    ev[k, EV_VJX], ev[k, EV_VJY], ev[k, EV_VJZ] = vj
    ev[k, EV_WJX], ev[k, EV_WJY], ev[k, EV_WJ] = wj
    ev[k, EV_T_FORCE] = t_force
    ev[k, EV_T_CREATED] = t_created
    ev[k, EV_DELTA] = delta
    iv[K.I_NEVENTS] = k + 1
