"""Discharge curves of one or more runs, read from the ``/timeseries/flow`` group that the
``flow`` diagnostic writes (columns in docs/diagnostics.md), overlaid in one figure."""
from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

# quantity -> (column, axis label); with mass=True the mass columns are used
_COLUMNS = {
    ("cumulative", False): ("cumulative", "particles discharged N (1)"),
    ("rate", False): ("rate", "discharge rate dN/dt (1/s)"),
    ("cumulative", True): ("mass_cumulative", "mass discharged M (kg)"),
    ("rate", True): ("mass_rate", "mass flow rate dM/dt (kg/s)"),
}


def read_flow(path: str | Path) -> dict[str, np.ndarray]:
    """The columns of ``/timeseries/flow`` of an output file, as arrays."""
    import h5py

    path = Path(path)
    with h5py.File(path, "r") as f:
        ts = f.get("timeseries")
        if ts is None or "flow" not in ts:
            have = sorted(ts.keys()) if ts is not None else []
            raise ValueError(f"{path}: no /timeseries/flow (add a 'flow' diagnostic to the "
                             f"config); time series present: {', '.join(have) or 'none'}")
        return {k: d[()] for k, d in ts["flow"].items()}


def plot_flow_curves(paths: Sequence[str | Path], labels: Sequence[str] | None = None,
                     out: str | Path = "flow.png", quantity: str = "cumulative",
                     mass: bool = False, title: str | None = None, dpi: int = 120) -> Path:
    """Overlay the discharge of the runs in ``paths`` (HDF5 outputs): ``quantity`` is
    "cumulative" (particles, or kg with ``mass``) or "rate" (1/s, or kg/s) against time (s).
    ``labels`` default to the file names. Writes ``out`` and returns its path."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    if quantity not in ("cumulative", "rate"):
        raise ValueError(f"quantity '{quantity}': allowed cumulative, rate")
    paths = [Path(p) for p in paths]
    if not paths:
        raise ValueError("no output files given")
    if labels is None:
        labels = [p.stem for p in paths]
    labels = list(labels)
    if len(labels) != len(paths):
        raise ValueError(f"{len(labels)} labels for {len(paths)} files: give one label per file")
    column, ylabel = _COLUMNS[(quantity, bool(mass))]
    fig = Figure(figsize=(7.0, 4.5))
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    for path, label in zip(paths, labels, strict=True):
        data = read_flow(path)
        if column not in data:
            raise ValueError(f"{path}: /timeseries/flow has no column '{column}' "
                             f"(columns: {', '.join(sorted(data))})")
        t, y = data["t"], data[column]
        if quantity == "rate":  # a rate belongs to the interval ending at t: draw it as steps
            ax.step(t, y, where="pre", lw=1.3, label=label)
        else:
            ax.plot(t, y, lw=1.6, label=label)
    ax.set_xlabel("time t (s)")
    ax.set_ylabel(ylabel)
    ax.set_title(title or ("discharge" if quantity == "cumulative" else "discharge rate"))
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=dpi)
    return out
