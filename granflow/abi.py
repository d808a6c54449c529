"""The contact sub-model ABI: the one contract between the cycle engine and slot plugins.

A contact is evaluated in a fixed, engine-owned order of **slots** (as LAMMPS GRANULAR composes
its sub-models): ``normal`` -> ``damping`` -> ``tangential`` -> ``rolling`` -> ``twisting``.
Every slot kernel is a module-level ``@njit`` function with one calling convention::

    kernel(g, c, h, out) -> None

- ``g`` (float64[N_G]) the contact's geometry and kinematics, written by the engine (G_*);
- ``c`` (float64[:]) this slot's packed coefficients for the pair of materials (``pack``);
- ``h`` (float64[:]) this slot's columns of the contact's history row (may have length 0);
  the kernel reads and updates them in place;
- ``out`` (float64[N_O]) accumulators (O_*), zeroed by the engine before the first slot; a
  slot writes its own outputs and *adds* to the energy terms.

Everything is expressed in the **contact frame**, the same in 2D and 3D, so one plugin source
runs in both dimensions. The frame is right-handed: ``n`` the unit normal from particle j (or
the wall) to particle i, ``t1`` a unit tangent, ``t2 = n x t1``. In 2D ``t1 = (-n_y, n_x)`` (in
the plane) and ``t2 = z`` (out of the plane), so in-plane sliding is along t1 and in-plane
spin is about t2. In 3D the engine carries t1 from step to step by projecting it onto the new
tangent plane (the "rotate with the contact frame" rule of LAMMPS and PFC3D), so a vector
stored in history as its (t1, t2) components turns with the contact without the plugin doing
anything. Signs: a positive normal force pushes the particles apart; tangential forces and
torques are those acting **on particle i** (j gets the opposite). Units are SI.

History columns are declared by each slot (``granflow.plugin_api.submodels.HistoryColumn``); a
contact-plane vector takes two columns (t1, t2 components). When the engine swaps the labels
i <-> j of a contact (particle re-sorting) it applies each column's declared ``on_swap`` factor.

The index constants are module-level ints: numba freezes them into the kernels at no cost.
This module is **append-only within an ABI version**; any change of meaning or position bumps
``ABI_VERSION``, and the engine refuses a plugin that declares another version, by name.
See docs/physics.md (contact frame, slots, energy bookkeeping).
"""
from __future__ import annotations

ABI_VERSION = 1

SLOTS = ("normal", "damping", "tangential", "rolling", "twisting")
"""The engine's order of evaluation."""

# -- g: geometry and kinematics (written by the engine, read by every slot) -----------------
G_DELTA = 0    # overlap R_i + R_j - |x_i - x_j| (ball-wall: R_i - distance), m (> 0 in contact)
G_VN = 1       # approach speed d(delta)/dt, m/s (> 0 while approaching)
G_VT1 = 2      # tangential velocity of i relative to j at the contact point, along t1 (m/s)
G_VT2 = 3      # ... along t2 (m/s; 0 in 2D)
G_WR1 = 4      # relative angular velocity w_i - w_j along t1 (rad/s; 0 in 2D)
G_WR2 = 5      # ... along t2 (rad/s; in 2D: the in-plane spin difference, about z)
G_WN = 6       # relative angular velocity along n (twisting, rad/s; 0 in 2D)
G_R_EFF = 7    # effective radius R_i R_j / (R_i + R_j); ball-wall: R_i (m)
G_M_EFF = 8    # reduced mass m_i m_j / (m_i + m_j); ball-wall: m_i (kg)
G_DT = 9       # time step (s)
G_A = 10       # contact radius (m): written by a normal slot that provides "contact_radius"
G_FRESH = 11   # 1.0 at the first evaluation of a new contact, else 0.0
G_DIM = 12     # 2.0 or 3.0
G_MU = 13      # sliding friction coefficient of the pair (materials' friction, combined)
N_G = 14

# -- out: accumulators (zeroed by the engine before the slots run) ---------------------------
O_FN = 0       # conservative (elastic, possibly cohesive) normal force, N (> 0 repulsive)
O_FN_DAMP = 1  # normal damping force, N
O_FN_CRIT = 2  # normal force the Coulomb-type limits of the later slots are taken of (N, >= 0)
O_KN = 3       # normal contact stiffness dF_n/d(delta) (N/m): for damping slots and dt hints
O_ETA_N = 4    # normal damping coefficient eta_n (N s/m) the damping slot used
O_ETA_T = 5    # tangential dashpot coefficient proposed by the damping slot (N s/m)
O_BETA_T = 6   # tangential dashpot as a critical ratio: eta_t += 2 beta_t sqrt(m_eff k_t)
O_FT1 = 7      # tangential force on i along t1 (N), spring + dashpot
O_FT2 = 8      # ... along t2 (N)
O_FT_DAMP1 = 9   # the dashpot part of O_FT1 (N), for energy bookkeeping
O_FT_DAMP2 = 10  # ... of O_FT2 (N)
O_MR1 = 11     # rolling-resistance torque on i about t1 (N m)
O_MR2 = 12     # ... about t2 (N m)
O_MN = 13      # twisting-resistance torque on i about n (N m)
O_U = 14       # elastic energy stored in the contact after this step (J), summed by slots
O_W_NORMAL = 15  # energy dissipated by the normal law in this step (hysteresis, plasticity; J)
O_W_SLIP = 16  # energy dissipated by sliding / plastic rolling / twisting in this step (J)
O_W_DAMP = 17  # energy dissipated by dashpots inside slot laws in this step (J; rolling,
               # twisting viscous terms). Normal and tangential dashpots are booked by the
               # engine from O_FN_DAMP and O_FT_DAMP*, time-centred.
O_KT = 18      # tangential contact stiffness the tangential slot used (N/m), for later slots
N_O = 19


def check_version(owner: str, version: int) -> None:
    """Raise ValueError unless ``version`` is this engine's ABI (``owner`` names the plugin)."""
    if version != ABI_VERSION:
        raise ValueError(
            f"plugin '{owner}' was written for granflow ABI version {version}, but this "
            f"granflow speaks ABI version {ABI_VERSION}: update the plugin (see "
            "docs/writing-a-contact-model.md) or install a granflow that matches it")
