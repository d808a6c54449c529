"""``granflow validate CONFIG [--set key=value ...]``: check a config without running it."""
from __future__ import annotations

import sys

from granflow.config.loader import ConfigError, load_config


def add_parser(sub) -> None:
    p = sub.add_parser("validate", help="validate a config (nothing is run)")
    p.add_argument("config")
    p.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE")
    p.set_defaults(func=main)


def main(args) -> int:
    try:
        cfg = load_config(args.config, args.overrides)
    except ConfigError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    n = len(cfg.particles)
    print(f"{args.config}: valid ({n} particles, {len(cfg.walls)} walls, contact model "
          f"'{cfg.contact_model.kind}')")
    return 0
