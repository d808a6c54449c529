"""Contact creation/deletion records written by the kernel into a preallocated buffer."""
from __future__ import annotations

from numba import njit

from granflow.engine.layout import (
    EV_DELTA,
    EV_I,
    EV_J,
    EV_KIND,
    EV_NX,
    EV_NY,
    EV_T,
    EV_T_CREATED,
    EV_T_FORCE,
    EV_TYPE,
    EV_VIX,
    EV_VIY,
    EV_VJX,
    EV_VJY,
    EV_WI,
    EV_WJ,
    I_NEVENTS,
)


@njit
def record(ev, sim_i, etype, kind, i, j, t, nx, ny, vix, viy, wi, vjx, vjy, wj, t_force, t_created,
           delta):
    """Append one event row; the caller checks for room (see kernel: STATUS_EVENTS_FULL)."""
    k = sim_i[I_NEVENTS]
    if k >= ev.shape[0]:
        return
    ev[k, EV_TYPE] = etype
    ev[k, EV_KIND] = kind
    ev[k, EV_I] = i
    ev[k, EV_J] = j
    ev[k, EV_T] = t
    ev[k, EV_NX] = nx
    ev[k, EV_NY] = ny
    ev[k, EV_VIX] = vix
    ev[k, EV_VIY] = viy
    ev[k, EV_WI] = wi
    ev[k, EV_VJX] = vjx
    ev[k, EV_VJY] = vjy
    ev[k, EV_WJ] = wj
    ev[k, EV_T_FORCE] = t_force
    ev[k, EV_T_CREATED] = t_created
    ev[k, EV_DELTA] = delta
    sim_i[I_NEVENTS] = k + 1
