"""``granflow plugins``: what is installed, with each plugin's parameters, units and defaults."""
from __future__ import annotations

import functools

from pydantic_core import PydanticUndefined

from granflow.cli import verbosity
from granflow.numbers import NUMBER_METADATA, plain_type
from granflow.plugin_api.registry import get_registry


def add_parser(sub) -> None:
    p = sub.add_parser("plugins", help="list installed plugins and their parameters")
    p.add_argument("--kind", choices=["contact_model", "damping", "wall_driver", "diagnostic",
                                      "submodel"],
                   help="list only the plugins of this kind")
    p.set_defaults(func=main)


def describe_fields(model) -> list[str]:
    lines = []
    for name, f in model.model_fields.items():
        if name == "kind":
            continue
        extra = f.json_schema_extra if isinstance(f.json_schema_extra, dict) else {}
        unit = extra.get("unit", "")
        default = "required" if f.default is PydanticUndefined and f.default_factory is None \
            else f"default {f.default_factory() if f.default_factory else f.default!r}"
        bounds = [str(m) for m in f.metadata if m not in NUMBER_METADATA]
        plain = plain_type(f.annotation)
        ann = getattr(plain, "__name__", str(plain)).replace("typing.", "")
        lines.append(f"      {name} ({ann}{', ' + unit if unit else ''}; {default}"
                     f"{'; ' + ', '.join(bounds) if bounds else ''}): {f.description or ''}")
    return lines


def main(args) -> int:
    say = functools.partial(print, file=verbosity.data_out())  # the product: kept with -q
    reg = get_registry()
    for kind, table in reg.plugins.items():
        if args.kind and kind != args.kind:
            continue
        say(f"{kind}:")
        if not table:
            say("  (none installed)")
        for name, cls in sorted(table.items()):
            doc = (cls.__doc__ or "").strip().splitlines()
            say(f"  {name}  [{reg.origin.get(cls, '?')}]")
            if doc:
                say(f"    {doc[0]}")
            if kind == "damping":
                say(f"    scope: {cls.scope}")
            say("    parameters:")
            say("\n".join(describe_fields(cls.Params)) or "      (none)")
            if kind == "submodel":
                say(f"    slot: {'/'.join(cls.slots())}; ABI version {cls.abi_version}")
                if cls.MaterialParams is not None:
                    say("    per-material parameters:")
                    say("\n".join(describe_fields(cls.MaterialParams)))
                if cls.history:
                    say("    contact history: " + ", ".join(
                        f"{h.name} [{h.unit}] ({h.description})" for h in cls.history))
            if kind == "contact_model":
                say("    per-material parameters:")
                say("\n".join(describe_fields(cls.MaterialParams)))
                if cls.history:
                    say("    contact history: " + ", ".join(
                        f"{h.name} [{h.unit}] ({h.description})" for h in cls.history))
    if reg.problems:
        say("problems:")
        for p in reg.problems:
            say(f"  {p.source}: {p.reason}")
        return 1
    return 0
