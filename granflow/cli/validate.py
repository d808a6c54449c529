"""``granflow validate CONFIG [--set key=value ...]``: check a config without running it."""
from __future__ import annotations

import sys
from pathlib import Path

from granflow.cli import verbosity
from granflow.cli.errors import InputError, check_config_file, check_overrides
from granflow.config.loader import ConfigError, load_config


def add_parser(sub) -> None:
    p = sub.add_parser("validate", help="validate a config (nothing is run)")
    p.add_argument("config", help="YAML config file")
    p.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                   help="override a config value before validating, as for run (repeatable)")
    p.set_defaults(func=main)


def main(args) -> int:
    try:
        check_config_file(args.config)
        check_overrides(args.overrides)
        cfg = load_config(args.config, args.overrides)
    except (ConfigError, InputError) as exc:
        return verbosity.fail(args, f"error: {exc}")
    if cfg.generate is not None:
        src = f"particles generated in '{cfg.generate.region}' at porosity {cfg.generate.porosity}"
    elif cfg.start_from is not None:
        src = f"particles from {cfg.start_from.checkpoint}"
        if not Path(cfg.start_from.checkpoint).exists():
            print(f"warning: start_from.checkpoint '{cfg.start_from.checkpoint}' does not exist "
                  "yet (run the config that writes it first)", file=sys.stderr)
    elif cfg.pack is not None:
        src = f"particles packed in a {cfg.pack.region.kind}"
    else:
        src = f"{len(cfg.particles)} particles"
    print(f"{args.config}: valid ({src}, {len(cfg.all_walls())} walls, {_contact(cfg)})")
    return 0


def _contact(cfg) -> str:
    """The contact law in words: the filled sub-model slots (and the short form they were
    written as)."""
    from granflow.abi import SLOTS

    slots = [f"{s} '{getattr(cfg.contact, s).kind}'" for s in SLOTS
             if getattr(cfg.contact, s, None) is not None]
    written = cfg.as_written()
    if written.contact_model is not None:
        return (f"contact model '{written.contact_model.kind}', run as slots: "
                f"{', '.join(slots)}")
    return f"{cfg.dimension}D, contact slots: {', '.join(slots)}"
