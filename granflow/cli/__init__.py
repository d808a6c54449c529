"""The ``granflow`` command line: one module per sub-command, each exposing ``add_parser``."""
from __future__ import annotations

import argparse
import importlib
import sys

# Sub-command modules (granflow.cli.<name>); each defines add_parser(subparsers) which registers
# its parser and sets ``func`` (called with the parsed namespace, returns an exit code).
SUBCOMMANDS = ("run", "validate", "schema", "plugins", "shear", "portrait", "verify", "check_plugin",
               "new_plugin", "plot", "sweep", "export", "upgrade")


def build_parser() -> argparse.ArgumentParser:
    from granflow._version import __version__
    from granflow.cli import verbosity

    parser = argparse.ArgumentParser(
        prog="granflow", description="granflow: plugin-driven DEM simulation of granular materials"
    )
    parser.add_argument("--version", action="version", version=f"granflow {__version__}",
                        help="print the version and exit")
    verbosity.add_arguments(parser, top=True)
    sub = parser.add_subparsers(dest="command", metavar="COMMAND",
                                help="the sub-command (granflow COMMAND -h for its options)")
    for name in SUBCOMMANDS:
        try:
            module = importlib.import_module(f"granflow.cli.{name}")
        except ModuleNotFoundError as exc:  # a sub-command not written yet
            if exc.name == f"granflow.cli.{name}":
                continue
            raise
        module.add_parser(sub)
    verbosity.add_to_sub_commands(parser)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Parse and dispatch, at the -q/-v level (``granflow.cli.verbosity``). The guard here:
    Ctrl-C outside a run exits 130 with one line; an error no sub-command expected (a bug)
    prints its traceback and a request to report it (exit 70). Expected faults never get here
    (each sub-command reports them by name), except a file that cannot be read or written,
    reported by its name (exit 2)."""
    from granflow.cli import verbosity
    from granflow.cli.errors import EXIT_BAD_INPUT, EXIT_INTERNAL, EXIT_SIGNAL_BASE, REPORT_LINE

    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 2
    try:
        with verbosity.applied(args):  # -q/-v for every sub-command, in one place
            return int(args.func(args) or 0)
    except KeyboardInterrupt:
        print("\ninterrupted", file=sys.stderr)
        return EXIT_SIGNAL_BASE + 2
    except Exception as exc:
        if isinstance(exc, OSError) and exc.filename:
            # a file a sub-command was given cannot be read or written: input, not a bug
            print(f"error: {exc.filename}: {exc.strerror or exc}", file=sys.stderr)
            return EXIT_BAD_INPUT
        import traceback

        traceback.print_exc()
        print(REPORT_LINE, file=sys.stderr)
        return EXIT_INTERNAL


if __name__ == "__main__":
    sys.exit(main())
