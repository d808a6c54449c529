"""Discharge curves of one or more runs, read from the ``/timeseries/flow`` group that the
``flow`` diagnostic writes (columns in docs/diagnostics.md), overlaid in one figure."""
from __future__ import annotations

import math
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


def smoothed(t: np.ndarray, y: np.ndarray, window: float) -> np.ndarray:
    """Centred moving average of the per-interval values ``y`` over ``window`` seconds (an odd
    number of samples, the nearest to window / sampling interval; the ends average over the
    samples that exist). ``window`` must be at least one sampling interval."""
    y = np.asarray(y, float)
    if len(y) < 2:
        return y.copy()
    dt = float(np.median(np.diff(t)))
    k = int(round(window / dt)) if dt > 0 else 1
    if k < 1:
        raise ValueError(f"window {window:g} s is shorter than the sampling interval "
                         f"{dt:g} s of the flow time series")
    k += 1 - k % 2  # odd: centred
    kernel = np.ones(k)
    total = np.convolve(y, kernel, mode="same")
    count = np.convolve(np.ones(len(y)), kernel, mode="same")
    return total / count


def mean_rate(t: np.ndarray, cumulative: np.ndarray) -> tuple[float, float, float] | None:
    """(mean rate, t_first, t_last) of a discharge: the total counted divided by the time from
    the start of the first interval that counted anything to the end of the last one (the flow
    diagnostic's ``mean_rate``); None when nothing was counted."""
    t, c = np.asarray(t, float), np.asarray(cumulative, float)
    step = np.diff(np.concatenate([[0.0], c]))
    hit = np.nonzero(step > 0)[0]
    if not len(hit):
        return None
    first, last = hit[0], hit[-1]
    t_first = t[first - 1] if first > 0 else 0.0
    t_last = t[last]
    return (float(c[last] / (t_last - t_first)) if t_last > t_first else math.inf,
            float(t_first), float(t_last))


def plot_flow_curves(paths: Sequence[str | Path], labels: Sequence[str] | None = None,
                     out: str | Path = "flow.png", quantity: str = "cumulative",
                     mass: bool = False, title: str | None = None, dpi: int = 120,
                     window: float | None = None, show_mean: bool = True) -> Path:
    """Overlay the discharge of the runs in ``paths`` (HDF5 outputs): ``quantity`` is
    "cumulative" (particles, or kg with ``mass``) or "rate" (1/s, or kg/s) against time (s).
    For the rate, ``window`` (s) draws a centred moving average over it on top of the
    per-interval steps (drawn faint), and ``show_mean`` the mean rate of each run (dashed,
    over the time it discharged; value in the legend). ``labels`` default to the file names.
    Writes ``out`` and returns its path."""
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
            _rate_curve(ax, t, y, data, label, window, show_mean, mass)
        else:
            ax.plot(t, y, lw=1.6, label=label)
    ax.set_xlabel("time t (s)")
    ax.set_ylabel(ylabel)
    if quantity == "rate" and window:
        ylabel += f", {window:g} s moving average"
        ax.set_ylabel(ylabel)
    ax.set_title(title or ("discharge" if quantity == "cumulative" else "discharge rate"))
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=dpi)
    return out


def _rate_curve(ax, t, y, data, label, window, show_mean, mass) -> None:
    unit = "kg/s" if mass else "1/s"
    if window:
        line = ax.step(t, y, where="pre", lw=0.8, alpha=0.3)[0]
        # the moving average belongs to the middle of the intervals it spans
        mid = t - 0.5 * float(np.median(np.diff(t))) if len(t) > 1 else t
        ax.plot(mid, smoothed(t, y, window), lw=1.6, color=line.get_color(), label=label)
    else:
        line = ax.step(t, y, where="pre", lw=1.3, label=label)[0]
    cum = data.get("mass_cumulative" if mass else "cumulative")
    if show_mean and cum is not None:
        m = mean_rate(t, cum)
        if m is not None and math.isfinite(m[0]):
            ax.hlines(m[0], m[1], m[2], colors=line.get_color(), linestyles="--", lw=1.0,
                      label=f"{label}: mean {m[0]:.4g} {unit}")
