"""What the suite tests: a plugin class with its examples and a registry to run it in, and
how names given on the command line (plugin, entry point, distribution) resolve to plugins."""
from __future__ import annotations

import importlib.metadata
import math
import typing
from dataclasses import dataclass, field

from pydantic import BaseModel, ValidationError
from pydantic_core import PydanticUndefined

from granflow.numbers import plain_type
from granflow.testing.core import KINDS, Skipped

# typical values by unit, for parameters without a default (clamped to the field's bounds)
TYPICAL = {"N/m": 1e6, "Pa": 1e8, "N": 0.1, "m": 1e-4, "J/m^2": 0.05, "N s/m": 1.0, "s": 1e-3,
           "kg": 1e-3, "m/s": 0.1, "m/s^2": 1.0, "Hz": 10.0, "rad": 0.0, "1": 0.3, "": 0.3}


def _bounds(f) -> tuple[float, float, bool, bool]:
    lo, hi, lo_open, hi_open = -math.inf, math.inf, False, False
    for m in f.metadata:
        for attr, is_lo, is_open in (("gt", True, True), ("ge", True, False),
                                     ("lt", False, True), ("le", False, False)):
            v = getattr(m, attr, None)
            if v is not None:
                if is_lo:
                    lo, lo_open = float(v), is_open
                else:
                    hi, hi_open = float(v), is_open
    return lo, hi, lo_open, hi_open


def _typical(name: str, f) -> object:
    ann = plain_type(f.annotation)
    args = [a for a in typing.get_args(ann) if a is not type(None)]
    if typing.get_origin(ann) in (typing.Union, getattr(__import__("types"), "UnionType", None)):
        ann = args[0] if args else ann
    if typing.get_origin(ann) is typing.Literal:
        return typing.get_args(ann)[0]
    if ann is bool:
        return False
    if ann in (float, int):
        extra = f.json_schema_extra if isinstance(f.json_schema_extra, dict) else {}
        v = TYPICAL.get(str(extra.get("unit", "")), 1.0)
        lo, hi, lo_open, hi_open = _bounds(f)
        if v < lo or (lo_open and v <= lo):
            v = lo * 2 if lo > 0 else lo + 1.0
        if v > hi or (hi_open and v >= hi):
            v = 0.5 * (max(lo, 0.0) + hi) if math.isfinite(lo) or hi > 0 else hi - 1.0
        return int(math.ceil(v)) if ann is int else float(v)
    raise Skipped(f"cannot derive a value for the required parameter '{name}' "
                  f"({ann}); declare `examples` on the plugin class")


def derive(model: type[BaseModel], given: dict | None = None) -> dict:
    """A parameter dict for a model: ``given`` plus typical values for required fields."""
    out = dict(given or {})
    for name, f in model.model_fields.items():
        if name in out or name == "kind":
            continue
        if f.default is PydanticUndefined and f.default_factory is None:
            out[name] = _typical(name, f)
    return out


@dataclass
class ContactExample:
    params: BaseModel
    materials: list[BaseModel]  # two materials (a, b) and the wall's (w)
    radius: float = 0.01
    density: float = 2500.0
    speed: float = 0.5
    friction: float = 0.4
    raw: dict = field(default_factory=dict)


@dataclass(eq=False)
class Target:
    """One plugin class under test."""

    kind: str
    cls: type
    origin: str = "(not installed: given as a class)"
    registry: object = None  # a Registry holding the plugin and the built-ins
    failed: set = field(default_factory=set)
    extra_examples: tuple = ()
    xfail_extra: dict = field(default_factory=dict)

    @classmethod
    def from_class(cls, plugin: type, kind: str | None = None, registry=None, origin=None,
                   examples=(), xfail=None) -> Target:
        kind = kind or getattr(plugin, "kind", None)
        if kind not in KINDS:
            raise ValueError(f"{plugin!r} is not a granflow plugin class (kind {kind!r})")
        t = cls(kind, plugin, origin or "(not installed: given as a class)",
                extra_examples=tuple(examples), xfail_extra=dict(xfail or {}))
        t.registry = registry or _registry_with(kind, plugin)
        return t

    @property
    def name(self) -> str:
        return str(getattr(self.cls, "name", self.cls.__name__))

    @property
    def label(self) -> str:
        if self.kind == "submodel":
            return f"submodel.{self.cls.key()}"
        return f"{self.kind}.{self.name}"

    @property
    def xfail(self) -> dict[str, str]:
        return {**dict(getattr(self.cls, "conformance_xfail", {}) or {}), **self.xfail_extra}

    def blocked(self, chk) -> str | None:
        """Why a check cannot run because an earlier one failed (None: it can run)."""
        if chk.id != "C1_contract" and "C1_contract" in self.failed and \
                self.kind == "contact_model":
            from granflow.config.presets import is_builtin_whole_law

            if not is_builtin_whole_law(self.cls):
                return ("a third-party whole-law contact model is refused (see C1_contract: "
                        "port it to sub-model slots)")
        if chk.id.startswith(("C1", "C2", "C3", "C4")):
            return None
        if "C1_contract" in self.failed:
            return "the plugin breaks the basic contract (see C1_contract)"
        if "C4_compiles" in self.failed:
            return "its njit functions do not compile (see C4_compiles)"
        return None

    # -- examples --------------------------------------------------------------------------
    def raw_examples(self) -> list[dict]:
        ex = list(self.extra_examples) or list(getattr(self.cls, "examples", ()) or ())
        return ex or [{}]

    def param_examples(self) -> list[BaseModel]:
        """Validated Params for damping, wall drivers and diagnostics."""
        out = []
        for ex in self.raw_examples():
            given = dict(ex.get("params", {}))
            if self.kind == "wall_driver":
                given.setdefault("walls", ["moving"])
            given["kind"] = self.name
            out.append(_validated(self.cls.Params, derive(self.cls.Params, given), "Params"))
        return out

    def contact_examples(self) -> list[ContactExample]:
        out = []
        for ex in self.raw_examples():
            params = _validated(self.cls.Params, {**derive(self.cls.Params, ex.get("params")),
                                                  "kind": self.name}, "Params")
            mats = [dict(m) for m in ex.get("materials", [])] or [{}]
            mp = self.cls.MaterialParams
            if len(mats) == 1:
                mats.append(_scaled(derive(mp, mats[0]), mp))
            if len(mats) == 2:
                mats.append(mats[0])
            mats = [_validated(mp, derive(mp, m), "MaterialParams") for m in mats[:3]]
            keys = {k: float(ex[k]) for k in ("radius", "density", "speed", "friction") if k in ex}
            out.append(ContactExample(params, mats, raw=ex, **keys))
        return out


def _validated(model, data: dict, what: str):
    try:
        return model.model_validate(data)
    except ValidationError as exc:
        from granflow.testing.core import LawBroken

        raise LawBroken("examples validate against the schema",
                        f"the example {what} do not validate: {exc.errors()[0]['msg']} "
                        f"at '{'.'.join(map(str, exc.errors()[0]['loc']))}'", data) from None


def _scaled(mat: dict, model) -> dict:
    """A second, different material: positive floats scaled by 1.5 where still valid."""
    out = dict(mat)
    for k, v in mat.items():
        if isinstance(v, float) and v > 0:
            trial = {**out, k: v * 1.5}
            try:
                model.model_validate(trial)
                out = trial
            except ValidationError:
                pass
    return out


def _registry_with(kind: str, plugin: type):
    """The discovered registry, plus ``plugin`` (replacing a same-named one) if absent."""
    from granflow.plugin_api.registry import Registry, get_registry

    base = get_registry()
    key = plugin.key() if kind == "submodel" else getattr(plugin, "name", None)
    if base.plugins[kind].get(key) is plugin:
        return base
    reg = Registry()
    for k, table in base.plugins.items():
        reg.plugins[k] = dict(table)
    reg.origin = dict(base.origin)
    reg.plugins[kind][key] = plugin
    reg.origin[plugin] = "(given as a class)"
    return reg


# -- resolving names ------------------------------------------------------------------------
@dataclass
class Resolution:
    targets: list[Target]
    problems: list[str]  # contract violations / import failures of the matching plugins


def _entry_points():
    from granflow.plugin_api.hookspecs import ENTRY_POINT_GROUP

    return sorted(importlib.metadata.entry_points(group=ENTRY_POINT_GROUP), key=lambda e: e.name)


def _norm(s: str) -> str:
    return s.lower().replace("-", "_")


def resolve(names: list[str] | None) -> Resolution:
    """Plugins matching names: ``hooke``, ``contact_model.hooke``, an entry-point name
    (``builtin``) or a distribution name (``granflow``); None or ``[]``: every plugin."""
    from granflow.plugin_api.registry import get_registry

    reg = get_registry()
    targets: list[Target] = []
    problems: list[str] = []
    seen = set()

    def add(kind, cls):
        if (kind, cls) not in seen:
            seen.add((kind, cls))
            targets.append(Target(kind, cls, reg.origin.get(cls, "?"), registry=reg))

    if not names:
        for kind, table in reg.plugins.items():
            for _, cls in sorted(table.items()):
                add(kind, cls)
        problems += [f"{p.source}: {p.reason}" for p in reg.problems]
        return Resolution(targets, problems)
    eps = _entry_points()
    for name in names:
        found = False
        kind_part, _, plain = name.rpartition(".") if "." in name else ("", "", name)
        for kind, table in reg.plugins.items():
            if kind == "submodel":  # keys are slot.name: "normal.hertz", "submodel.normal.hertz"
                key = name.removeprefix("submodel.")
                if key in table:
                    add(kind, table[key])
                    found = True
                continue
            if kind_part and kind_part != kind:
                continue
            if plain in table:
                add(kind, table[plain])
                found = True
        for ep in eps:
            dist = getattr(ep, "dist", None)
            if _norm(ep.name) == _norm(name) or (dist and _norm(dist.name) == _norm(name)):
                found = True
                for kind, table in reg.plugins.items():
                    for _, cls in sorted(table.items()):
                        if f"entry point '{ep.name}'" in reg.origin.get(cls, ""):
                            add(kind, cls)
                problems += [f"{p.source}: {p.reason}" for p in reg.problems
                             if f"entry point '{ep.name}'" in p.source]
        broken = [f"{p.source}: {p.reason}" for p in reg.problems if f"'{plain}'" in p.reason]
        if broken:
            found = True
            problems += [b for b in broken if b not in problems]
        if not found:
            known = sorted({n for t in reg.plugins.values() for n in t}
                           | {e.name for e in eps})
            problems.append(f"'{name}': no installed plugin, entry point or distribution of "
                            f"that name (installed: {', '.join(known)})")
    return Resolution(targets, problems)
