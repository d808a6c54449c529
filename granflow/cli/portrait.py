"""``granflow portrait MODEL [--set key=value ...] -o FIG.png``: the force law of a contact model.

Drives one contact through load, unload, reload and pull-off cycles with the plugin's own njit
functions and plots normal force vs overlap and the tangential response (granflow.analysis.
portrait). ``--set`` takes the model's per-material keys (particle values, combined as the
model combines them), its model-wide options and ``friction``.
"""
from __future__ import annotations

import yaml

from granflow.cli import verbosity
from granflow.config.loader import ConfigError, parse_yaml


def add_parser(sub) -> None:
    p = sub.add_parser("portrait", help="plot a contact model's force law (no simulation)")
    p.add_argument("model", help="contact model kind (see 'granflow plugins')")
    p.add_argument("--set", dest="settings", action="append", default=[], metavar="KEY=VALUE",
                   help="material key, model option or friction (repeatable)")
    p.add_argument("--radius", type=float, default=0.01, help="ball radius (m), default 0.01")
    p.add_argument("--delta-max", type=float, default=1e-4,
                   help="overlap of the first loading (m), default 1e-4")
    p.add_argument("--wall", action="store_true", help="ball-wall contact instead of ball-ball")
    p.add_argument("-o", "--output", required=True, help="figure file (png, pdf, svg)")
    p.set_defaults(func=main)


def main(args) -> int:
    from granflow.analysis.portrait import plot, portrait
    from granflow.plugin_api.registry import PluginError

    settings = {}
    for item in args.settings:
        key, sep, text = item.partition("=")
        if not sep:
            return verbosity.fail(args, f"error: --set '{item}': expected key=value")
        try:
            settings[key.strip()] = parse_yaml(text)
        except (ConfigError, yaml.YAMLError) as exc:
            reason = "; ".join(exc.problems) if isinstance(exc, ConfigError) else str(exc)
            return verbosity.fail(args, f"error: --set '{item}': {reason}")
    try:
        p = portrait(args.model, settings, radius=args.radius, delta_max=args.delta_max,
                     wall=args.wall)
    except (KeyError, ValueError, PluginError) as exc:
        return verbosity.fail(args, f"error: {exc}")
    plot(p, args.output)
    extra = ", ".join(f"{k} {v:.4g}" for k, v in p.notes.items())
    print(f"{args.output}: portrait of '{args.model}' (f_n from {p.fn.min():.4g} to "
          f"{p.fn.max():.4g} N; {extra})")
    return 0
