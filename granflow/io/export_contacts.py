"""Exporting the contact networks stored with the snapshots (``/contacts``, the snapshots
diagnostic's ``contacts: true``; granflow/io/contacts.py) beside the particles that
``granflow export`` writes (granflow/io/export.py; docs/output-format.md):

* ``vtk``: per snapshot ``RUN_contacts_<k>.vtp``, one line cell per particle pair from i's
  centre to j's (j's periodic image across a periodic boundary), cell data ``id1``, ``id2``,
  ``fn``, ``ft`` (magnitudes, N), ``force_n``, ``force_t`` (vectors on id1, N), ``normal``;
  and ``RUN_wall_contacts_<k>.vtp``, a vertex at the centre of each particle touching a wall,
  cell data ``id``, ``wall`` (row of /walls), ``force`` (N, on the particle). Parts 2 and 3 of
  the ``.pvd`` series (0: particles, 1: walls).
* ``lammps-dump``: ``RUN_contacts.dump``, a LAMMPS "dump local" file (as from ``compute
  pair/gran/local``) with a frame per snapshot: ``ITEM: TIMESTEP``, ``ITEM: NUMBER OF
  ENTRIES``, ``ITEM: BOX BOUNDS``, ``ITEM: ENTRIES`` + ``PAIR_COLUMNS``; and
  ``RUN_wall_contacts.dump`` (``WALL_COLUMNS``). Ids and wall rows are numbered from 1, as in
  the particle dump.
* ``csv``: per snapshot ``RUN_contacts_<k>.csv`` and ``RUN_wall_contacts_<k>.csv`` (a header
  line, one row per contact; ids and wall rows from 0, as in the particle tables).
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from granflow.io import contacts

PAIR_COLUMNS = "id1 id2 fn ft fnx fny fnz ftx fty ftz nx ny nz bx by bz".split()
WALL_COLUMNS = "id wall fx fy fz".split()


def pair_table(c: dict) -> np.ndarray:
    """(K, 16) rows of PAIR_COLUMNS for the ``pairs`` of ``contacts.read`` (ids from 0)."""
    p = c["pairs"]
    return np.column_stack([p["i"], p["j"], np.linalg.norm(p["force_n"], axis=1),
                            np.linalg.norm(p["force_t"], axis=1), p["force_n"], p["force_t"],
                            p["normal"], p["branch"]]).reshape(-1, len(PAIR_COLUMNS))


def wall_table(c: dict) -> np.ndarray:
    """(K, 5) rows of WALL_COLUMNS for the ``walls`` of ``contacts.read`` (ids from 0)."""
    w = c["walls"]
    return np.column_stack([w["i"], w["wall"], w["force"]]).reshape(-1, len(WALL_COLUMNS))


def _fmt(n_int: int, n: int) -> list[str]:
    return ["%d"] * n_int + ["%.17g"] * (n - n_int)


def vtk_parts(f, k: int, s: dict, stem: str, out_dir: Path, polydata) -> list[tuple[int, Path]]:
    """The contact files of snapshot ``k`` (``s`` from ``read_snapshot``) as (part, path);
    ``polydata`` is the .vtp writer of granflow/io/export.py."""
    c = contacts.read(f, k)
    pos = np.zeros((len(s["position"]), 3))
    pos[:, : np.shape(s["position"])[1]] = s["position"]
    row = {int(v): r for r, v in enumerate(s["id"])}  # id -> row of the snapshot
    p = c["pairs"]
    start = pos[[row[int(v)] for v in p["i"]]] if len(p["i"]) else np.zeros((0, 3))
    points = np.concatenate([start, start + p["branch"]])
    m = len(start)
    lines = np.column_stack([np.arange(m), np.arange(m, 2 * m)])
    table = pair_table(c)
    cells = {"id1": p["i"], "id2": p["j"], "fn": table[:, 2], "ft": table[:, 3],
             "force_n": p["force_n"], "force_t": p["force_t"], "normal": p["normal"]}
    pairs = out_dir / f"{stem}_contacts_{k:06d}.vtp"
    pairs.write_text(polydata(points, "Lines", lines, cell_data=cells))
    w = c["walls"]
    centres = pos[[row[int(v)] for v in w["i"]]] if len(w["i"]) else np.zeros((0, 3))
    walls = out_dir / f"{stem}_wall_contacts_{k:06d}.vtp"
    walls.write_text(polydata(centres, "Verts", np.arange(len(centres)).reshape(-1, 1),
                              cell_data={"id": w["i"], "wall": w["wall"], "force": w["force"]}))
    return [(2, pairs), (3, walls)]


def write_dump_local(f, stem: str, out_dir: Path, frames) -> list[Path]:
    """``RUN_contacts.dump`` and ``RUN_wall_contacts.dump``: ``frames`` yields (k, step, box
    (3, 2) m) per snapshot."""
    paths = [out_dir / f"{stem}_contacts.dump", out_dir / f"{stem}_wall_contacts.dump"]
    with paths[0].open("w") as pout, paths[1].open("w") as wout:
        for k, step, box in frames:
            c = contacts.read(f, k)
            for out, table, cols, n_int in ((pout, pair_table(c), PAIR_COLUMNS, 2),
                                            (wout, wall_table(c), WALL_COLUMNS, 2)):
                out.write(f"ITEM: TIMESTEP\n{step}\nITEM: NUMBER OF ENTRIES\n{len(table)}\n"
                          "ITEM: BOX BOUNDS ff ff ff\n")
                for lo, hi in box:
                    out.write(f"{lo:.17g} {hi:.17g}\n")
                out.write("ITEM: ENTRIES " + " ".join(cols) + "\n")
                table = table.copy()
                table[:, :n_int] += 1  # LAMMPS numbers atoms (and here wall rows) from 1
                np.savetxt(out, table, fmt=_fmt(n_int, len(cols)))
    return paths


def csv_files(f, k: int, stem: str, out_dir: Path) -> list[Path]:
    """``RUN_contacts_<k>.csv`` and ``RUN_wall_contacts_<k>.csv`` of snapshot ``k``."""
    c = contacts.read(f, k)
    paths = []
    for name, table, cols in (("contacts", pair_table(c), PAIR_COLUMNS),
                              ("wall_contacts", wall_table(c), WALL_COLUMNS)):
        p = out_dir / f"{stem}_{name}_{k:06d}.csv"
        np.savetxt(p, table, delimiter=",", header=",".join(cols), comments="",
                   fmt=_fmt(2, len(cols)))
        paths.append(p)
    return paths
