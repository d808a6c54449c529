"""Contract checks shared by every plugin kind: metadata (C1), parameter schema (C2) and, per
kind, compilation of the njit functions with the engine's argument types (C4)."""
from __future__ import annotations

import inspect
import json

import numpy as np
from pydantic import BaseModel, ValidationError
from pydantic_core import PydanticUndefined

from granflow.numbers import loose_number_fields, plain_type
from granflow.testing.core import KINDS, LawBroken, Skipped, check

# The argument types of each njit function (scalars float64, coefficient vectors and history
# rows C-contiguous float64 1-D arrays): a built-in whole law's functions are called so by the
# suite's own checks (the slot engine runs its sub-model form); a slot kernel's: _compiles_submodel.
SIGNATURES = {
    ("contact_model", "normal_force"): ("delta", "ddelta", "r_eff", "m_eff", "c[:]", "h[:]"),
    ("contact_model", "tangential_force"): ("vt", "dt", "ks", "mu", "fn_friction", "fn_damp",
                                            "ft_damp", "c[:]", "h[:]"),
    ("damping", "dashpot"): ("fn", "ddelta", "vt", "kn", "ks", "m_eff", "c[:]"),
    ("damping", "damp"): ("f", "v", "c[:]"),
    ("wall_driver", "velocity"): ("t", "c[:]"),
}
# how many floats each njit function returns (a wall driver's velocity: 2 (x-y plane) or 3)
RETURNS = {"normal_force": (5,), "tangential_force": (4,), "dashpot": (2,), "damp": (1,),
           "velocity": (2, 3)}


def _contract(target):
    from granflow.plugin_api.registry import contract_violations

    cls = target.cls
    if target.kind == "contact_model":
        _refuse_third_party_whole_law(target)
    reasons = contract_violations(target.kind, cls)
    if reasons:
        raise LawBroken("plugin contract", "; ".join(reasons), {"class": cls.__qualname__,
                                                               "module": cls.__module__})
    notes = []
    if not (inspect.getdoc(cls) or inspect.getdoc(inspect.getmodule(cls))):
        raise LawBroken("plugin contract", "no docstring on the class or its module (the "
                        "documentation of the law, its units and its source)",
                        {"class": cls.__qualname__})
    for ex in getattr(cls, "examples", ()) or ():
        if not isinstance(ex, dict):
            raise LawBroken("plugin contract", f"'examples' must be a tuple of dicts, got {ex!r}")
    xf = getattr(cls, "conformance_xfail", {}) or {}
    if not isinstance(xf, dict):
        raise LawBroken("plugin contract", "'conformance_xfail' must map check ids to reasons")
    if target.kind == "contact_model":
        _history_layout(cls)
    if not getattr(cls, "examples", ()):
        notes.append("no `examples` declared: the suite derived parameters from the schema")
    return notes


def _refuse_third_party_whole_law(target) -> None:
    """A whole-law contact model that is not one of granflow's own cannot run anywhere (the
    whole-law engine is retired; only the built-in ones translate into slots): refused by
    name, with how to port it. The other checks are then skipped (``Target.blocked``)."""
    from granflow.config.presets import is_builtin_whole_law, port_advice

    cls = target.cls
    if not is_builtin_whole_law(cls):
        raise LawBroken("whole-law contact models are retired",
                        f"'{target.name}' ({cls.__module__}.{cls.__qualname__}, {target.origin}) "
                        "is a whole-law contact model (a ContactModel plugin), which no granflow "
                        f"engine runs any more. {port_advice()}", {"class": cls.__qualname__})


def _compiles_submodel(target):
    """The kernel compiles and runs with the ABI's types: kernel(g, c, h, out), all float64
    C-contiguous 1-D arrays (granflow.abi), returning nothing."""
    from granflow import abi
    from granflow.testing.checks_submodel import _materials, _params

    cls = target.cls
    params = cls.Params.model_validate(_params(target))
    mp = cls.MaterialParams
    mats = [None, None] if mp is None else [
        mp.model_validate({k: v for k, v in m.items() if k in mp.model_fields})
        for m in _materials(target, target.registry)]
    c = np.ascontiguousarray(np.asarray(cls.pack(params, mats[0], mats[1], False), float))
    h = np.array([col.initial for col in cls.history], dtype=np.float64)
    g = np.zeros(abi.N_G)
    g[abi.G_DELTA], g[abi.G_R_EFF], g[abi.G_M_EFF], g[abi.G_DT] = 1e-5, 5e-3, 1e-3, 1e-6
    g[abi.G_A], g[abi.G_MU], g[abi.G_DIM] = 2e-4, 0.4, 3.0
    out = np.zeros(abi.N_O)
    try:
        ret = cls.kernel(g, c, h, out)
    except Exception as exc:  # noqa: BLE001 - numba typing errors and anything else
        text = str(exc).strip().splitlines()
        short = "\n      ".join(line for line in text[:12] if line.strip())
        raise LawBroken("njit functions compile in nopython mode with the engine's types",
                        f"'kernel' does not compile or run: {type(exc).__name__}:\n      {short}",
                        {"signature": "kernel(g: float64[::1], c: float64[::1], h: float64[::1], "
                         "out: float64[::1]) -> None"}) from None
    if ret is not None:
        raise LawBroken("njit functions return what the engine expects",
                        f"'kernel' must write into out and return nothing, returned {ret!r}")
    if not np.all(np.isfinite(out)):
        raise LawBroken("finite outputs", f"out = {out.tolist()} at a typical contact")
    return []


def _history_layout(cls):
    names = [h.name for h in cls.history]
    if len(set(names)) != len(names):
        raise LawBroken("history layout consistent", f"duplicate history field names {names}")
    for h in cls.history:
        if not (isinstance(h.initial, (int, float)) and np.isfinite(h.initial)):
            raise LawBroken("history layout consistent",
                            f"history field '{h.name}' has a non-finite initial value",
                            {"initial": h.initial})
        if h.kind not in ("scalar", "tangential"):
            raise LawBroken("history layout consistent",
                            f"history field '{h.name}' has kind {h.kind!r} "
                            "(allowed: 'scalar', 'tangential')")
        if h.kind == "tangential" and h.initial != 0.0:
            raise LawBroken("history layout consistent",
                            f"tangential history field '{h.name}' must start at 0 (a vector "
                            "component has no preferred sign)", {"initial": h.initial})


def _schema(target):
    cls = target.cls
    notes = []
    models = [("Params", cls.Params)]
    if target.kind == "contact_model":
        models.append(("MaterialParams", cls.MaterialParams))
    for what, model in models:
        try:
            json.dumps(model.model_json_schema())
        except Exception as exc:  # noqa: BLE001
            raise LawBroken("parameter schema valid",
                            f"{what} has no JSON schema ({type(exc).__name__}: {exc}); every "
                            "field needs a type that YAML/JSON can express") from None
        for loose in loose_number_fields(model):
            notes.append(f"{what}: {loose} is a plain number type, which takes true/false and "
                         "text such as '1e-3' as numbers; type it FiniteFloat or Integer "
                         "(granflow.plugin_api)")
        for name, f in model.model_fields.items():
            if name == "kind":
                continue
            if not f.description:
                raise LawBroken("parameter schema valid",
                                f"{what}.{name} has no description (shown by `granflow plugins` "
                                "and the config reference)")
            extra = f.json_schema_extra if isinstance(f.json_schema_extra, dict) else {}
            if plain_type(f.annotation) in (float, float | None) and "unit" not in extra:
                notes.append(f"{what}.{name}: no unit (json_schema_extra={{'unit': ...}})")
            if f.default is not PydanticUndefined and f.default is not None:
                _default_valid(model, what, name, f.default, target)
    examples = (target.contact_examples() if target.kind == "contact_model"
                else target.param_examples())
    for ex in examples:
        objs = [("Params", ex.params if target.kind == "contact_model" else ex)]
        if target.kind == "contact_model":
            objs += [("MaterialParams", m) for m in ex.materials]
        for what, obj in objs:
            _round_trip(obj, what)
            _rejects_unknown(obj, what)
    _config_round_trip(target, examples[0])
    return notes


def _default_valid(model, what, name, default, target):
    """A default must satisfy the field's own constraints (pydantic does not check it)."""
    from pydantic import TypeAdapter

    f = model.model_fields[name]
    try:
        TypeAdapter(f.annotation if not f.metadata else
                    _annotated(f)).validate_python(default)
    except ValidationError as exc:
        raise LawBroken("parameter schema valid",
                        f"the default of {what}.{name} violates its own constraint: "
                        f"{exc.errors()[0]['msg']}", {name: default}) from None


def _annotated(f):
    from typing import Annotated

    return Annotated[(f.annotation, *f.metadata)]


def _round_trip(obj: BaseModel, what: str):
    import yaml

    from granflow.config.loader import parse_yaml

    data = obj.model_dump(mode="json")
    text = yaml.safe_dump(data, sort_keys=False)
    try:
        back = type(obj).model_validate(parse_yaml(text))
    except ValidationError as exc:
        raise LawBroken("parameter schema round-trips YAML",
                        f"{what} dumped to YAML does not validate again: {exc.errors()[0]['msg']}",
                        {"yaml": text.strip()}) from None
    if back != obj:
        raise LawBroken("parameter schema round-trips YAML",
                        f"{what} changes on a YAML round trip: {obj!r} became {back!r}",
                        {"yaml": text.strip()})


def _rejects_unknown(obj: BaseModel, what: str):
    data = {**obj.model_dump(mode="json"), "no_such_key_xyz": 1}
    try:
        type(obj).model_validate(data)
    except ValidationError:
        return
    raise LawBroken("parameter schema valid", f"{what} accepts an unknown key "
                    "(typos would pass silently; derive from PluginParams)")


def _config_round_trip(target, ex):
    """A full run config using the plugin survives dump_yaml -> parse -> validate."""
    from granflow.config import config_model
    from granflow.config.loader import dump_yaml, parse_yaml
    from granflow.testing.scenarios import Collision, contact_scenario

    if target.kind == "submodel":
        from granflow.testing.checks_submodel import _raw

        raw = _raw(target, 3)
    else:
        raw = _scenario_for(target, ex, Collision, contact_scenario)
    model = config_model(target.registry)
    try:
        cfg = model.model_validate(raw)
    except ValidationError as exc:
        raise LawBroken("parameter schema valid", "a run config using the example does not "
                        f"validate: {exc.errors()[0]['msg']} at "
                        f"{'.'.join(map(str, exc.errors()[0]['loc']))}") from None
    text = dump_yaml(cfg)
    back = model.model_validate(parse_yaml(text))
    if back != cfg:
        raise LawBroken("parameter schema round-trips YAML",
                        "the run config changes on a YAML round trip", {"yaml": text[:400]})


def _scenario_for(target, ex, Collision, contact_scenario):  # noqa: N803
    if target.kind == "contact_model":
        return contact_scenario(target, ex, Collision(), capabilities=())
    from granflow.testing.checks_walls import base_scenario

    raw = base_scenario()
    p = ex.model_dump(mode="json")
    if target.kind == "damping":
        raw["damping"] = [p]
    elif target.kind == "wall_driver":
        raw["wall_drivers"] = [{**p, "walls": ["moving"]}]
    else:
        raw["diagnostics"] = [p]
    return raw


def _feedback_row() -> np.ndarray:
    """A feedback row as a servo-like driver sees it: 10 N on 0.1 m of wall, 3 contacts."""
    from granflow.engine.layout import FB_CONTACTS, FB_FY, FB_LENGTH, N_FB

    fb = np.zeros(N_FB)
    fb[FB_FY], fb[FB_LENGTH], fb[FB_CONTACTS] = 10.0, 0.1, 3.0
    return fb


def _compiles(target):
    cls = target.cls
    if target.kind == "submodel":
        return _compiles_submodel(target)
    fns = [name for (kind, name) in SIGNATURES if kind == target.kind]
    if target.kind == "damping":
        fns = ["dashpot" if cls.scope == "contact" else "damp"]
    if not fns:
        raise Skipped("diagnostics run at Python level: nothing to compile")
    coeff = _coeff(target)
    hist = np.array([h.initial for h in getattr(cls, "history", ())], dtype=np.float64)
    notes = []
    for name in fns:
        fn = getattr(cls, name)
        argnames = SIGNATURES[(target.kind, name)]
        if target.kind == "wall_driver" and getattr(cls, "feedback", False):
            argnames = (*argnames, "fb[:]")
        args = [coeff.copy() if a == "c[:]" else hist.copy() if a == "h[:]" else
                _feedback_row() if a == "fb[:]" else 0.0 for a in argnames]
        args = _typical_args(target.kind, name, args)
        try:
            out = fn(*args)
        except Exception as exc:  # noqa: BLE001 - numba typing errors and anything else
            text = str(exc).strip().splitlines()
            short = "\n      ".join(line for line in text[:12] if line.strip())
            raise LawBroken("njit functions compile in nopython mode with the engine's types",
                            f"'{name}' does not compile or run: {type(exc).__name__}:\n      "
                            f"{short}", {"signature": f"{name}(" + ", ".join(
                                "float64[::1]" if a.endswith("[:]") else f"{a}: float64"
                                for a in argnames) + ")"}) from None
        if not fn.targetoptions.get("nopython", True) or fn.targetoptions.get("forceobj"):
            raise LawBroken("njit functions compile in nopython mode with the engine's types",
                            f"'{name}' is compiled in object mode; use @njit")
        n = RETURNS[name]
        vals = out if isinstance(out, tuple) else (out,)
        if len(vals) not in n or not all(isinstance(v, (float, int, np.floating, np.integer))
                                         for v in vals):
            count = " or ".join(map(str, n))
            raise LawBroken("njit functions return what the engine expects",
                            f"'{name}' must return {count} float{'s' if n != (1,) else ''}, "
                            f"returned {out!r}")
        sig = fn.nopython_signatures[-1]
        if "float64" not in str(sig.return_type):
            notes.append(f"{name} returns {sig.return_type}; the engine expects float64")
        if fn.targetoptions.get("cache"):
            notes.append(f"{name} uses cache=True: the fused kernel is the cache; numba's own "
                         "cache may link stale helpers (see the plugin contract)")
    return notes


def _typical_args(kind, name, args):
    """Physically sensible non-zero inputs so that a first call exercises the law."""
    if kind == "contact_model" and name == "normal_force":
        args[:4] = [1e-5, 0.1, 5e-3, 1e-2]
    elif kind == "contact_model":
        args[:7] = [0.01, 1e-6, 1e5, 0.5, 1.0, 0.0, 0.0]
    elif name == "dashpot":
        args[:6] = [1.0, 0.1, 0.05, 1e5, 1e5, 1e-2]
    elif name == "damp":
        args[:2] = [1.0, 0.1]
    else:
        args[0] = 0.01
    return args


def _coeff(target) -> np.ndarray:
    cls = target.cls
    try:
        if target.kind == "contact_model":
            ex = target.contact_examples()[0]
            c = cls.pack(ex.params, ex.materials[0], ex.materials[1], False)
        else:
            c = cls.pack(target.param_examples()[0])
        return np.ascontiguousarray(np.atleast_1d(np.asarray(c, dtype=np.float64)))
    except LawBroken:
        raise
    except Exception as exc:  # noqa: BLE001
        raise LawBroken("pack() returns the coefficient vector",
                        f"pack() raised {type(exc).__name__}: {exc}") from None


for _kind in KINDS:
    check(_kind, "C1_contract", "metadata and plugin contract")(_contract)
    check(_kind, "C2_schema", "parameter schema valid and round-trips YAML")(_schema)
    if _kind != "diagnostic":
        check(_kind, "C4_compiles",
              "njit functions compile in nopython mode with the engine's types")(_compiles)
