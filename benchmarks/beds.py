"""The performance benchmark bed: a settled, dense, periodic-in-x 2D bed of polydisperse disks
on a floor (radii 4-6 mm, density 723.25 kg/m^3, the thesis' hopper material).

``data/tile.data`` is one settled tile of 999 disks, 0.105 m wide (a LAMMPS data file:
id type diameter density x y z); tiling it side by side gives an exact equilibrium of any width,
so every code starts from the same static bed.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

TILE = Path(__file__).resolve().parent / "data" / "tile.data"


def read_tile(path: Path = TILE) -> tuple[np.ndarray, float]:
    """(rows of [diameter, density, x, y], tile width in m)."""
    lines = path.read_text().splitlines()
    width = None
    for line in lines:
        if line.endswith("xlo xhi"):
            lo, hi = map(float, line.split()[:2])
            width = hi - lo
    start = next(i for i, line in enumerate(lines) if line.startswith("Atoms")) + 2
    rows = []
    for line in lines[start:]:
        if not line.strip():
            break
        p = line.split()
        rows.append([float(p[2]), float(p[3]), float(p[4]), float(p[5])])
    a = np.array(rows)
    return a[np.lexsort((a[:, 2], a[:, 3]))], width


def bed(tiles: int) -> tuple[np.ndarray, float]:
    """Disks of ``tiles`` tiles side by side: (rows [diameter, density, x, y], width)."""
    a, width = read_tile()
    return np.concatenate([a + np.array([0, 0, k * width, 0]) for k in range(tiles)]), tiles * width


def bed_config(tiles: int, dt: float = 2.5e-7, steps: int = 1000, diagnostics=()) -> dict:
    """A granflow config of the bed: Hooke with shear spring, friction 0.3 (particles and
    floor), particle springs 1e8 N/m (contact 5e7), normal viscous damping ratio 0.2, gravity."""
    disks, width = bed(tiles)
    rho = float(disks[0, 1])
    return {
        "title": f"benchmark bed, {len(disks)} disks",
        "gravity": [0.0, -9.81],
        "domain": {"periodic_x": [0.0, width]},
        "materials": {"grain": {"density": rho, "friction": 0.3, "kn": 1e8, "ks": 1e8},
                      "floor": {"friction": 0.3, "kn": 1e8, "ks": 1e8}},
        "particles": [{"x": float(x), "y": float(y), "radius": float(d / 2), "material": "grain"}
                      for d, _, x, y in disks],
        "walls": [{"id": "floor", "points": [[-0.05, 0.0], [width + 0.05, 0.0]],
                   "material": "floor"}],
        "contact_model": {"kind": "hooke"},
        "damping": [{"kind": "viscous", "beta_n": 0.2}],
        "integration": {"dt": dt, "steps": steps, "skin": 0.001},
        "diagnostics": list(diagnostics),
    }


# LAMMPS gran/hooke/history parameters of the shared deck (contact stiffnesses, rate per mass)
LAMMPS_KN = 5.0e7
LAMMPS_KT = 5.0e7
LAMMPS_MU = 0.3
LAMMPS_GAMMA_N = 2.0 * 0.2 * np.sqrt(LAMMPS_KN / (0.5 * 4.0 / 3.0 * np.pi * 0.005**3 * 723.25))


def lammps_equivalent_config(tiles: int, dt: float = 2.5e-7, steps: int = 1000) -> dict:
    """The bed with LAMMPS's own model: mass-proportional normal dashpot (one rate for all
    pairs) and the Coulomb limit on the total normal force, as gran/hooke/history does."""
    cfg = bed_config(tiles, dt=dt, steps=steps)
    cfg["contact_model"] = {"kind": "hooke", "coulomb_with_dashpot": True}
    cfg["damping"] = [{"kind": "mass_viscous", "gamma_n": float(LAMMPS_GAMMA_N)}]
    return cfg


def lammps_contact(gamma_n: float = LAMMPS_GAMMA_N) -> dict:
    """LAMMPS ``gran/hooke/history`` as granflow's sub-model slots: Hooke, a per-unit-mass
    normal dashpot (one rate gamma_n in 1/s for all pairs; it may pull), the shear spring with
    the Coulomb limit on spring plus dashpot, that limit mu |F_n + F_d| (``fn_crit: total``)."""
    return {"normal": {"kind": "hooke"},
            "damping": {"kind": "mass_viscous", "gamma_n": float(gamma_n)},
            "tangential": {"kind": "linear_history", "cap": "total"},
            "fn_crit": "total", "lever_arm": "radius"}


def lammps_slot_config(tiles: int, dt: float = 2.5e-7, steps: int = 1000) -> dict:
    """The bed with LAMMPS's own law written as slots (``lammps_contact``), run on the slot
    engine as a user's ``contact:`` config. The short form of ``lammps_equivalent_config``
    translates into slots too, but into the whole-law engine's law (Coulomb limit on
    max(F_n + F_d, 0) and on the spring alone), which differs from LAMMPS once the bed moves."""
    cfg = bed_config(tiles, dt=dt, steps=steps)
    del cfg["contact_model"]
    cfg["damping"] = []
    for mat in cfg["materials"].values():
        mat["kt"] = mat.pop("ks")
    cfg["contact"] = lammps_contact()
    return cfg


def write_lammps_data(path: Path, tiles: int, vel: np.ndarray | None = None,
                      ylo: float = 0.0) -> int:
    """Write the bed as a LAMMPS data file (atom_style sphere, with velocities (n, 2) in m/s if
    given; the box from ``ylo`` m, below the floor where particles leave through it); returns
    the disk count."""
    disks, width = bed(tiles)
    with open(path, "w") as f:
        f.write(f"bed of {tiles} tiles of the settled 2D tile (disks, centres at z=0)\n\n")
        f.write(f"{len(disks)} atoms\n1 atom types\n\n")
        f.write(f"0 {width:.10g} xlo xhi\n{ylo:.10g} 1.4 ylo yhi\n-0.01 0.01 zlo zhi\n\n"
                "Atoms # sphere\n\n")
        for i, (d, rho, x, y) in enumerate(disks):
            f.write(f"{i + 1} 1 {d:.17g} {rho:.17g} {x:.17g} {y:.17g} 0\n")
        write_velocities(f, vel)
    return len(disks)


def write_velocities(f, vel: np.ndarray | None) -> None:
    """A LAMMPS data file's Velocities section (vx vy [vz], no spin) for atoms 1..n, if given."""
    if vel is None:
        return
    f.write("\nVelocities\n\n")
    for k, v in enumerate(vel):
        vx, vy, vz = (*v, 0.0) if len(v) == 2 else v
        f.write(f"{k + 1} {vx:.17g} {vy:.17g} {vz:.17g} 0 0 0\n")
