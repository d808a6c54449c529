"""PNG pictures of the particles during the run (2D), optionally assembled into an animation.

One frame at the start and one every interval (default n_steps / 100), written as
``frame_00000.png``, ``frame_00001.png``, ... into ``directory`` (default: next to the output
file, ``<output stem>_frames``), as 8-bit palette PNGs (``palette``; about a fifth of the RGBA
size). Frames are drawn in a worker process while the run goes on (``background``; see
granflow/viz/background.py: a renderer that fails never loses the run, its frames are drawn in
the run's process instead). Each frame has the run's title and the time, a scale bar in metres
and, coloured by speed, a colour bar. Colours (``colour_by``):

- ``layer``: ``layers`` horizontal bands by each particle's height at the start, neighbours in
  contrasting colours, each band its own colour up to 20 layers, so a funnel (core) flow shows
  as bands bent downwards;
- ``speed``: |v| (m/s) on viridis from 0 to ``speed_max``, the same scale in every frame
  (default: sqrt(2 |g| H), the speed of a fall over the frame's height H; without gravity
  the largest speed of the first frame in which anything moves);
- ``material``: one colour per material; ``none``: all grey.

Walls are black lines (removed walls are not drawn); ``contact_forces`` adds the force chains:
a red line between the centres of every pair of contacting particles (and from a particle's
centre to its contact point on a wall), of width proportional to |f| / max |f| in the frame.
The axes ``limits`` ([x_min, x_max, y_min, y_max], m) are fixed for all frames (default: the
bounding box of the walls and the particles at the start, plus a 5 % margin). ``animation``
(gif with Pillow; mp4 through matplotlib's ffmpeg writer when ffmpeg is installed, else a gif
and a note in the report) is assembled at the end of the run as ``animation.gif`` /
``animation.mp4`` in the frames directory, at ``fps`` frames per second.
"""
from __future__ import annotations

import tempfile
from pathlib import Path
from typing import Literal

import numpy as np
from granflow_plugins.diagnostics._interval import IntervalParams
from pydantic import Field, field_validator

from granflow.plugin_api import Diagnostic, FiniteFloat, Integer


class PicturesParams(IntervalParams):
    kind: Literal["pictures"] = "pictures"
    directory: str | None = Field(
        None, description="folder for the frames (default: '<output stem>_frames' next to the "
        "output file; required when the run writes no output)", json_schema_extra={"unit": "-"})
    colour_by: Literal["layer", "speed", "material", "none"] = Field(
        "layer", description="disk colours: horizontal layers at the start, speed, material, "
        "or none", json_schema_extra={"unit": "-"})
    layers: Integer = Field(8, ge=1, le=1000, description="number of horizontal layers "
                        "(colour_by: layer)", json_schema_extra={"unit": "1"})
    speed_max: FiniteFloat | None = Field(
        None, gt=0, description="speed at the top of the colour scale, the same in every "
        "frame (colour_by: speed; default: sqrt(2 |g| H), a fall over the frame's height H)",
        json_schema_extra={"unit": "m/s"})
    contact_forces: bool = Field(False, description="draw force chains (lines between the "
                                 "centres of contacting particles, and from a centre to its "
                                 "wall contact; width ~ |f|)", json_schema_extra={"unit": "-"})
    size_px: Integer = Field(800, ge=32, le=16000, description="frame width (the height follows "
                         "from the limits)", json_schema_extra={"unit": "px"})
    dpi: Integer = Field(100, ge=10, le=1200, description="resolution the frame is rendered at "
                     "(sets the size of text and line widths relative to the frame)",
                     json_schema_extra={"unit": "1/inch"})
    limits: tuple[FiniteFloat, FiniteFloat, FiniteFloat, FiniteFloat] | None = Field(
        None, description="[x_min, x_max, y_min, y_max] of every frame (default: bounding box "
        "of the walls and particles at the start, plus 5 %)", json_schema_extra={"unit": "m"})
    animation: Literal["none", "gif", "mp4"] = Field(
        "none", description="assemble the frames at the end of the run", json_schema_extra={
            "unit": "-"})
    fps: FiniteFloat = Field(10.0, gt=0, le=240, description="frames per second of the animation",
                       json_schema_extra={"unit": "1/s"})
    background: bool = Field(True, description="draw the frames in a worker process while the "
                             "run goes on (false: in the run's process)",
                             json_schema_extra={"unit": "-"})
    palette: bool = Field(True, description="write 8-bit palette PNGs (false: RGBA)",
                          json_schema_extra={"unit": "-"})

    @field_validator("limits")
    @classmethod
    def _limits(cls, v):
        if v is not None and not (v[0] < v[1] and v[2] < v[3]):
            raise ValueError(f"limits {list(v)}: must be [x_min, x_max, y_min, y_max] with "
                             "x_min < x_max and y_min < y_max")
        return v


_CONFORMANCE_DIR = str(Path(tempfile.gettempdir()) / "granflow-conformance-pictures")


class Pictures(Diagnostic):
    """PNG frames of the particles (and an optional animation)."""

    name = "pictures"
    Params = PicturesParams
    state_attrs = ("directory", "limits", "layer", "frames", "animation_path", "notes",
                   "speed_top")
    examples = ({"params": {"every_steps": 500, "directory": _CONFORMANCE_DIR,
                            "size_px": 200}},
                {"params": {"every_steps": 750, "directory": _CONFORMANCE_DIR, "size_px": 160,
                            "colour_by": "speed", "contact_forces": True}})

    def __init__(self, params, sim):
        super().__init__(params, sim)
        self.interval_steps = params.steps(sim.dt, max(1, sim.n_steps // 100))
        self.directory: str | None = None
        self.limits: tuple[float, float, float, float] | None = None
        self.layer = np.zeros(0, np.int64)  # config order
        self.frames: list[str] = []
        self.animation_path: str | None = None
        self.notes: list[str] = []
        self.speed_top: float | None = params.speed_max
        self.queue = None  # FrameQueue, made at the first frame (not part of the state)
        self.table = False  # the fixed PNG palette (RGB rows) or False
        self.timing: list[str] = []  # for the report: where the frames' wall time went

    def _resolve_directory(self, sim) -> Path:
        if self.params.directory is not None:
            return Path(self.params.directory)
        out = getattr(sim, "out", None)
        if out is None or getattr(out, "path", None) is None:
            raise ValueError("pictures: directory is required when the run writes no output "
                             "file (give the diagnostic's 'directory', or run with -o OUT.h5)")
        p = Path(out.path)
        return p.parent / f"{p.stem}_frames"

    def start(self, sim):
        from granflow.viz.frames import default_limits, free_fall_speed, layer_index

        st = sim.state
        if st.pos.shape[1] != 2:
            raise ValueError("pictures: draws 2D runs; for a 3D run write snapshots and open "
                             "them in ParaView (see 'granflow export')")
        d = self._resolve_directory(sim)
        d.mkdir(parents=True, exist_ok=True)
        self.directory = str(d)
        y0 = sim.in_config_order(st.pos[:, 1])
        self.layer = layer_index(y0, self.params.layers)
        if self.params.limits is not None:
            self.limits = tuple(float(v) for v in self.params.limits)
        else:
            walls = self.walls(sim)
            self.limits = default_limits(walls if len(walls) else None, st.pos, st.rad)
        if self.speed_top is None:
            self.speed_top = free_fall_speed(self.limits, sim.cfg.gravity)
        self.sample(sim)

    @staticmethod
    def walls(sim) -> np.ndarray:
        """(S, 2, 2) wall segments present now (m; 2D)."""
        from granflow.viz.frames import wall_segments

        st = sim.state
        return wall_segments(st.wa, st.wb, st.wact)

    def _colours(self, sim):
        from granflow.viz import frames as fr

        st = sim.state
        mode = self.params.colour_by
        if mode == "layer":
            return fr.colours_by_layer(self.layer[sim.ids]), None
        if mode == "speed":
            c, top = fr.colours_by_speed(st.vel, self.speed_top)
            if self.speed_top is None and top > 0:  # no gravity: the first moving frame's
                self.speed_top = top
            return c, (fr.SPEED_CMAP, 0.0, top if top > 0 else 1.0, "speed |v| (m/s)")
        if mode == "material":
            return fr.colours_by_material(st.mat), None
        return fr.uniform_colours(len(st.pos)), None

    @classmethod
    def capabilities(cls, params) -> frozenset[str]:
        return frozenset({"contact_forces"}) if params.contact_forces else frozenset()

    @staticmethod
    def force_chains(sim):
        """(segments (K, 2, 2), |f| (K,)) of the active contacts: ball-ball from centre to
        centre (j's periodic image across a periodic boundary), ball-wall from the centre to
        the closest point of the wall segment."""
        st = sim.state
        c = sim.contact_network()
        i, j = c["i"], c["j"]
        segs = [np.stack([st.pos[i], st.pos[j] + c["shift"]], axis=1)]
        mags = [np.hypot(c["force"][:, 0], c["force"][:, 1])]
        if len(c["wall_i"]):
            wi, w, wf = c["wall_i"], c["wall_row"], c["wall_force"]
            p, a, b = st.pos[wi], st.wa[w], st.wb[w]
            e = b - a
            s = np.clip(np.einsum("kj,kj->k", p - a, e)
                        / np.maximum(np.einsum("kj,kj->k", e, e), 1e-300), 0.0, 1.0)
            segs.append(np.stack([p, a + s[:, None] * e], axis=1))
            mags.append(np.hypot(wf[:, 0], wf[:, 1]))
        return np.concatenate(segs), np.concatenate(mags)

    def sample(self, sim):
        from granflow.viz.background import FrameQueue

        st = sim.state
        colours, bar = self._colours(sim)
        forces = self.force_chains(sim) if self.params.contact_forces else None
        path = Path(self.directory) / f"frame_{len(self.frames):05d}.png"
        title = f"t = {sim.time:.4f} s"
        if sim.cfg.title:
            title = f"{sim.cfg.title}\n{title}"
        job = {"positions": st.pos.copy(), "radii": st.rad.copy(), "colours": colours,
               "walls": self.walls(sim), "forces": forces, "title": title,
               "limits": self.limits, "size_px": self.params.size_px, "dpi": self.params.dpi,
               "colour_bar": bar}
        if self.queue is None:
            self.queue = FrameQueue(background=self.params.background)
            self.table = self._palette() if self.params.palette else False
        job["palette"] = self.table
        self.queue.submit(path, job)
        self.frames.append(str(path))

    def _palette(self):
        """The run's fixed PNG palette: the colours this colouring can use (the colour map's,
        for speed), so a value has the same colour in every frame."""
        import matplotlib

        from granflow.viz import frames as fr

        mode = self.params.colour_by
        shades = 3
        if mode == "speed":  # 40 steps of the colour map, edges in 2 shades: 237 colours
            colours = matplotlib.colormaps[fr.SPEED_CMAP](np.linspace(0.0, 1.0, 40))
            shades = 2
        elif mode == "layer":
            colours = fr.layer_palette(min(self.params.layers, len(fr.LAYER_COLOURS)))
        elif mode == "material":
            colours = np.array([fr._rgba(c) for c in fr.MATERIAL_COLOURS])
        else:
            colours = fr.uniform_colours(1)
        return fr.frame_palette(np.vstack([colours, fr._rgba("#c0152f")]), shades=shades)

    def write(self, sim, out):
        """At a checkpoint: every frame taken so far is written before the state is saved."""
        if self.queue is not None:
            self.queue.drain()

    def finish(self, sim, out):
        if self.queue is not None:
            self.queue.close()
            self.notes += self.queue.notes
            failed = set(self.queue.failed)
            self.frames = [f for f in self.frames if f not in failed]
            where = "a worker process" if self.params.background else "the run's process"
            self.timing = [f"frames drawn in {where}; the run spent {self.queue.seconds:.2f} s "
                           "on them" + (" (waiting for the worker)" if self.params.background
                                        else "")]
            self.queue = None
        if self.params.animation == "none" or not self.frames or self.animation_path:
            return
        import time

        from granflow.viz.animate import assemble

        t0 = time.perf_counter()
        path, note = assemble(self.frames, Path(self.directory) / "animation",
                              self.params.animation, self.params.fps)
        self.timing.append(f"{self.params.animation} assembled in "
                           f"{time.perf_counter() - t0:.2f} s")
        self.animation_path = str(path)
        if note:
            self.notes.append(note)

    def measured(self):
        return {"pictures.frames": float(len(self.frames))}

    def report(self):
        if not self.frames:
            return []
        lines = [f"pictures: {len(self.frames)} frames in {self.directory}"]
        if self.animation_path:
            lines.append(f"pictures: animation {self.animation_path}")
        lines += [f"pictures: {n}" for n in self.notes]
        if self.timing:
            lines.append("pictures: " + "; ".join(self.timing))
        return lines
