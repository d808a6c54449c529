"""Sweep files: a base config, the parameters to vary (dotted keys, as for ``--set``) and what
to collect; expanded into runs with stable ids.

A sweep file (YAML)::

    base: ../thesis/case2_head_on_tension.yaml   # relative to the sweep file
    mode: grid                                   # every combination; zip: k-th values together
    parameters:
      damping.0.beta_n: [0.0, 0.1, 0.2, 0.3]     # a list,
      integration.dt: {linspace: [5.0e-7, 1.0e-6, 2]}       # or n points from a to b,
      # materials.ball.friction: {range: [0.0, 0.5, 0.1]}   # or start, stop (excluded), step
    seeds: [1, 2, 3]                  # optional replicas of every combination ...
    seed_key: generate.seed           # ... setting this key (the default)
    fixed: {integration.duration: 0.01}          # optional overrides applied to every run
    outputs: [collisions.0.e_n, run.steps]       # measured quantities for the summary table
    plot: {timeseries: energy, column: kinetic, x: t}      # optional overlay plot
    directory: case2_beta_runs        # default: <sweep file stem>_runs (relative to the cwd)
    workers: 2                        # LocalCluster size (default: cores // threads_per_worker)
    threads_per_worker: 1             # numba threads of each run
    retries: 2                        # how often a run may lose its worker
    fill:                             # optional: a stage every run starts from (below)
      base: ../hopper/small/fill.yaml # relative to the sweep file
      keys: [contact_model.f0]        # parameters the fill takes too (with the seed)
      fixed: {integration.duration: 0.3}
      link: start_from.checkpoint     # where each run gets its fill's checkpoint
      directory: null                 # default: the sweep's directory (shared by sweeps)

With ``fill:`` the sweep chains two stages: one fill per distinct (``keys`` values, seed), run
first, and every run of the sweep started from the checkpoint of its fill (set at ``link``).
The seed goes to the fill's config (at ``seed_key``), not to the runs', which have no
generator: replicas are different fills.

This module imports neither numba nor the plugins (dask workers import it to unpickle their
task before the numba cache directory is set); the config machinery is imported on use.
"""
from __future__ import annotations

import hashlib
import itertools
import json
import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator, model_validator

from granflow.numbers import FiniteFloat, Integer

_KEY = re.compile(r"^[A-Za-z_][A-Za-z0-9_\-]*(\.[A-Za-z0-9_\-]+)*$")
RUN_DIR = re.compile(r"^k(\d{4,})-([0-9a-f]{8})$")
FILL_DIR = re.compile(r"^f(\d{4,})-([0-9a-f]{8})$")


class SweepError(ValueError):
    """An unusable sweep; ``problems`` holds one line per error."""

    def __init__(self, problems: list[str], source: str = "sweep", counted: bool = True):
        self.problems = problems
        head = f"{source}: {len(problems)} problem(s)" if counted else source
        super().__init__(head + "\n  " + "\n  ".join(problems))


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)


class Range(_Strict):
    """``{range: [start, stop, step]}``: start, start + step, ... below stop (stop excluded, as
    Python's range); integers stay integers."""

    range: list[Integer | FiniteFloat] = Field(min_length=3, max_length=3)

    @field_validator("range")
    @classmethod
    def _step(cls, v):
        start, stop, step = v
        if step == 0 or not all(math.isfinite(x) for x in v):
            raise ValueError("[start, stop, step] needs finite numbers and step != 0")
        if (stop - start) * step <= 0:
            raise ValueError("no values (stop must lie beyond start in the direction of step)")
        return v

    def values(self) -> list:
        start, stop, step = self.range
        if all(isinstance(x, int) for x in self.range):
            return list(range(start, stop, step))
        n = math.ceil((stop - start) / step - 1e-9)
        return [_tidy(start + k * step) for k in range(n)]


class Linspace(_Strict):
    """``{linspace: [a, b, n]}``: n evenly spaced values from a to b, both included."""

    linspace: tuple[FiniteFloat, FiniteFloat, Integer]

    @field_validator("linspace")
    @classmethod
    def _n(cls, v):
        if v[2] < 1:
            raise ValueError("[a, b, n] needs n >= 1")
        return v

    def values(self) -> list:
        a, b, n = self.linspace
        if n == 1:
            return [_tidy(a)]
        return [_tidy(a + (b - a) * k / (n - 1)) for k in range(n)]


def _tidy(x: float) -> float:
    """Drop the last-bit noise of float steps (0.30000000000000004 -> 0.3): values that show
    up in run ids, file names and tables should read as typed."""
    return float(f"{x:.12g}")


class PlotSpec(_Strict):
    timeseries: str = Field(description="time series group: /timeseries/<name> of each run")
    column: str = Field(description="column plotted, e.g. cumulative or kinetic")
    x: str = Field("t", description="column on the x axis")


class FillSpec(_Strict):
    """The stage a sweep's runs start from: one run of ``base`` per distinct combination of
    the parameters named in ``keys`` and the seed, whose checkpoint every run of the sweep with
    those values gets at ``link``."""

    base: str = Field(description="the fill config, relative to the sweep file")
    keys: list[str] = Field(default_factory=list, description="parameters of the sweep that "
                            "the fill takes as well (the others only the runs)")
    fixed: dict[str, Any] = Field(default_factory=dict, description="overrides for every fill")
    link: str = Field("start_from.checkpoint", description="dotted key of the runs' configs "
                      "that is set to their fill's checkpoint file")
    directory: str | None = Field(None, description="where the fills go (default: the sweep's "
                                  "directory); sweeps that name the same fill directory and "
                                  "fill config share their fills")

    @field_validator("fixed")
    @classmethod
    def _keys(cls, v):
        bad = [k for k in v if not _KEY.match(k)]
        if bad:
            raise ValueError(f"not dotted config keys (like generate.seed): {', '.join(bad)}")
        return v

    @field_validator("link")
    @classmethod
    def _link(cls, v):
        if not _KEY.match(v):
            raise ValueError(f"'{v}' is not a dotted config key")
        return v


class SweepSpec(_Strict):
    base: str = Field(description="the base config, relative to the sweep file")
    parameters: dict[str, Any] = Field(default_factory=dict, description="dotted key -> a list "
                                       "of values, {range: [start, stop, step]} or "
                                       "{linspace: [a, b, n]}")
    mode: Literal["grid", "zip"] = "grid"
    seeds: list[Integer] | None = Field(None, description="replicas: every combination once per seed")
    seed_key: str = "generate.seed"
    fixed: dict[str, Any] = Field(default_factory=dict, description="overrides for every run")
    outputs: list[str] = Field(default_factory=list, description="measured names for the summary")
    plot: PlotSpec | None = None
    directory: str | None = None
    cache_dir: str | None = Field(None, description="numba/kernel cache shared by the workers "
                                  "(default: <directory>/.cache)")
    workers: Integer | None = Field(None, gt=0)
    threads_per_worker: Integer = Field(1, gt=0)
    retries: Integer = Field(2, ge=0)
    fill: FillSpec | None = Field(None, description="a stage every run starts from: one fill "
                                  "per seed (and per value of fill.keys), run first")

    @field_validator("fixed")
    @classmethod
    def _keys(cls, v):
        bad = [k for k in v if not _KEY.match(k)]
        if bad:
            raise ValueError(f"not dotted config keys (like damping.0.beta_n): {', '.join(bad)}")
        return v

    @field_validator("parameters")
    @classmethod
    def _values(cls, v):
        out, problems = {}, []
        for key, vals in v.items():
            if not _KEY.match(key):
                problems.append(f"'{key}' is not a dotted config key (like damping.0.beta_n)")
            if isinstance(vals, list):
                if not vals:
                    problems.append(f"{key}: no values given")
                out[key] = vals
                continue
            kind = next(iter(vals)) if isinstance(vals, dict) and len(vals) == 1 else None
            model = {"range": Range, "linspace": Linspace}.get(kind)
            if model is None:
                problems.append(f"{key}: expected a list of values, {{range: [start, stop, step]}} "
                                f"or {{linspace: [a, b, n]}}, got {vals!r}")
                continue
            try:
                out[key] = model.model_validate(vals)
            except ValidationError as exc:
                problems += [f"{key}: {kind}: {e['msg'].removeprefix('Value error, ')} "
                             f"(got {vals[kind]!r})" for e in exc.errors()]
        if problems:
            raise ValueError("\n".join(problems))
        return out

    @field_validator("seed_key")
    @classmethod
    def _seed_key(cls, v):
        if not _KEY.match(v):
            raise ValueError(f"'{v}' is not a dotted config key")
        return v

    @model_validator(mode="after")
    def _consistent(self):
        problems = []
        if self.seeds is not None:
            if not self.seeds:
                problems.append("seeds: give at least one seed (or leave seeds out)")
            if self.seed_key in self.parameters:
                problems.append(f"seed_key '{self.seed_key}' is also a parameter")
        if self.mode == "zip":
            lengths = {k: len(self.values(k)) for k in self.parameters}
            if len(set(lengths.values())) > 1:
                problems.append("mode zip needs parameters of equal length, got "
                                + ", ".join(f"{k}: {n}" for k, n in lengths.items()))
        both = sorted(set(self.fixed) & set(self.parameters))
        if both:
            problems.append(f"keys both fixed and varied: {', '.join(both)}")
        if self.fill is not None:
            unknown = [k for k in self.fill.keys if k not in self.parameters]
            if unknown:
                problems.append(f"fill.keys {', '.join(unknown)}: not among the parameters "
                                f"({', '.join(self.parameters) or 'none'})")
            if self.fill.link in self.parameters or self.fill.link in self.fixed:
                problems.append(f"fill.link '{self.fill.link}' is also varied or fixed: the "
                                "sweep sets it to each run's fill")
        if problems:
            raise ValueError("\n".join(problems))
        return self

    def values(self, key: str) -> list:
        v = self.parameters[key]
        return list(v) if isinstance(v, list) else v.values()

    def combinations(self) -> list[dict[str, Any]]:
        """The parameter sets in run order (grid: the last key varies fastest; seeds vary
        fastest of all)."""
        keys = list(self.parameters)
        lists = [self.values(k) for k in keys]
        if not keys:
            combos: list[tuple] = [()]
        elif self.mode == "grid":
            combos = list(itertools.product(*lists))
        else:
            combos = list(zip(*lists, strict=True))
        out = [dict(zip(keys, c, strict=True)) for c in combos]
        if self.seeds:
            out = [{**p, self.seed_key: s} for p in out for s in self.seeds]
        return out


@dataclass
class Run:
    """One combination: ``run_id`` (its directory name), its parameters and the ``--set``
    overrides (fixed ones first) that make its config from the base."""

    run_id: str
    index: int
    params: dict[str, Any]
    overrides: list[str] = field(default_factory=list)
    fill: str | None = None      # run id of the fill it starts from (sweeps with fill:)

    @property
    def digest(self) -> str:
        return self.run_id.rpartition("-")[2]


def params_digest(params: dict[str, Any]) -> str:
    """8 hex digits of sha256 over the parameters as sorted JSON: independent of the order of
    keys and of where the combination sits in the sweep."""
    text = json.dumps(_canonical(params), sort_keys=True, separators=(",", ":"), default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:8]


def _canonical(v: Any) -> Any:
    """Numbers by value (0 and 0.0 are one parameter value), containers recursively."""
    if isinstance(v, float) and v.is_integer():
        return int(v)
    if isinstance(v, dict):
        return {str(k): _canonical(x) for k, x in v.items()}
    if isinstance(v, list | tuple):
        return [_canonical(x) for x in v]
    return v


def override(key: str, value: Any) -> str:
    """``key=value`` with the value as JSON (which the YAML reader of --set parses back)."""
    return f"{key}={json.dumps(value)}"


@dataclass
class Sweep:
    spec: SweepSpec
    path: Path           # the sweep file
    base_path: Path
    runs: list[Run]
    fills: list[Run] = field(default_factory=list)   # the fill stage's runs (ids f0000-...)
    fill_path: Path | None = None                     # the fill stage's base config


def load_sweep(path: str | Path) -> Sweep:
    """Read and check a sweep file and expand it into runs (configs are not validated here,
    see granflow.sweep.execute.prepare)."""
    from granflow.config.loader import ConfigError, read_yaml

    path = Path(path)
    if not path.exists():
        raise SweepError([f"sweep file '{path}' does not exist"], str(path))
    try:
        raw = read_yaml(path)
    except ConfigError as exc:
        raise SweepError(exc.problems, str(path)) from None
    try:
        spec = SweepSpec.model_validate(raw)
    except ValidationError as exc:
        raise SweepError(_format(exc), str(path)) from None
    base = (path.parent / spec.base).resolve()
    if not base.exists():
        raise SweepError([f"base: config '{spec.base}' not found (looked at {base}; the path is "
                          "relative to the sweep file)"], str(path))
    runs = expand(spec)
    if spec.fill is None:
        return Sweep(spec, path, base, runs)
    fill_path = (path.parent / spec.fill.base).resolve()
    if not fill_path.exists():
        raise SweepError([f"fill.base: config '{spec.fill.base}' not found (looked at "
                          f"{fill_path}; the path is relative to the sweep file)"], str(path))
    return Sweep(spec, path, base, runs, expand_fills(spec, runs), fill_path)


def expand_fills(spec: SweepSpec, runs: list[Run]) -> list[Run]:
    """The fill stage: one run per distinct (fill.keys values, seed) in order of first use,
    ids ``f<k>-<digest of those values>``; sets each run's ``fill``."""
    assert spec.fill is not None
    keys = list(spec.fill.keys) + ([spec.seed_key] if spec.seeds else [])
    fixed = [override(k, v) for k, v in spec.fill.fixed.items()]
    fills: dict[str, Run] = {}
    for run in runs:
        params = {k: run.params[k] for k in keys}
        digest = params_digest(params)
        if digest not in fills:
            fills[digest] = Run(f"f{len(fills):04d}-{digest}", len(fills), params,
                                fixed + [override(p, v) for p, v in params.items()])
        run.fill = fills[digest].run_id
    return list(fills.values())


def expand(spec: SweepSpec) -> list[Run]:
    fixed = [override(k, v) for k, v in spec.fixed.items()]
    # with a fill stage the seed is the fill's: the runs get their fill's checkpoint instead
    skip = {spec.seed_key} if spec.fill is not None and spec.seeds else set()
    runs, seen, problems = [], {}, []
    for k, params in enumerate(spec.combinations()):
        digest = params_digest(params)
        run = Run(f"k{k:04d}-{digest}", k, params,
                  fixed + [override(p, v) for p, v in params.items() if p not in skip])
        if digest in seen:
            problems.append(f"{run.run_id}: same parameters as {seen[digest]} ({params})")
        seen.setdefault(digest, run.run_id)
        runs.append(run)
    if problems:
        raise SweepError(problems + ["(repeat a combination with seeds: instead)"])
    return runs


def adopt_existing(runs: list[Run], directory: Path, pattern: re.Pattern = RUN_DIR) -> None:
    """Runs whose parameters already have a directory under another index (values reordered or
    added since) keep that directory's name as their id, so their results are found again
    (``pattern``: FILL_DIR for the fill stage)."""
    if not directory.is_dir():
        return
    by_digest = {}
    for d in directory.iterdir():
        m = pattern.match(d.name)
        if m and d.is_dir():
            by_digest.setdefault(m.group(2), d.name)
    for run in runs:
        name = by_digest.get(run.digest)
        if name is not None and not (directory / run.run_id).exists():
            run.run_id = name


def _format(exc: ValidationError) -> list[str]:
    lines = []
    for e in exc.errors():
        loc = [str(p) for p in e["loc"]]
        path = ".".join(loc) or "(top level)"
        msg = e["msg"].removeprefix("Value error, ")
        if e["type"] == "extra_forbidden":
            allowed = ", ".join(SweepSpec.model_fields) if len(loc) == 1 else None
            lines.append(f"{path}: unknown key" + (f"; allowed keys: {allowed}" if allowed else ""))
            continue
        got = "" if e["type"] in ("missing", "value_error") else f" (got {e.get('input')!r})"
        lines += [f"{path}: {line}{got}" for line in msg.split("\n")]
    return lines
