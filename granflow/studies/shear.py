"""Jenike shear-test analysis (thesis chapter 3): yield loci, Mohr circles, flow function, wall
friction and Roberts' criterion.

Units: stresses in kPa, angles in radians, v_peak in mm/s, gamma_w in m/s.

Typical use::

    from granflow.studies import shear
    results = shear.analyse(shear.load_example("thesis"))   # or shear.load_dataset(path)
    print(results.to_dict()["yield_loci"][0]["sigma_c"])

The pieces live in small modules: :mod:`~granflow.studies.shear_data` (cell data, Eqs.
3.15-3.17, CSV/YAML loading and validation), :mod:`~granflow.studies.shear_locus` (yield-locus
fits, Mohr circles, flowability classes), :mod:`~granflow.studies.shear_wall` (wall shear,
Roberts' criterion) and :mod:`~granflow.studies.shear_report` (figures, tables, summary).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from granflow.studies.shear_data import (
    THESIS_CELL,
    CellData,
    ShearDataError,
    ShearDataset,
    WallLoadData,
    YieldLocusData,
    bulk_density,
    example_path,
    load_dataset,
    load_example,
    normal_stress_kpa,
    shear_stress_kpa,
    v_peak_mm_s,
    yield_locus_from_columns,
)
from granflow.studies.shear_locus import (
    FLOW_CLASSES,
    METHODS,
    QUANTITIES,
    LinearLocus,
    LocusResult,
    WarrenSpringLocus,
    analyse_locus,
    consolidation_circle,
    derived_quantities,
    fit_yield_locus,
    flow_class,
    unconfined_yield_strength,
)
from granflow.studies.shear_stats import fit_line
from granflow.studies.shear_wall import (
    RobertsFit,
    WallResult,
    WallYieldLocus,
    analyse_wall_load,
    fit_roberts,
    roberts_ratio,
    stick_slip_mean,
    wall_yield_loci,
)

__all__ = [
    "FLOW_CLASSES", "METHODS", "QUANTITIES", "THESIS_CELL", "CellData", "FlowFunctionGroup",
    "LinearLocus", "LocusResult", "RobertsFit", "ShearDataError", "ShearDataset", "ShearResults",
    "Trend", "WallLoadData", "WallResult", "WallYieldLocus", "WarrenSpringLocus",
    "YieldLocusData", "analyse", "analyse_locus", "analyse_wall_load", "bulk_density",
    "consolidation_circle", "derived_quantities", "example_path", "find_duplicate_loci",
    "fit_roberts", "fit_yield_locus", "flow_class", "load_dataset", "load_example",
    "normal_stress_kpa", "roberts_ratio", "shear_stress_kpa", "stick_slip_mean",
    "unconfined_yield_strength", "v_peak_mm_s", "wall_yield_loci", "yield_locus_from_columns",
]

TREND_QUANTITIES = ("sigma_c", "sigma_1", "tau_c", "phi_i", "phi_e")


@dataclass
class FlowFunctionGroup:
    """Points (sigma_1, sigma_c) of the flow function at one v_peak; the fitted line
    sigma_c = intercept + slope * sigma_1 when there are two or more points."""

    v_peak_mm_s: float | None
    results: list[LocusResult]
    slope: float
    intercept: float

    @property
    def sigma_1(self) -> np.ndarray:
        return np.array([r.values["sigma_1"] for r in self.results])

    @property
    def sigma_c(self) -> np.ndarray:
        return np.array([r.values["sigma_c"] for r in self.results])

    @property
    def classes(self) -> list[str]:
        return sorted({r.flow_class for r in self.results})


@dataclass
class Trend:
    """A derived quantity of one yield-locus number against v_peak (least-squares slope)."""

    yield_locus: int | None
    quantity: str
    v_peak_mm_s: np.ndarray
    values: np.ndarray
    slope_per_mm_s: float
    change_percent: float  # from the lowest to the highest v_peak


@dataclass
class ShearResults:
    """Everything derived from one :class:`ShearDataset`."""

    dataset: ShearDataset
    method: str
    loci: list[LocusResult]
    flow_function: list[FlowFunctionGroup]
    trends: list[Trend]
    wall: list[WallResult]
    wall_loci: list[WallYieldLocus]
    warnings: list[str] = field(default_factory=list)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict (non-finite numbers become None)."""
        return _clean(_results_dict(self))


def find_duplicate_loci(loci: list[YieldLocusData]) -> list[tuple[YieldLocusData, YieldLocusData]]:
    """Pairs (earlier, later) whose pre-shear and shear stresses are identical, digit for digit."""
    pairs = []
    for j, b in enumerate(loci):
        for a in loci[:j]:
            same = all(
                x.shape == y.shape and np.array_equal(x, y)
                for x, y in ((a.sigma, b.sigma), (a.tau, b.tau), (a.sigma_pre, b.sigma_pre),
                             (a.tau_pre, b.tau_pre))
            )
            if same:
                pairs.append((a, b))
                break
    return pairs


def analyse(dataset: ShearDataset, method: str = "linear") -> ShearResults:
    """Analyse all yield loci and wall loads of ``dataset`` (see module docstrings for methods)."""
    if method not in METHODS:
        choices = ", ".join(METHODS)
        raise ValueError(f"unknown yield-locus method {method!r} (choose from {choices})")
    warnings: list[str] = []
    for a, b in find_duplicate_loci(dataset.yield_loci):
        warnings.append(
            f"data defect: {b.source} has the same pre-shear and shear stresses as {a.source}, "
            f"digit for digit (other columns differ): probably a transcription error in the "
            f"source; {b.source}'s results duplicate {a.source}'s"
        )
    loci = [analyse_locus(d, method, dataset.frequency_hz) for d in dataset.yield_loci]
    for r in loci:
        warnings.extend(r.warnings)
        if r.data.v_peak_mm_s is not None and r.v_peak_measured_mm_s is not None:
            nominal, meas = r.data.v_peak_mm_s, r.v_peak_measured_mm_s
            if abs(meas - nominal) > max(0.2 * nominal, 1.0):
                warnings.append(
                    f"{r.data.source}: nominal v_peak {nominal:g} mm/s but the accelerations "
                    f"give {meas:.3g} mm/s"
                )
    wall = [analyse_wall_load(w) for w in dataset.wall]
    for w in wall:
        warnings.extend(w.warnings)
    return ShearResults(
        dataset=dataset,
        method=method,
        loci=loci,
        flow_function=_flow_function(loci),
        trends=_trends(loci),
        wall=wall,
        wall_loci=wall_yield_loci(wall),
        warnings=warnings,
    )


def analyse_path(path: str | Path, method: str = "linear") -> ShearResults:
    """Load ``path`` (see :func:`load_dataset`) and analyse it."""
    return analyse(load_dataset(path), method)


def _v_key(r: LocusResult) -> float | None:
    return None if r.v_peak_mm_s is None else round(float(r.v_peak_mm_s), 6)


def _flow_function(loci: list[LocusResult]) -> list[FlowFunctionGroup]:
    groups: dict[float | None, list[LocusResult]] = {}
    for r in loci:
        groups.setdefault(_v_key(r), []).append(r)
    out = []
    for v in sorted(groups, key=lambda x: (x is None, x or 0.0)):
        members = sorted(groups[v], key=lambda r: r.values["sigma_1"])
        s1 = np.array([r.values["sigma_1"] for r in members])
        sc = np.array([r.values["sigma_c"] for r in members])
        if np.unique(s1).size >= 2:
            line = fit_line(s1, sc)
            slope, intercept = line.slope, line.intercept
        else:
            slope = intercept = math.nan
        out.append(FlowFunctionGroup(v, members, slope, intercept))
    return out


def _trends(loci: list[LocusResult]) -> list[Trend]:
    by_locus: dict[int | None, list[LocusResult]] = {}
    for r in loci:
        if r.v_peak_mm_s is not None:
            by_locus.setdefault(r.data.yield_locus, []).append(r)
    out = []
    for yl in sorted(by_locus, key=lambda x: (x is None, x or 0)):
        members = sorted(by_locus[yl], key=lambda r: r.v_peak_mm_s)
        v = np.array([r.v_peak_mm_s for r in members], dtype=float)
        for q in TREND_QUANTITIES:
            vals = np.array([r.values[q] for r in members])
            slope = fit_line(v, vals).slope if np.unique(v).size >= 2 else math.nan
            change = 100 * (vals[-1] - vals[0]) / vals[0] if vals[0] != 0 else math.nan
            out.append(Trend(yl, q, v, vals, slope, change if len(vals) > 1 else math.nan))
    return out


# --------------------------------------------------------------------------- JSON


def _clean(obj: Any) -> Any:
    if isinstance(obj, dict):
        return {k: _clean(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_clean(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return [_clean(v) for v in obj.tolist()]
    if isinstance(obj, (np.floating, float)):
        f = float(obj)
        return f if math.isfinite(f) else None
    if isinstance(obj, np.integer):
        return int(obj)
    if isinstance(obj, np.bool_):
        return bool(obj)
    return obj


def _locus_dict(r: LocusResult, duplicate_of: str | None) -> dict[str, Any]:
    d = r.data
    entry: dict[str, Any] = {
        "source": d.source,
        "file": d.file,
        "yield_locus": d.yield_locus,
        "v_peak_mm_s": r.v_peak_mm_s,
        "v_peak_measured_mm_s": r.v_peak_measured_mm_s,
    }
    entry.update({q: r.values[q] for q in QUANTITIES})
    entry.update(
        {
            "flow_class": r.flow_class,
            "sigma_pre": r.sigma_pre,
            "tau_pre": r.tau_pre,
            "n_shear_points": int(d.sigma.size),
            "n_preshear_points": int(d.sigma_pre.size),
            "sigma_tangent_consolidation": r.values["sigma_tangent_1"],
            "uncertainty": dict(r.uncertainty),
            "locus": {"method": r.locus.method, **r.locus.describe()},
            "duplicate_of": duplicate_of,
        }
    )
    return entry


def _wall_dict(w: WallResult) -> dict[str, Any]:
    f = w.fit
    return {
        "source": w.data.source,
        "file": w.data.file,
        "m_m_kg": w.data.m_m_kg,
        "sigma_w": w.sigma_w,
        "tau_w0": w.tau_w0,
        "tau_w0_se": w.tau_w0_se,
        "phi_w0": w.phi_w0,
        "beta_w": f.beta_w if f else None,
        "beta_w_ci95": list(f.beta_w_ci) if f else None,
        "gamma_w": f.gamma_w if f else None,
        "gamma_w_ci95": list(f.gamma_w_ci) if f else None,
        "tau_w_inf": w.tau_w0 - f.beta_w if f else None,
        "r_squared": f.r_squared if f else None,
        "rmse_ratio": f.rmse if f else None,
        "gamma_w_at_bound": f.at_bound if f else None,
        "identifiable": f.identifiable if f else False,
        "n_points": int(w.tau_w.size),
        "swapped_min_max_rows": w.swapped_rows,
        "sigma_pre": w.data.sigma_pre,
        "tau_pre": list(w.data.tau_pre),
        "points": [
            {"row": int(row), "v_peak_mm_s": float(v), "tau_w": float(t), "ratio": float(q)}
            for row, v, t, q in zip(w.data.rows, w.data.v_peak_mm_s, w.tau_w, w.ratio,
                                    strict=True)
        ],
    }


def _results_dict(res: ShearResults) -> dict[str, Any]:
    dup = {b.source: a.source for a, b in find_duplicate_loci(res.dataset.yield_loci)}
    return {
        "dataset": res.dataset.name,
        "description": res.dataset.description,
        "method": res.method,
        "units": {"stress": "kPa", "angle": "rad", "v_peak": "mm/s", "gamma_w": "m/s",
                  "uncertainty": "1 standard deviation", "ci95": "95 % confidence interval"},
        "frequency_hz": res.dataset.frequency_hz,
        "warnings": list(res.warnings),
        "notes": list(res.dataset.notes),
        "yield_loci": [_locus_dict(r, dup.get(r.data.source)) for r in res.loci],
        "flowability_classes": [
            {"ff_c_min": lo if math.isfinite(lo) else None,
             "ff_c_max": hi if math.isfinite(hi) else None, "class": name}
            for lo, hi, name in FLOW_CLASSES
        ],
        "flow_function": [
            {
                "v_peak_mm_s": g.v_peak_mm_s,
                "slope": g.slope,
                "intercept": g.intercept,
                "classes": g.classes,
                "points": [
                    {"source": r.data.source, "yield_locus": r.data.yield_locus,
                     "sigma_1": r.values["sigma_1"], "sigma_c": r.values["sigma_c"],
                     "ff_c": r.values["ff_c"], "flow_class": r.flow_class}
                    for r in g.results
                ],
            }
            for g in res.flow_function
        ],
        "flow_classes_found": sorted({r.flow_class for r in res.loci}),
        "trends": [
            {"yield_locus": t.yield_locus, "quantity": t.quantity,
             "v_peak_mm_s": t.v_peak_mm_s, "values": t.values,
             "slope_per_mm_s": t.slope_per_mm_s, "change_percent": t.change_percent}
            for t in res.trends
        ],
        "wall": [_wall_dict(w) for w in res.wall],
        "wall_yield_loci": [
            {"v_min_mm_s": wl.v_lo, "v_max_mm_s": wl.v_hi, "label": wl.label,
             "sigma_w": wl.sigma_w, "tau_w": wl.tau_w, "n_readings": wl.n_readings,
             "phi_w": wl.phi_w, "tau_a": wl.tau_a, "phi_w_slope": wl.phi_slope}
            for wl in res.wall_loci
        ],
    }
