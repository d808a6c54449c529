"""``-q/--quiet`` and ``-v/--verbose``, accepted before or after any sub-command.

Levels: -1 quiet (only warnings, failed checks and errors, all on stderr), 0 the default
report, 1 and more: verbose (sub-commands add detail: ``run`` lists the plugins it uses with
their packages and the kernel cache folder, ``check-plugin`` the notes of passing checks; an
error shows its traceback). ``level(args)`` reads it.

One home for every sub-command: ``granflow.cli.main`` runs each one inside ``applied(args)``,
which, when quiet, sends what it prints on stdout through :class:`QuietStream` (to stderr,
only the lines :func:`important` keeps). What a sub-command prints as its product rather than
as a report (the schema, the shear results, the plugin list) goes to ``data_out()`` and is
kept. Errors are reported with ``fail(args, message)`` (with -v: the traceback first).
"""
from __future__ import annotations

import argparse
import contextlib
import io
import re
import sys

QUIET = -1

# a report line that needs a person's attention at every level: a warning, a failed check or
# an error, optionally after one "what: " tag (e.g. "sweep: FAILED r003 ...")
_IMPORTANT = re.compile(r"\s*(?:[\w .-]+: )?(?:WARNING|warning:|\[FAIL\]|FAIL\b|FAILED\b"
                        r"|ERROR\b|error:|PROBLEM\b|failed:)")
_data = None  # the stdout of the sub-command being run, before any redirection


def add_arguments(parser: argparse.ArgumentParser, top: bool) -> None:
    """The two flags on ``parser``; on a sub-command's parser they default to nothing, so a
    flag given before the sub-command is kept. A parser that has its own ``-v`` keeps it."""
    default = {} if top else {"default": argparse.SUPPRESS}
    parser.add_argument("-q", "--quiet", action="store_true",
                        help="print only warnings, failed checks and errors", **default)
    if "-v" not in parser._option_string_actions:
        parser.add_argument("-v", "--verbose", action="count",
                            help="more detail (repeatable); errors with their traceback",
                            **({"default": 0} if top else default))


def add_to_sub_commands(parser: argparse.ArgumentParser) -> None:
    """The flags on every sub-command's parser, nested ones (``plot flow``) included."""
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for sub in action.choices.values():
                add_arguments(sub, top=False)
                add_to_sub_commands(sub)


def level(args) -> int:
    """-1 quiet, 0 default, n for -v given n times (quiet wins over verbose)."""
    if getattr(args, "quiet", False):
        return QUIET
    return int(getattr(args, "verbose", 0) or 0)


def important(line: str) -> bool:
    """Whether a report line is kept when quiet (warnings, failed checks, errors)."""
    return bool(_IMPORTANT.match(str(line)))


class QuietStream(io.TextIOBase):
    """A text stream that passes on to ``target`` only the important lines and the more
    deeply indented lines that follow one (a failed check's explanation)."""

    def __init__(self, target):
        self.target, self._part, self._indent = target, "", None

    def writable(self) -> bool:
        return True

    def write(self, text: str) -> int:
        lines = (self._part + text).split("\n")
        self._part = lines.pop()
        for line in lines:
            self._line(line)
        return len(text)

    def _line(self, line: str) -> None:
        indent = len(line) - len(line.lstrip())
        if important(line):
            self._indent = indent
        elif self._indent is None or not line.strip() or indent <= self._indent:
            self._indent = None
            return
        self.target.write(line + "\n")

    def flush(self) -> None:
        if self._part:
            self._line(self._part)
            self._part = ""
        self.target.flush()


def report_stream(args, stream):
    """``stream`` itself, or when quiet a :class:`QuietStream` onto it."""
    return QuietStream(stream) if level(args) == QUIET else stream


@contextlib.contextmanager
def applied(args):
    """Run a sub-command at its level: when quiet, its stdout goes through a QuietStream to
    stderr; ``data_out()`` stays the stdout it was given."""
    global _data
    saved, _data = _data, sys.stdout
    try:
        if level(args) == QUIET:
            quiet = QuietStream(sys.stderr)
            with contextlib.redirect_stdout(quiet):
                try:
                    yield
                finally:
                    quiet.flush()
        else:
            yield
    finally:
        _data = saved


def data_out():
    """Where a sub-command prints its product (kept at every level): the real stdout."""
    return _data if _data is not None else sys.stdout


def echo_for(args):
    """``print`` at the default level; when quiet, only the report lines that need a
    person's attention (warnings, failed checks), to stderr."""
    if level(args) > QUIET:
        return print

    def keep(line: str = "") -> None:
        if important(line):
            print(line, file=sys.stderr)

    return keep


def traceback_if_verbose(args) -> None:
    """With -v, the traceback of the exception being handled (to stderr), before the
    one-line message every level gets."""
    if level(args) > 0 and sys.exc_info()[0] is not None:
        import traceback

        traceback.print_exc()


def fail(args, message: str, code: int = 2) -> int:
    """Report a sub-command's error (one line on stderr, at every level; with -v the
    traceback of the exception being handled first) and return its exit code (default 2,
    bad input)."""
    traceback_if_verbose(args)
    print(message, file=sys.stderr)
    return code


def describe_run(args, cfg) -> None:
    """With -v: the plugins the config uses, each with the package it comes from, and the
    folder of the kernel cache."""
    if level(args) < 1:
        return
    from granflow.engine.kernel_cache import cache_dir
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
