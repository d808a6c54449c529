"""One picture of the particles: disks, walls and (optionally) contact-force chains.

``render_frame`` draws with matplotlib's Agg canvas directly (a ``Figure`` with a
``FigureCanvasAgg``, no pyplot), the disks as one ``EllipseCollection`` in data units, the walls
and force chains as ``LineCollection``s, so 10,000 disks take a fraction of a second. The colour
helpers below give the colourings the ``pictures`` diagnostic and ``granflow plot frame`` offer.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

# alternating qualitative colours for horizontal layers: dark/light pairs of distinct hues, so
# neighbouring layers always contrast and a funnel (core) flow shows as bands bent downwards
LAYER_COLOURS = ("#1f4e9c", "#f2c14e", "#b5332e", "#9fd3e6", "#2e7d32", "#f4a3a8", "#5b3a8c",
                 "#d9d9d9")
MATERIAL_COLOURS = ("#4c72b0", "#dd8452", "#55a868", "#c44e52", "#8172b3", "#937860", "#da8bc3",
                    "#8c8c8c", "#ccb974", "#64b5cd")
NEUTRAL = "#8a8f99"


def _rgba(colour) -> np.ndarray:
    from matplotlib.colors import to_rgba

    return np.array(to_rgba(colour))


def layer_index(y: np.ndarray, layers: int, y_range: tuple[float, float] | None = None
                ) -> np.ndarray:
    """Horizontal band (0 = lowest) of each height ``y`` (m): ``layers`` equal bands over
    ``y_range`` (default: min to max of ``y``)."""
    y = np.asarray(y, float)
    if len(y) == 0:
        return np.zeros(0, np.int64)
    lo, hi = y_range if y_range is not None else (float(y.min()), float(y.max()))
    span = hi - lo
    if span <= 0:
        return np.zeros(len(y), np.int64)
    return np.clip(np.floor((y - lo) / span * layers).astype(np.int64), 0, layers - 1)


def colours_by_layer(index: np.ndarray) -> np.ndarray:
    """RGBA (N, 4) for layer indices, cycling through ``LAYER_COLOURS``."""
    table = np.array([_rgba(c) for c in LAYER_COLOURS])
    return table[np.asarray(index, np.int64) % len(table)]


def colours_by_material(material: np.ndarray) -> np.ndarray:
    """RGBA (N, 4) for material indices (a qualitative palette)."""
    table = np.array([_rgba(c) for c in MATERIAL_COLOURS])
    return table[np.asarray(material, np.int64) % len(table)]


def colours_by_speed(velocity: np.ndarray, vmax: float | None = None,
                     cmap: str = "viridis") -> tuple[np.ndarray, float]:
    """RGBA (N, 4) by speed |v| (m/s) on ``cmap`` from 0 to ``vmax`` (default: the largest
    speed); returns the colours and the vmax used."""
    import matplotlib

    speed = np.hypot(velocity[:, 0], velocity[:, 1]) if len(velocity) else np.zeros(0)
    top = float(vmax) if vmax else (float(speed.max()) if len(speed) else 0.0)
    scale = top if top > 0 else 1.0
    return matplotlib.colormaps[cmap](np.clip(speed / scale, 0.0, 1.0)), top


def uniform_colours(n: int, colour=NEUTRAL) -> np.ndarray:
    return np.tile(_rgba(colour), (n, 1))


def default_limits(walls: np.ndarray | None, positions: np.ndarray | None = None,
                   radii: np.ndarray | None = None, margin: float = 0.05
                   ) -> tuple[float, float, float, float]:
    """(xmin, xmax, ymin, ymax) (m): the bounding box of the walls and of the particles (radii
    included), enlarged by ``margin`` of its larger side on every side."""
    pts = []
    if walls is not None and len(walls):
        pts.append(np.asarray(walls, float).reshape(-1, 2))
    if positions is not None and len(positions):
        r = np.zeros(len(positions)) if radii is None else np.asarray(radii, float)
        p = np.asarray(positions, float).reshape(-1, 2)
        pts.append(p - r[:, None])
        pts.append(p + r[:, None])
    if not pts:
        return (-1.0, 1.0, -1.0, 1.0)
    a = np.concatenate(pts)
    lo, hi = a.min(axis=0), a.max(axis=0)
    size = float(max(hi - lo)) or 1.0
    m = margin * size
    return (float(lo[0] - m), float(hi[0] + m), float(lo[1] - m), float(hi[1] + m))


def wall_segments(a: np.ndarray, b: np.ndarray, active: np.ndarray | None = None) -> np.ndarray:
    """(S, 2, 2) segments from end points a, b, dropping removed ones (active == 0)."""
    segs = np.stack([np.asarray(a, float), np.asarray(b, float)], axis=1)
    if active is not None:
        segs = segs[np.asarray(active) != 0]
    return segs


def render_frame(target, positions: np.ndarray, radii: np.ndarray, colours=None,
                 walls: np.ndarray | None = None, forces=None, title: str | None = None,
                 limits: tuple[float, float, float, float] | None = None, size_px: int = 800,
                 dpi: int = 100, force_width: float = 3.0, wall_width: float = 1.5,
                 background: str = "white"):
    """Draw disks (centres ``positions`` (N, 2) m, ``radii`` (N,) m, ``colours`` RGBA (N, 4) or
    one colour), wall segments ``walls`` (S, 2, 2) and optional force chains ``forces`` =
    (segments (K, 2, 2) from centre to centre, magnitudes (K,) N; line width
    ``force_width * |f| / max |f|`` points).

    ``target`` is a matplotlib Axes (drawn into, returned) or a file path: then a figure of
    ``size_px`` pixels wide (height from the aspect of ``limits``) is written at ``dpi`` and the
    path returned. ``limits`` = (xmin, xmax, ymin, ymax) m, default ``default_limits``.
    """
    from matplotlib.collections import EllipseCollection, LineCollection

    positions = np.asarray(positions, float).reshape(-1, 2)
    radii = np.asarray(radii, float).reshape(-1)
    if limits is None:
        limits = default_limits(walls, positions, radii)
    xmin, xmax, ymin, ymax = (float(v) for v in limits)
    if not (xmax > xmin and ymax > ymin):
        raise ValueError(f"limits must be (xmin, xmax, ymin, ymax) with xmax > xmin and "
                         f"ymax > ymin, got {tuple(limits)}")
    path = None
    if isinstance(target, (str, Path)):
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure

        path = Path(target)
        title_px = 26 if title else 0
        width_px = int(size_px)
        plot_h = max(1, round(width_px * (ymax - ymin) / (xmax - xmin)))
        height_px = plot_h + title_px
        fig = Figure(figsize=(width_px / dpi, height_px / dpi), dpi=dpi, facecolor=background)
        FigureCanvasAgg(fig)
        ax = fig.add_axes((0.0, 0.0, 1.0, plot_h / height_px))
        ax.set_axis_off()
        if title:
            fig.text(0.5, 1.0 - 0.5 * title_px / height_px, title, ha="center", va="center",
                     fontsize=10)
        px_per_m = width_px / (xmax - xmin)
    else:
        ax = target
        fig = ax.figure
        bbox = ax.get_window_extent()
        px_per_m = max(bbox.width, 1.0) / (xmax - xmin)
    ax.set_facecolor(background)
    ax.set_xlim(xmin, xmax)
    ax.set_ylim(ymin, ymax)
    ax.set_aspect("equal", adjustable="box")
    n = len(positions)
    if colours is None:
        colours = uniform_colours(n)
    elif isinstance(colours, str) or np.ndim(colours) == 1:
        colours = uniform_colours(n, colours)
    if n:
        # thin dark outlines only while disks are big enough on screen to show them
        outline = 2.0 * float(radii.min()) * px_per_m > 5.0
        ax.add_collection(EllipseCollection(
            2.0 * radii, 2.0 * radii, np.zeros(n), units="xy", offsets=positions,
            offset_transform=ax.transData, facecolors=colours,
            edgecolors="#303030" if outline else "none", linewidths=0.3 if outline else 0.0,
            zorder=1))
    if forces is not None:
        segs, mag = forces
        mag = np.abs(np.asarray(mag, float))
        if len(mag) and mag.max() > 0:
            keep = mag > 0
            ax.add_collection(LineCollection(
                np.asarray(segs, float)[keep], linewidths=force_width * mag[keep] / mag.max(),
                colors="#c0152f", capstyle="round", zorder=2))
    if walls is not None and len(walls):
        ax.add_collection(LineCollection(np.asarray(walls, float), linewidths=wall_width,
                                         colors="black", zorder=3))
    if path is None:
        return ax
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=dpi, facecolor=background)
    return path
