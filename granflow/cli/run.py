"""``granflow run CONFIG [-o OUT.h5] [--set key=value ...]`` or ``granflow run --resume CKPT``

Everything that can be checked before the kernel is compiled is checked first (config file,
``--set`` values, config, plugins, output path and its lock, the checkpoint and its output);
each error names the file, key or plugin and what to do, and ends with a documented exit code
(``granflow.cli.errors``, docs/reliability.md)."""
from __future__ import annotations

import sys

from granflow.cli import verbosity
from granflow.cli.errors import (
    EXIT_BAD_INPUT,
    EXIT_CHECKS_FAILED,
    EXIT_OK,
    EXIT_RUN_FAILED,
    EXIT_SIGNAL_BASE,
    InputError,
    check_config_file,
    check_overrides,
)
from granflow.config.loader import ConfigError, load_config
from granflow.plugin_api import DiagnosticError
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
    p.add_argument("--overwrite", action="store_true",
                   help="replace an existing output file and its checkpoint (never a file "
                   "that is not a granflow output)")
    p.add_argument("--no-progress", action="store_true", help="no progress line (off a terminal: "
                   "one every minute or 10 %% of the run)")
    p.add_argument("-y", "--yes", action="store_true",
                   help="run a large run (estimated above an hour or half the memory) without "
                   "asking; needed off a terminal")
    p.add_argument("--threads", type=int, help="kernel threads (default: config, else all cores)")
    p.set_defaults(func=main)


def _error(msg: str, code: int) -> int:
    print(f"error: {msg}", file=sys.stderr)
    return code


def main(args) -> int:
    from granflow.cost import confirmation
    from granflow.engine.health import RunUnstable
    from granflow.engine.run_loop import RunInterrupted
    from granflow.experiment import resume_experiment, run_experiment
    from granflow.io.checkpoint import CheckpointError
    from granflow.io.output_guard import OutputError

    if (args.config is None) == (args.resume is None):
        return _error("give a CONFIG to run, or --resume CHECKPOINT (not both)", EXIT_BAD_INPUT)
    if args.resume and (args.overrides or args.output or args.overwrite):
        return _error("--resume continues the saved run as it was, into its own output; --set, "
                      "-o and --overwrite do not apply (start a new run with start_from: in a "
                      "config instead)", EXIT_BAD_INPUT)
    if args.threads is not None and args.threads < 1:
        return _error(f"--threads {args.threads}: give a count >= 1", EXIT_BAD_INPUT)
    echo, progress = verbosity.echo_for(args), not args.no_progress and not args.quiet
    try:
        if args.resume:
            result = resume_experiment(args.resume, progress=progress, threads=args.threads,
                                       echo=echo)
        else:
            check_config_file(args.config)
            check_overrides(args.overrides)
            overrides = list(args.overrides)
            if args.threads is not None:
                overrides.append(f"threads={args.threads}")
            cfg = load_config(args.config, overrides)
            verbosity.describe_run(args, cfg)
            result = run_experiment(cfg, args.output or cfg.output.path, echo=echo,
                                    progress=progress, overwrite=args.overwrite,
                                    confirm=confirmation(args.yes))
    except RunInterrupted as exc:
        return _interrupted(exc)
    except KeyboardInterrupt:
        print("\ninterrupted: the output written so far is kept", file=sys.stderr)
        return EXIT_SIGNAL_BASE + 2
    except Exception as exc:
        verbosity.traceback_if_verbose(args)
        during = getattr(exc, "granflow_run_step", None)
        if during is not None:
            if not isinstance(exc, DiagnosticError | OSError | ValueError | TypeError
                              | RunUnstable):
                raise  # an engine bug: the top-level guard shows it with a report request
            step, t = during
            return _error(f"the run stopped at step {step} (t = {t:.6g} s): {_text(exc)}",
                          EXIT_RUN_FAILED)
        if isinstance(exc, InputError | ConfigError | PluginError | CheckpointError
                      | OutputError | ValueError | OSError):
            return _error(_text(exc), EXIT_BAD_INPUT)
        raise
    return EXIT_OK if result.passed else EXIT_CHECKS_FAILED


def _text(exc: BaseException) -> str:
    """An exception's message, with the file for an OSError that names one."""
    if isinstance(exc, OSError) and exc.filename and str(exc.filename) not in str(exc):
        return f"{exc.filename}: {exc.strerror or exc}"
    return str(exc)


def _interrupted(exc) -> int:
    """Exit code 128 + N for a run stopped by signal N. Stopped before the first step
    (``granflow.interrupt.StartInterrupted``): say so; with a compilation still running in
    its helper thread, leave at once (nothing is written yet, no cleanup is pending)."""
    import os

    from granflow.interrupt import StartInterrupted

    code = EXIT_SIGNAL_BASE + exc.signum
    if isinstance(exc, StartInterrupted):
        print(f"\n{exc}", file=sys.stderr)
        if exc.abandoned_thread:
            sys.stdout.flush()
            sys.stderr.flush()
            os._exit(code)
    return code
