"""Parameter studies: one base config, parameters varied over a grid or zipped lists (and seed
replicas), every run executed on Dask distributed (a LocalCluster by default) with its own
output, a summary table and overlay plots. See docs/sweeps.md.

``spec`` reads sweep files and expands them into runs; ``execute`` validates, runs and
summarises them. Neither imports numba at import time (dask workers import this package to
unpickle their task, before the shared numba cache directory is set).
"""
from granflow.sweep.spec import Run, Sweep, SweepError, SweepSpec, load_sweep

__all__ = ["Run", "Sweep", "SweepError", "SweepSpec", "load_sweep"]
