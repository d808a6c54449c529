"""PNG pictures of the particles during the run, optionally assembled into an animation.

One frame at the start and one every interval (default n_steps / 100), written as
``frame_00000.png``, ``frame_00001.png``, ... into ``directory`` (default: next to the output
file, ``<output stem>_frames``). Colours (``colour_by``):

- ``layer``: ``layers`` horizontal bands by each particle's height at the start, in
  alternating contrasting colours, so a funnel (core) flow shows as bands bent downwards;
- ``speed``: |v| (m/s) on viridis from 0 to ``speed_max`` (default: each frame's largest);
- ``material``: one colour per material; ``none``: all grey.

Walls are black lines (removed walls are not drawn); ``contact_forces`` adds the force chains:
a red line between the centres of every pair of contacting particles (and from a particle's
centre to its contact point on a wall), of width proportional to |f| / max |f| in the frame.
The axes ``limits`` ([x_min, x_max, y_min, y_max], m) are fixed for all frames (default: the
bounding box of the walls and the particles at the start, plus a 5 % margin).
``animation`` (gif with Pillow; mp4 through matplotlib's ffmpeg writer when ffmpeg is
installed, else a gif and a note in the report) is assembled at the end of the run as
``animation.gif`` / ``animation.mp4`` in the frames directory, at ``fps`` frames per second.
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
        None, gt=0, description="speed at the top of the colour scale (colour_by: speed; "
        "default: each frame's largest speed)", json_schema_extra={"unit": "m/s"})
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
    state_attrs = ("directory", "limits", "layer", "frames", "animation_path", "notes")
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
        from granflow.viz.frames import default_limits, layer_index, wall_segments

        st = sim.state
        d = self._resolve_directory(sim)
        d.mkdir(parents=True, exist_ok=True)
        self.directory = str(d)
        y0 = sim.in_config_order(st.pos[:, 1])
        self.layer = layer_index(y0, self.params.layers)
        if self.params.limits is not None:
            self.limits = tuple(float(v) for v in self.params.limits)
        else:
            walls = wall_segments(st.wa, st.wb, st.wact)
            self.limits = default_limits(walls if len(walls) else None, st.pos, st.rad)
        self.sample(sim)

    def _colours(self, sim):
        from granflow.viz import frames as fr

        st = sim.state
        mode = self.params.colour_by
        if mode == "layer":
            return fr.colours_by_layer(self.layer[sim.ids]), ""
        if mode == "speed":
            c, top = fr.colours_by_speed(st.vel, self.params.speed_max)
            return c, f", colour: speed 0 .. {top:.3g} m/s"
        if mode == "material":
            return fr.colours_by_material(st.mat), ""
        return fr.uniform_colours(len(st.pos)), ""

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
        from granflow.viz.frames import render_frame, wall_segments

        st = sim.state
        colours, extra = self._colours(sim)
        forces = self.force_chains(sim) if self.params.contact_forces else None
        path = Path(self.directory) / f"frame_{len(self.frames):05d}.png"
        render_frame(path, st.pos, st.rad, colours, wall_segments(st.wa, st.wb, st.wact),
                     forces=forces, title=f"t = {sim.time:.5g} s{extra}", limits=self.limits,
                     size_px=self.params.size_px, dpi=self.params.dpi)
        self.frames.append(str(path))

    def finish(self, sim, out):
        if self.params.animation == "none" or not self.frames or self.animation_path:
            return
        from granflow.viz.animate import assemble

        path, note = assemble(self.frames, Path(self.directory) / "animation",
                              self.params.animation, self.params.fps)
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
        return lines
