"""Dask is an optional extra (``granflow[sweep]``): without it, ``granflow sweep`` stops before
running anything with the install command, and ``--dry-run`` still works."""
from __future__ import annotations

import importlib.util

import pytest

from granflow.sweep import execute
from granflow.sweep.spec import SweepError


def _without_dask(monkeypatch):
    real = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec",
                        lambda name, *a: None if name in ("dask", "distributed") else real(name, *a))


def test_missing_dask_is_named_with_the_install_command(monkeypatch):
    execute.require_dask()  # installed here (the dev extra includes it): no error
    _without_dask(monkeypatch)
    with pytest.raises(SweepError, match=r"granflow\[sweep\]"):
        execute.require_dask()
    with pytest.raises(SweepError, match="not installed"):
        execute.run_sweep(None)  # refused before the plan is looked at
