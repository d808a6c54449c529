"""``granflow run CONFIG [-o OUT.h5] [--set key=value ...]``"""
from __future__ import annotations

import sys

from granflow.config.loader import ConfigError, load_config
from granflow.plugin_api.registry import PluginError


def add_parser(sub) -> None:
    p = sub.add_parser("run", help="run an experiment from a YAML config")
    p.add_argument("config", help="YAML config file")
    p.add_argument("-o", "--output", help="HDF5 output file (default: output.path of the config)")
    p.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                   help="override a config value, e.g. --set damping.0.beta_n=0.3 (repeatable)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument("--threads", type=int, help="kernel threads (default: config, else all cores)")
    p.set_defaults(func=main)


def main(args) -> int:
    from granflow.experiment import run_experiment

    try:
        overrides = list(args.overrides)
        if args.threads is not None:
            overrides.append(f"threads={args.threads}")
        cfg = load_config(args.config, overrides)
    except ConfigError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    try:
        result = run_experiment(cfg, args.output or cfg.output.path,
                                progress=not args.no_progress)
    except (PluginError, ValueError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("\ninterrupted: the output written so far is kept", file=sys.stderr)
        return 130
    return 0 if result.passed else 1
