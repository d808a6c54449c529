"""An output that keeps what the diagnostics write in memory instead of an HDF5 file.

It has the methods of ``granflow.io.hdf5.RunWriter`` that diagnostics call (``timeseries``,
``table``, ``box``, ``snapshot``, ``contacts``), so a run driven from Python
(``granflow.Simulation``) gets the same time series, tables and snapshots as a file, as dicts
of numpy columns, without a file.
"""
from __future__ import annotations

import numpy as np


class MemoryOutput:
    """Time series and tables by name (``{column: array}``), their units and descriptions,
    and the snapshots in the order they were taken (``{"time": t, name: array, ...}``)."""

    def __init__(self):
        self.timeseries_columns: dict[str, dict[str, np.ndarray]] = {}
        self.table_columns: dict[str, dict[str, np.ndarray]] = {}
        self.units: dict[str, str] = {}
        self.descriptions: dict[str, str] = {}
        self.snapshots: list[dict[str, object]] = []
        self.snapshot_box: dict[str, object] | None = None

    def clear_gathered(self) -> None:
        """Forget the time series and tables (the diagnostics write them again, complete, at
        each ``write``); snapshots are kept, as each is written once."""
        self.timeseries_columns.clear()
        self.table_columns.clear()

    def timeseries(self, name: str, columns: dict[str, np.ndarray], units: str = "SI",
                   description: str = "") -> None:
        self.timeseries_columns[name] = {k: np.asarray(v) for k, v in columns.items()}
        self.units[name] = units
        self.descriptions[name] = description or ""

    def table(self, name: str, columns: dict[str, np.ndarray], description: str = "") -> None:
        self.table_columns[name] = {k: np.asarray(v) for k, v in columns.items()}
        self.descriptions[name] = description or ""

    def box(self, boundary: list[str], edges, lower, run_dimension: int) -> None:
        """The snapshots' box, as RunWriter.box takes it: "periodic" or "none" per axis, edge
        lengths and lower corner (m), the run's dimension."""
        self.snapshot_box = {"boundary": list(boundary), "edges": np.array(edges),
                             "lower": np.array(lower), "dimension": int(run_dimension)}

    def snapshot(self, t: float, arrays: dict[str, np.ndarray], step: int | None = None,
                 walls: tuple | None = None) -> None:
        """Keep one snapshot at time ``t`` (s) as RunWriter.snapshot writes it: the
        per-particle arrays (config order), its step and, when given, the walls present as
        (points, cells, row) under ``walls``."""
        snap = {"time": float(t), **{k: np.array(v) for k, v in arrays.items()}}
        if step is not None:
            snap["step"] = int(step)
        if walls is not None:
            snap["walls"] = tuple(np.array(w) for w in walls)
        self.snapshots.append(snap)

    def contacts(self, pairs: dict[str, np.ndarray], walls: dict[str, np.ndarray]) -> None:
        """The contact network of the last snapshot, kept in it as ``contacts`` = {"pairs":
        {field: rows}, "walls": {field: rows}} (fields in granflow/io/contacts.py)."""
        self.snapshots[-1]["contacts"] = {"pairs": dict(pairs), "walls": dict(walls)}
