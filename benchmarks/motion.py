"""The benchmark beds in motion, built the same way for granflow and for LAMMPS.

Each bed starts from the shared settled bed (2D: ``beds.py``, 3D: ``beds3d.py``) and differs
from it only where named here, in both codes alike:

- ``static``: the settled bed, at rest.
- ``agitated``: every particle starts with Gaussian random velocities, sigma = 0.5 m/s (one
  seed for both codes): a dense granular gas cooling on its floor.
- ``vibrated``: the floor moves along the vertical as x(t) = A (1 - cos 2 pi f t), from rest at
  t = 0 (up to 2A), A = 1 mm, f = 100 Hz (peak speed 0.63 m/s, peak acceleration 40 g):
  LAMMPS ``fix wall/gran ... wiggle`` (whose law this is: it is not the A sin of ``fix move
  wiggle``; time counted from the fix's definition, step 0), granflow's ``sinusoidal`` wall
  driver with x_peak A and phase -pi/2 (v = A omega sin omega t).
- ``discharge`` (2D only): an orifice of width 0.06 m in the floor at the bed's centre, the
  particles whose centre falls below the floor level (y < 0) removed (granflow ``sink_y: 0``;
  LAMMPS deletes them with ``fix evaporate`` every 100 steps, which forces a neighbour
  rebuild each time (10 per 1000 steps in its figures, ~2.5 % of its time); until deleted, a
  particle below the floor still touches those above it, so deleting less often changes the
  flow (1000 steps: kinetic energy 11 % apart after 18,000 steps); the count discharged is taken as
  "gone or below y = 0" in both). The column above the orifice starts moving down at 2 m/s,
  a draining bed: from rest, gravity alone would move it only 0.15 mm in the 22,000 steps of
  the full run (dt = 2.5e-7 s). LAMMPS's floor pieces are two ``fix wall/gran/region`` blocks
  (``side out``), granflow's two wall segments, both reaching beyond the periodic box in x.
"""
from __future__ import annotations

import math

import numpy as np

BEDS = ("static", "agitated", "vibrated", "discharge")
SIGMA = 0.5  # m/s, agitated bed
SEED = 2024
VIB_AMPLITUDE = 1.0e-3  # m
VIB_FREQUENCY = 100.0  # Hz
ORIFICE = 0.06  # m, discharge orifice width
DRAIN_SPEED = 2.0  # m/s, initial downward speed of the column above the orifice
EVAPORATE_EVERY = 100  # LAMMPS: steps between deletions below the floor (each forces a rebuild)


def velocities(bed: str, pos: np.ndarray, width: float) -> np.ndarray | None:
    """Initial velocities (n, dim) in m/s of the bed's particles at ``pos`` (n, dim), or None
    (at rest); ``width`` is the bed's extent in x (m)."""
    n, dim = pos.shape
    if bed == "agitated":
        return np.random.default_rng(SEED).normal(0.0, SIGMA, (n, dim))
    if bed == "discharge":
        v = np.zeros((n, dim))
        v[np.abs(pos[:, 0] - width / 2) < ORIFICE / 2, dim - 1] = -DRAIN_SPEED
        return v
    return None


def granflow_config(bed: str, cfg: dict, width: float) -> dict:
    """The shared bed's granflow config ``cfg`` (its floor is the wall ``floor``) changed into
    ``bed`` (velocities are set by the caller, from ``velocities``)."""
    dim = cfg.get("dimension", 2)
    if bed == "vibrated":
        cfg["wall_drivers"] = [{"kind": "sinusoidal", "walls": ["floor"],
                                "frequency": VIB_FREQUENCY, "x_peak": VIB_AMPLITUDE,
                                "phase": -math.pi / 2,
                                "direction": [0.0, 1.0] if dim == 2 else [0.0, 0.0, 1.0]}]
    elif bed == "discharge":
        if dim != 2:
            raise SystemExit("the discharge bed is 2D only (no LAMMPS floor with an orifice "
                             "in 3D here yet)")
        (floor,) = [w for w in cfg["walls"] if w["id"] == "floor"]
        (x0, _), (x1, _) = floor["points"]
        left, right = width / 2 - ORIFICE / 2, width / 2 + ORIFICE / 2
        cfg["walls"] = [w for w in cfg["walls"] if w["id"] != "floor"] + [
            {"id": "floor", "points": [[x0, 0.0], [left, 0.0]], "material": floor["material"]},
            {"id": "floor_r", "points": [[right, 0.0], [x1, 0.0]],
             "material": floor["material"]}]
        cfg.setdefault("domain", {})["sink_y"] = 0.0
    elif bed not in ("static", "agitated"):
        raise SystemExit(f"unknown bed {bed!r}: one of {', '.join(BEDS)}")
    return cfg


def lammps_floor(bed: str, setup: str, dim: int, width: float) -> str:
    """The deck set-up ``setup`` (text up to its computes) with its ``fix floor`` line changed
    for ``bed``."""
    lines = setup.splitlines()
    (k,) = [i for i, line in enumerate(lines) if line.startswith("fix floor ")]
    floor = lines[k]
    axis = "y" if dim == 2 else "z"
    if bed == "vibrated":
        lines[k] = f"{floor} wiggle {axis} {VIB_AMPLITUDE!r} {1.0 / VIB_FREQUENCY!r}"
    elif bed == "discharge":
        model = floor.split("wall/gran ")[1].split(" yplane")[0]
        left, right = width / 2 - ORIFICE / 2, width / 2 + ORIFICE / 2
        lines[k] = "\n".join([
            f"region floorl block -1 {left!r} -1 0 -0.5 0.5 side out units box",
            f"region floorr block {right!r} {width + 1!r} -1 0 -0.5 0.5 side out units box",
            f"fix floor all wall/gran/region {model} region floorl",
            f"fix floor_r all wall/gran/region {model} region floorr",
            "region sink block INF INF INF 0.0 INF INF units box",
            f"fix sink all evaporate {EVAPORATE_EVERY} 1000000000 sink 4711"])
    return "\n".join(lines) + "\n"


def discharged(pos: np.ndarray, fix: np.ndarray, removed_flag: int) -> int:
    """granflow: particles removed by the sink (frozen where they fell) or below the floor."""
    return int(np.count_nonzero((fix & removed_flag) | (pos[:, -1] < 0.0)))
