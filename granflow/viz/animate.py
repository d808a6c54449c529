"""Assemble PNG frames into an animation: GIF with Pillow, MP4 through matplotlib's ffmpeg
writer when an ffmpeg executable is installed (otherwise a GIF, with a note saying so)."""
from __future__ import annotations

import shutil
from collections.abc import Sequence
from pathlib import Path


def ffmpeg_available() -> bool:
    from matplotlib.animation import FFMpegWriter

    return shutil.which("ffmpeg") is not None and FFMpegWriter.isAvailable()


def write_gif(frames: Sequence[str | Path], out: str | Path, fps: float = 10.0) -> Path:
    """Frames (image files, in order) into a looping GIF at ``fps`` frames per second. Palette
    PNGs (the ``pictures`` default) are taken as they are; other frames are reduced to an
    adaptive 256-colour palette (held in memory: ~1 byte per pixel per frame)."""
    from PIL import Image

    if not frames:
        raise ValueError("no frames to animate")
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    images = []
    for f in frames:
        with Image.open(f) as im:
            if im.mode == "P" and "transparency" not in im.info:
                im.load()
                images.append(im.copy())
            else:
                images.append(im.convert("RGB").convert("P", palette=Image.Palette.ADAPTIVE))
    duration = max(20, round(1000.0 / fps))  # ms; browsers slow down anything shorter
    images[0].save(out, save_all=True, append_images=images[1:], duration=duration, loop=0,
                   optimize=False, disposal=1)
    return out


def write_mp4(frames: Sequence[str | Path], out: str | Path, fps: float = 10.0,
              dpi: int = 100) -> Path:
    """Frames into an H.264 MP4 with matplotlib's ``FFMpegWriter`` (needs ffmpeg)."""
    import numpy as np
    from matplotlib.animation import FFMpegWriter
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    from PIL import Image

    if not frames:
        raise ValueError("no frames to animate")
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    with Image.open(frames[0]) as im:
        first = np.asarray(im.convert("RGB"))
    h, w = first.shape[:2]
    # H.264 with yuv420p wants even dimensions
    w2, h2 = w + (w % 2), h + (h % 2)
    fig = Figure(figsize=(w2 / dpi, h2 / dpi), dpi=dpi)
    FigureCanvasAgg(fig)
    ax = fig.add_axes((0.0, 0.0, 1.0, 1.0))
    ax.set_axis_off()
    shown = ax.imshow(_padded(first, h2, w2), interpolation="nearest")
    writer = FFMpegWriter(fps=fps, extra_args=["-pix_fmt", "yuv420p"])
    with writer.saving(fig, str(out), dpi):
        for f in frames:
            with Image.open(f) as im:
                shown.set_data(_padded(np.asarray(im.convert("RGB")), h2, w2))
            writer.grab_frame()
    return out


def _padded(a, h: int, w: int):
    import numpy as np

    if a.shape[0] == h and a.shape[1] == w:
        return a
    out = np.full((h, w, a.shape[2]), 255, a.dtype)
    hh, ww = min(h, a.shape[0]), min(w, a.shape[1])
    out[:hh, :ww] = a[:hh, :ww]
    return out


def assemble(frames: Sequence[str | Path], out_stem: str | Path, fmt: str = "gif",
             fps: float = 10.0) -> tuple[Path, str | None]:
    """Write ``out_stem`` + ".gif" or ".mp4"; returns (path written, note). The note is set when
    mp4 was asked for but ffmpeg is missing and a GIF was written instead."""
    stem = Path(out_stem)
    if fmt == "mp4":
        if ffmpeg_available():
            return write_mp4(frames, Path(f"{stem}.mp4"), fps), None
        path = write_gif(frames, Path(f"{stem}.gif"), fps)
        return path, "mp4 requested but no ffmpeg executable was found: wrote a GIF instead"
    if fmt == "gif":
        return write_gif(frames, Path(f"{stem}.gif"), fps), None
    raise ValueError(f"animation format '{fmt}': allowed gif, mp4")
