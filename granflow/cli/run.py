"""``granflow run CONFIG [-o OUT.h5] [--set key=value ...]`` or ``granflow run --resume CKPT``"""
from __future__ import annotations

import sys

from granflow.config.loader import ConfigError, load_config
from granflow.plugin_api.registry import PluginError


def add_parser(sub) -> None:
    p = sub.add_parser("run", help="run an experiment from a YAML config, or resume one")
    p.add_argument("config", nargs="?", help="YAML config file")
    p.add_argument("-o", "--output", help="HDF5 output file (default: output.path of the config)")
    p.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                   help="override a config value, e.g. --set damping.0.beta_n=0.3 (repeatable)")
    p.add_argument("--resume", metavar="CHECKPOINT",
                   help="continue an interrupted run from its checkpoint (OUT.checkpoint.h5), "
                   "bit for bit, into the same output file")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument("--threads", type=int, help="kernel threads (default: config, else all cores)")
    p.set_defaults(func=main)


def main(args) -> int:
    from granflow.engine.simulation import RunInterrupted
    from granflow.experiment import resume_experiment, run_experiment

    if (args.config is None) == (args.resume is None):
        print("error: give a CONFIG to run, or --resume CHECKPOINT (not both)", file=sys.stderr)
        return 2
    if args.resume and (args.overrides or args.output):
        print("error: --resume continues the saved run as it was; --set and -o do not apply "
              "(start a new run with start_from: in a config instead)", file=sys.stderr)
        return 2
    try:
        if args.resume:
            result = resume_experiment(args.resume, progress=not args.no_progress,
                                       threads=args.threads)
        else:
            overrides = list(args.overrides)
            if args.threads is not None:
                overrides.append(f"threads={args.threads}")
            cfg = load_config(args.config, overrides)
            result = run_experiment(cfg, args.output or cfg.output.path,
                                    progress=not args.no_progress)
    except ConfigError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except (PluginError, ValueError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except RunInterrupted:
        return 130
    except KeyboardInterrupt:
        print("\ninterrupted: the output written so far is kept", file=sys.stderr)
        return 130
    return 0 if result.passed else 1
