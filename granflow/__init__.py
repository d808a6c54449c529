"""granflow: a plugin-driven numba DEM framework for granular materials.

The Python interface (docs/python-api.md) is re-exported here: ``granflow.load_config``,
``granflow.Simulation``, ``granflow.Results`` (from ``granflow.api``) and
``granflow.ConfigError``. They are imported on first use, so that ``import granflow`` (and the
command line) stays quick.
"""
from granflow._version import __version__

__all__ = ["ConfigError", "Results", "Simulation", "__version__", "load_config"]


def __getattr__(name: str):
    if name in ("load_config", "Simulation", "Results"):
        from granflow import api

        return getattr(api, name)
    if name == "ConfigError":
        from granflow.config.loader import ConfigError

        return ConfigError
    raise AttributeError(f"module 'granflow' has no attribute {name!r}")
