"""Sampling-interval parameters shared by the built-in diagnostics."""
from __future__ import annotations

from pydantic import Field, model_validator

from granflow.plugin_api import FiniteFloat, Integer, PluginParams


class IntervalParams(PluginParams):
    every: FiniteFloat | None = Field(None, gt=0, description="sampling interval (s of simulated time)",
                                json_schema_extra={"unit": "s"})
    every_steps: Integer | None = Field(None, gt=0, description="sampling interval in steps")

    @model_validator(mode="after")
    def _one_interval(self):
        if self.every is not None and self.every_steps is not None:
            raise ValueError("give every (s) or every_steps, not both")
        return self

    def steps(self, dt: float, default_steps: int) -> int:
        if self.every_steps is not None:
            return self.every_steps
        if self.every is not None:
            return max(1, round(self.every / dt))
        return default_steps


def ordered_x_range(v):
    """Validator of an optional ``x_range`` [x_min, x_max] (m): x_min < x_max."""
    if v is not None and not v[0] < v[1]:
        raise ValueError(f"x_range {list(v)}: must be [x_min, x_max] with x_min < x_max")
    return v
