"""granflow's version (its own module, so that any part of the package can name it without
importing the package root, which re-exports the Python API)."""
__version__ = "0.1.0"
