"""Polygons and particle generation (pure numpy / numba / pydantic; no engine imports).

- :mod:`granflow.geometry.polygon`: area, containment, distance and intersection of polygons.
- :mod:`granflow.geometry.generate`: random sequential addition with radius expansion.

The thesis' hopper (``geometry: {kind: hopper}``) is a study: :mod:`granflow.studies.hopper`.
"""
from granflow.geometry.generate import (
    GenerateSpec,
    GenerationError,
    GenerationResult,
    ListRadius,
    NormalRadius,
    RadiusDistribution,
    UniformRadius,
    generate,
)

__all__ = ["GenerateSpec", "GenerationError", "GenerationResult", "ListRadius", "NormalRadius",
           "RadiusDistribution", "UniformRadius", "generate"]
