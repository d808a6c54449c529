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
# neighbouring layers always contrast and a funnel (core) flow shows as bands bent downwards;
# 20 distinct colours (the first 8 are the classic set), so up to 20 layers each has its own
LAYER_COLOURS = ("#1f4e9c", "#f2c14e", "#b5332e", "#9fd3e6", "#2e7d32", "#f4a3a8", "#5b3a8c",
                 "#d9d9d9", "#8c510a", "#c7e9c0", "#01665e", "#fdb863", "#7a0177", "#c2a5cf",
                 "#404040", "#80cdc1", "#b35806", "#e5d8bd", "#737300", "#fbe5f0")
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


def layer_palette(layers: int) -> np.ndarray:
    """RGBA (layers, 4): the colour of each of ``layers`` layers (``LAYER_COLOURS``, dark and
    light alternating; all distinct up to 20 layers, beyond that every 20th shares one)."""
    table = np.array([_rgba(c) for c in LAYER_COLOURS])
    return table[np.arange(max(int(layers), 1)) % len(table)]


def colours_by_layer(index: np.ndarray) -> np.ndarray:
    """RGBA (N, 4) for layer indices (0 = lowest), from ``LAYER_COLOURS``."""
    table = np.array([_rgba(c) for c in LAYER_COLOURS])
    return table[np.asarray(index, np.int64) % len(table)]


def colours_by_material(material: np.ndarray) -> np.ndarray:
    """RGBA (N, 4) for material indices (a qualitative palette)."""
    table = np.array([_rgba(c) for c in MATERIAL_COLOURS])
    return table[np.asarray(material, np.int64) % len(table)]


SPEED_CMAP = "viridis"


def free_fall_speed(limits: tuple[float, float, float, float], gravity) -> float | None:
    """sqrt(2 |g| H) (m/s): the speed of a fall from rest over the frame's height H (m), the
    fixed top of the speed colour scale when none is given (None without gravity)."""
    g = float(np.linalg.norm(np.asarray(gravity, float)))
    h = float(limits[3] - limits[2])
    return float(np.sqrt(2.0 * g * h)) if g > 0 and h > 0 else None


def colours_by_speed(velocity: np.ndarray, vmax: float | None = None,
                     cmap: str = SPEED_CMAP) -> tuple[np.ndarray, float]:
    """RGBA (N, 4) by speed |v| (m/s, all components) on ``cmap`` from 0 to ``vmax`` (default:
    the largest speed); returns the colours and the vmax used."""
    import matplotlib

    velocity = np.asarray(velocity, float)
    speed = np.linalg.norm(velocity, axis=1) if len(velocity) else np.zeros(0)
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


def scale_length(width_m: float) -> float:
    """A round length (1, 2 or 5 x 10^k m) of at most a fifth of ``width_m``, for a scale bar."""
    target = 0.2 * width_m
    k = np.floor(np.log10(target))
    for m in (5.0, 2.0, 1.0):
        if m * 10.0**k <= target:
            return float(m * 10.0**k)
    return float(10.0**k)


def _scale_bar(ax, limits) -> None:
    """A black bar of ``scale_length`` metres in the lower left corner, labelled in m."""
    from matplotlib.offsetbox import AnchoredOffsetbox, AuxTransformBox, HPacker, TextArea
    from matplotlib.patches import Rectangle

    length = scale_length(limits[1] - limits[0])
    bar = AuxTransformBox(ax.transData)
    bar.add_artist(Rectangle((0, 0), length, 0.012 * (limits[1] - limits[0]), fc="black",
                             ec="none"))
    box = HPacker(children=[bar, TextArea(f"{length:g} m", textprops={"fontsize": 8})],
                  align="center", pad=0, sep=4)
    ax.add_artist(AnchoredOffsetbox("lower left", child=box, pad=0.3, borderpad=0.4,
                                    frameon=True, prop={"size": 8}))


def _colour_bar(fig, rect, spec) -> None:
    """A horizontal colour bar in ``rect`` (figure fraction): spec = (cmap, vmin, vmax, label)."""
    import matplotlib
    from matplotlib.colorbar import Colorbar
    from matplotlib.colors import Normalize

    cmap, vmin, vmax, label = spec
    cax = fig.add_axes(rect)
    bar = Colorbar(cax, cmap=matplotlib.colormaps[cmap], norm=Normalize(vmin, vmax),
                   orientation="horizontal")
    bar.set_label(label, fontsize=8)
    cax.tick_params(labelsize=7)


def frame_palette(colours, shades: int = 3, greys: int = 32) -> np.ndarray:
    """RGB (<= 256, 3) uint8: a fixed palette for frames drawn in ``colours`` (RGB(A) rows, 0..1):
    each colour, its blends with white and with the disk outline at ``shades`` steps (the
    antialiased edges), and ``greys`` grey levels (walls, text, background). Every frame of a
    run quantized to the same palette shows the same colour for the same value."""
    c = np.asarray(colours, float).reshape(-1, np.shape(colours)[-1])[:, :3]
    outline = _rgba("#303030")[:3]
    rows = [c]
    for k in range(1, shades + 1):
        w = k / (shades + 1)
        rows += [c * (1 - w) + w, c * (1 - w) + w * outline]
    rows.append(np.repeat(np.linspace(0.0, 1.0, greys)[:, None], 3, axis=1))
    table = np.unique(np.round(np.concatenate(rows) * 255).astype(np.uint8), axis=0)
    if len(table) > 256:
        raise ValueError(f"frame_palette: {len(table)} colours, a PNG palette holds 256 "
                         "(give fewer colours or shades)")
    return table


def save_png(fig, path: Path, dpi: int, palette=True) -> None:
    """Write the figure. A ``.png`` with ``palette`` is an 8-bit indexed PNG (about a quarter
    of the RGBA file): ``palette`` True chooses 256 colours per frame (median cut), an RGB
    table (``frame_palette``) maps every pixel to its nearest entry, the same in every frame;
    no dithering. ``palette`` False (or another format): the figure as matplotlib writes it."""
    if palette is False or palette is None or path.suffix.lower() != ".png":
        fig.savefig(path, dpi=dpi, facecolor=fig.get_facecolor())
        return
    from PIL import Image

    fig.canvas.draw()
    rgb = Image.fromarray(np.ascontiguousarray(np.asarray(fig.canvas.buffer_rgba())[..., :3]))
    if palette is True:
        img = rgb.quantize(256, method=Image.Quantize.MEDIANCUT, dither=Image.Dither.NONE)
    else:
        table = np.asarray(palette, np.uint8).reshape(-1, 3)
        pal = Image.new("P", (1, 1))
        pal.putpalette(np.concatenate([table, np.repeat(table[-1:], 256 - len(table), 0)])
                       .ravel().tolist())
        img = rgb.quantize(palette=pal, dither=Image.Dither.NONE)
    img.save(path, optimize=False)


def render_frame(target, positions: np.ndarray, radii: np.ndarray, colours=None,
                 walls: np.ndarray | None = None, forces=None, title: str | None = None,
                 limits: tuple[float, float, float, float] | None = None, size_px: int = 800,
                 dpi: int = 100, force_width: float = 3.0, wall_width: float = 1.5,
                 background: str = "white", scale_bar: bool = True,
                 colour_bar: tuple[str, float, float, str] | None = None,
                 palette=True):
    """Draw disks (centres ``positions`` (N, 2) m, ``radii`` (N,) m, ``colours`` RGBA (N, 4) or
    one colour), wall segments ``walls`` (S, 2, 2) and optional force chains ``forces`` =
    (segments (K, 2, 2) from centre to centre, magnitudes (K,) N; line width
    ``force_width * |f| / max |f|`` points), with a scale bar in metres (``scale_bar``).

    ``target`` is a matplotlib Axes (drawn into, returned) or a file path: then a figure of
    ``size_px`` pixels wide (height from the aspect of ``limits``, plus a band for the title
    and one for ``colour_bar`` = (cmap, vmin, vmax, label), e.g. the fixed speed scale) is
    written at ``dpi`` (a ``.png`` as an 8-bit palette PNG unless ``palette`` is False; an RGB
    table from ``frame_palette`` fixes the palette, see ``save_png``) and the path returned.
    ``limits`` = (xmin, xmax, ymin, ymax) m, default ``default_limits``.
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
        lines = title.count("\n") + 1 if title else 0
        title_px = 26 + 15 * (lines - 1) if title else 0
        bar_px = 56 if colour_bar is not None else 0
        width_px = int(size_px)
        plot_h = max(1, round(width_px * (ymax - ymin) / (xmax - xmin)))
        height_px = plot_h + title_px + bar_px
        fig = Figure(figsize=(width_px / dpi, height_px / dpi), dpi=dpi, facecolor=background)
        FigureCanvasAgg(fig)
        ax = fig.add_axes((0.0, bar_px / height_px, 1.0, plot_h / height_px))
        ax.set_axis_off()
        if title:
            fig.text(0.5, 1.0 - 0.5 * title_px / height_px, title, ha="center", va="center",
                     fontsize=10, linespacing=1.3)
        if colour_bar is not None:
            _colour_bar(fig, (0.25, 36 / height_px, 0.5, 12 / height_px), colour_bar)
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
    if scale_bar:
        _scale_bar(ax, (xmin, xmax, ymin, ymax))
    if path is None:
        return ax
    path.parent.mkdir(parents=True, exist_ok=True)
    save_png(fig, path, dpi, palette)
    return path
