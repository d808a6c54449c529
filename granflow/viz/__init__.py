"""Pictures of runs: particle frames (``frames``), animations assembled from them (``animate``)
and discharge curves read from HDF5 outputs (``flow_curves``). Everything renders with
matplotlib's Agg backend (no display needed) and never imports pyplot's global state."""
from __future__ import annotations

from granflow.viz.frames import (
    colours_by_layer,
    colours_by_material,
    colours_by_speed,
    default_limits,
    layer_index,
    render_frame,
)

__all__ = ["colours_by_layer", "colours_by_material", "colours_by_speed", "default_limits",
           "layer_index", "render_frame"]
