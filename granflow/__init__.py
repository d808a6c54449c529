"""granflow: a plugin-driven numba DEM framework for granular materials."""
__version__ = "0.1.0"
