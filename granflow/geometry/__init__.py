"""Geometry builders and particle generation (pure numpy / numba / pydantic; no engine imports).

- :mod:`granflow.geometry.polygon`: area, containment, distance and intersection of polygons.
- :mod:`granflow.geometry.hopper`: the thesis' hopper with insert and baffle (walls, regions).
- :mod:`granflow.geometry.generate`: random sequential addition with radius expansion.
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
from granflow.geometry.hopper import HopperGeometry

__all__ = ["GenerateSpec", "GenerationError", "GenerationResult", "HopperGeometry", "ListRadius",
           "NormalRadius", "RadiusDistribution", "UniformRadius", "generate"]
