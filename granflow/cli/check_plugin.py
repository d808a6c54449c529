"""``granflow check-plugin NAME...``: run the conformance suite on installed plugins.

NAME is a plugin name (``hooke``, or ``contact_model.hooke``), an entry-point name
(``builtin``) or a distribution name (``granflow-linear-cohesion``); ``--all`` checks every
installed plugin. Prints one line per check and, for each failure, the law that was broken and
the inputs; exits 1 if anything failed (or a matching plugin could not be loaded).
"""
from __future__ import annotations

import sys
import time

from granflow.cli import verbosity


def add_parser(sub) -> None:
    p = sub.add_parser("check-plugin", help="run the plugin conformance suite on installed plugins",
                       description=__doc__.split("\n\n", 1)[1])
    p.add_argument("names", nargs="*", metavar="NAME",
                   help="plugin, entry-point or distribution name")
    p.add_argument("--all", action="store_true", help="check every installed plugin")
    p.add_argument("--check", action="append", default=[], metavar="ID",
                   help="only checks whose id contains ID (e.g. C6); repeatable")
    p.add_argument("--no-engine", action="store_true",
                   help="leave out the checks that run simulations (faster, no kernel compile)")
    p.add_argument("--pytest", action="store_true",
                   help="run the suite through pytest instead (same checks, pytest's report)")
    p.set_defaults(func=main)


MARK = {"passed": "PASS ", "failed": "FAIL ", "error": "ERROR", "skipped": "skip ",
        "xfailed": "xfail", "xpassed": "XPASS"}


def main(args) -> int:
    from granflow.testing import SUITE_VERSION, resolve, run_checks

    if not args.names and not args.all:
        return verbosity.fail(args, "error: give a plugin name (see `granflow plugins`) or --all")
    if args.pytest:
        import pytest

        opts = [f"--granflow-target={n}" for n in (args.names or ["all"])]
        opts += [f"--granflow-check={c}" for c in args.check]
        opts += ["--granflow-no-engine"] if args.no_engine else []
        from granflow.testing.pytest_plugin import SUITE_FILE

        # the suite file as the one path: else pytest collects the current folder too
        return int(pytest.main(["-q", *_load_pytest_plugin(), str(SUITE_FILE), *opts]))
    res = resolve(None if args.all else args.names)
    print(f"granflow conformance suite {SUITE_VERSION}")
    for prob in res.problems:
        print(f"PROBLEM {prob}")
    if not res.targets:
        return 1
    t0 = time.perf_counter()
    current = [None]

    def show(r):
        if r.plugin != current[0]:
            current[0] = r.plugin
            t = next(t for t in res.targets if t.label == r.plugin)
            print(f"\n{r.plugin}  [{t.origin}]")
        print(f"  {MARK[r.status]} {r.check:40s} {r.law}  ({r.seconds:.2f} s)")
        if r.status not in ("passed",) and r.message:
            print("        " + r.message.replace("\n", "\n        "))
        if verbosity.level(args) > 0:  # -v: the notes of passing checks too
            for n in r.notes:
                print(f"        note: {n}")
        sys.stdout.flush()

    results = run_checks(res.targets, args.check or None, not args.no_engine, on_result=show)
    counts = {}
    for r in results:
        counts[r.status] = counts.get(r.status, 0) + 1
    bad = [r for r in results if not r.ok]
    print(f"\n{len(res.targets)} plugin(s), {len(results)} checks in "
          f"{time.perf_counter() - t0:.1f} s: "
          + ", ".join(f"{n} {k}" for k, n in sorted(counts.items())))
    if bad:
        print("failed: " + ", ".join(f"{r.plugin} {r.check}" for r in bad))
    return 1 if bad or res.problems else 0


PYTEST_PLUGIN = "granflow.testing.pytest_plugin"


def _load_pytest_plugin() -> list[str]:
    """``-p`` for the suite's pytest plugin, unless pytest loads it anyway from granflow's
    ``pytest11`` entry point (naming it twice makes pytest refuse to start)."""
    import os
    from importlib.metadata import entry_points

    if not os.environ.get("PYTEST_DISABLE_PLUGIN_AUTOLOAD") and any(
            ep.value == PYTEST_PLUGIN for ep in entry_points(group="pytest11")):
        return []
    return ["-p", PYTEST_PLUGIN]
