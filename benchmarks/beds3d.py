"""The 3D performance benchmark bed: a nearly settled bed of polydisperse spheres on a floor,
periodic in x and y (radii 4-6 mm, density 723.25 kg/m^3; z up, floor at z = 0).

``data/tile3d.data`` is one tile of 1,024 spheres, 0.105 x 0.105 m (a LAMMPS data file,
atom_style sphere: id type diameter density x y z ...). ``bed3d(nx, ny)`` tiles it nx x ny
(1k = 1x1, 10k = 5x2, 100k = 10x10), in the order of the shared ``make_beds3d.py``, so sphere k
of a bed is LAMMPS atom k + 1 of the file ``write_lammps_data3d`` writes. Both codes start from
the same positions at rest (the tile's residual velocities are dropped), or (``agitation``)
from the same Gaussian random velocities: a bed in motion.
"""
from __future__ import annotations

import re
from pathlib import Path

import numpy as np
from beds import lammps_contact, write_velocities

TILE3D = Path(__file__).resolve().parent / "data" / "tile3d.data"
SIZES3D = {"1k": (1, 1), "10k": (5, 2), "100k": (10, 10), "1m": (32, 32)}

# the shared deck's model: contact kn = kt = 5e7 N/m (two 1e8 particle springs in series),
# friction 0.3, per-unit-mass normal dashpot rate (damping ratio 0.2 for the mean pair)
PARTICLE_K = 1.0e8
GAMMA_N = 2.0 * 0.2 * np.sqrt(5.0e7 / (0.5 * 4.0 / 3.0 * np.pi * 0.005**3 * 723.25))
DENSITY = 723.25  # one value for all (the file's per-atom densities differ in the last ulp)


def read_data(path: Path = TILE3D) -> tuple[np.ndarray, dict[str, tuple[float, float]]]:
    """(rows of [diameter, density, x, y, z] in file order, {axis: (lo, hi)})."""
    text = path.read_text()
    box = {m[2]: (float(m[0]), float(m[1]))
           for m in re.findall(r"^(\S+) (\S+) ([xyz])lo [xyz]hi", text, re.M)}
    n = int(re.search(r"^(\d+) atoms", text, re.M).group(1))
    lines = text.splitlines()
    first = next(k for k, line in enumerate(lines) if line.startswith("Atoms")) + 2
    atoms = np.array([[float(v) for v in line.split()[2:7]] for line in lines[first:first + n]])
    return atoms, box


def bed3d(nx: int, ny: int) -> tuple[np.ndarray, float, float]:
    """Spheres of nx x ny tiles: (rows [diameter, density, x, y, z], length x, length y)."""
    atoms, box = read_data()
    wx, wy = box["x"][1] - box["x"][0], box["y"][1] - box["y"][0]
    shifts = [np.array([0, 0, i * wx, j * wy, 0]) for i in range(nx) for j in range(ny)]
    return np.concatenate([atoms + s for s in shifts]), nx * wx, ny * wy


def agitation(n: int, sigma: float = 0.5, seed: int = 2024) -> np.ndarray:
    """Gaussian random velocities (m/s), (n, 3): the same for both codes."""
    return np.random.default_rng(seed).normal(0.0, sigma, (n, 3))


def write_lammps_data3d(path: Path, nx: int, ny: int, vel: np.ndarray | None = None,
                        zlo: float = 0.0) -> int:
    """Write the bed as a LAMMPS data file (atom_style sphere, with velocities if given; the
    box from ``zlo`` m); returns the sphere count."""
    atoms, lx, ly = bed3d(nx, ny)
    with open(path, "w") as f:
        f.write(f"3D bed of {nx}x{ny} tiles of the settled tile (z up, floor at z = 0)\n\n")
        f.write(f"{len(atoms)} atoms\n1 atom types\n\n")
        f.write(f"0 {lx:.10g} xlo xhi\n0 {ly:.10g} ylo yhi\n0 0.6 zlo zhi\n\nAtoms # sphere\n\n")
        for k, (d, rho, x, y, z) in enumerate(atoms):
            f.write(f"{k + 1} 1 {d:.17g} {rho:.17g} {x:.17g} {y:.17g} {z:.17g}\n")
        write_velocities(f, vel)
    return len(atoms)


def bed3d_config(nx: int, ny: int, steps: int = 1000, threads: int | None = None,
                 vel: np.ndarray | None = None, dt: float = 2.5e-7) -> dict:
    """The granflow (slot engine) config of the bed with the LAMMPS deck's model: Hooke with
    shear history, Coulomb limit on the total normal force, lever arm R, per-unit-mass normal
    dashpot, the floor a plane of the same material (contact stiffness 5e7, as wall/gran)."""
    atoms, lx, ly = bed3d(nx, ny)
    v = np.zeros((len(atoms), 3)) if vel is None else vel
    return {
        "title": f"3D benchmark bed, {len(atoms)} spheres",
        "dimension": 3,
        "gravity": [0.0, 0.0, -9.81],
        "domain": {"periodic_x": [0.0, lx], "periodic_y": [0.0, ly]},
        "materials": {"grain": {"density": DENSITY, "friction": 0.3, "kn": PARTICLE_K,
                                "kt": PARTICLE_K}},
        "contact": lammps_contact(GAMMA_N),
        "particles": [{"x": float(x), "y": float(y), "z": float(z), "radius": float(d / 2),
                       "vx": float(a), "vy": float(b), "vz": float(c), "material": "grain"}
                      for (d, _, x, y, z), (a, b, c) in zip(atoms, v, strict=True)],
        "walls": [{"id": "floor", "plane": {"point": [0.0, 0.0, 0.0], "normal": [0.0, 0.0, 1.0]},
                   "material": "grain"}],
        "integration": {"dt": dt, "steps": steps, "skin": 0.001},
        "threads": threads,
    }
