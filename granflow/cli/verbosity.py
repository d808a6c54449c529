"""``-q/--quiet`` and ``-v/--verbose``, accepted before or after any sub-command.

Levels: -1 quiet (only warnings, failed checks and errors, all on stderr), 0 the default
report, 1 and more: verbose (sub-commands add detail: ``run`` lists the plugins it uses with
their packages and the kernel cache folder; an error shows its traceback). ``level(args)``
reads it; ``echo_for(args)`` is the matching line printer for a run's report.
"""
from __future__ import annotations

import argparse
import sys

QUIET = -1


def add_arguments(parser: argparse.ArgumentParser, top: bool) -> None:
    """The two flags on ``parser``; on a sub-command's parser they default to nothing, so a
    flag given before the sub-command is kept. A parser that has its own ``-v`` (e.g.
    check-plugin's) keeps it."""
    default = {} if top else {"default": argparse.SUPPRESS}
    parser.add_argument("-q", "--quiet", action="store_true",
                        help="print only warnings, failed checks and errors", **default)
    if "-v" not in parser._option_string_actions:
        parser.add_argument("-v", "--verbose", action="count",
                            help="more detail (repeatable); errors with their traceback",
                            **({"default": 0} if top else default))


def level(args) -> int:
    """-1 quiet, 0 default, n for -v given n times (quiet wins over verbose)."""
    if getattr(args, "quiet", False):
        return QUIET
    return int(getattr(args, "verbose", 0) or 0)


def echo_for(args):
    """``print`` at the default level; when quiet, only the report lines that need a
    person's attention (warnings, failed checks), to stderr."""
    if level(args) > QUIET:
        return print

    def important(line: str = "") -> None:
        text = str(line).lstrip()
        if text.startswith(("WARNING", "[FAIL]")):
            print(line, file=sys.stderr)

    return important


def traceback_if_verbose(args) -> None:
    """With -v, the traceback of the exception being handled (to stderr), before the
    one-line message every level gets."""
    if level(args) > 0:
        import traceback

        traceback.print_exc()


def describe_run(args, cfg) -> None:
    """With -v: the plugins the config uses, each with the package it comes from, and the
    folder of the kernel cache."""
    if level(args) < 1:
        return
    from granflow.engine.codegen import cache_dir
    from granflow.plugin_api.registry import get_registry

    reg = get_registry()
    used = []
    if cfg.contact is not None:
        from granflow.abi import SLOTS

        used += [("submodel", f"{s}.{getattr(cfg.contact, s).kind}") for s in SLOTS
                 if getattr(cfg.contact, s, None) is not None]
    else:
        used.append(("contact_model", cfg.contact_model.kind))
    used += [("damping", d.kind) for d in cfg.damping]
    used += [("wall_driver", d.kind) for d in cfg.wall_drivers]
    used += [("diagnostic", d.kind) for d in cfg.diagnostics]
    print("plugins used:")
    for kind, name in dict.fromkeys(used):
        print(f"  {kind} {name}: {reg.origin.get(reg.get(kind, name), '?')}")
    print(f"kernel cache: {cache_dir()}")
