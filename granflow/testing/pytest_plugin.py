"""The ``granflow`` pytest plugin (entry point ``pytest11``): inert unless asked.

Loaded in every pytest run of an environment where granflow is installed, so it imports
nothing heavy at start-up and changes nothing by itself. It adds

* ``--granflow-target=NAME`` (repeatable): run the conformance suite on an installed plugin,
  entry point or distribution (``--granflow-target=all``: every plugin), in addition to
  whatever tests were collected; ``--granflow-check=ID`` narrows it to some checks and
  ``--granflow-no-engine`` leaves out the checks that run simulations;
* the fixture ``granflow_conformance_cases`` and the marker ``granflow_conformance``;
* a terminal summary table of plugins x checks when conformance tests ran.

Base classes and the parametrizer live in :mod:`granflow.testing.conformance`.
"""
from __future__ import annotations

from pathlib import Path

SUITE_FILE = Path(__file__).with_name("suite_tests.py")


def pytest_addoption(parser):
    group = parser.getgroup("granflow", "granflow plugin conformance suite")
    group.addoption("--granflow-target", action="append", default=[], metavar="NAME",
                    help="run the conformance suite on a plugin, entry point or distribution "
                         "('all': every installed plugin); repeatable")
    group.addoption("--granflow-check", action="append", default=[], metavar="ID",
                    help="only checks whose id contains ID (e.g. C6); repeatable")
    group.addoption("--granflow-no-engine", action="store_true",
                    help="leave out the checks that run simulations through the engine")


def pytest_configure(config):
    config.addinivalue_line("markers", "granflow_conformance: a granflow plugin conformance "
                            "check (added by the granflow pytest plugin)")
    if config.getoption("--granflow-target", default=None):
        config.args.append(str(SUITE_FILE))


def pytest_collection_modifyitems(items):
    import pytest

    for item in items:
        case = getattr(getattr(item, "callspec", None), "params", {})
        if any(type(v).__name__ == "Case" for v in case.values()):
            item.add_marker(pytest.mark.granflow_conformance)


def targets_from_options(config):
    names = config.getoption("--granflow-target")
    return None if "all" in names else names


def pytest_generate_tests(metafunc):
    if "granflow_target_case" in metafunc.fixturenames:
        from granflow.testing.conformance import cases

        cfg = metafunc.config
        cs = cases(targets_from_options(cfg), cfg.getoption("--granflow-check") or None,
                   not cfg.getoption("--granflow-no-engine"))
        metafunc.parametrize("granflow_target_case", cs, ids=[c.id for c in cs])


def pytest_terminal_summary(terminalreporter):
    rows = {}
    for outcome in ("passed", "failed", "skipped", "xfailed", "xpassed"):
        for rep in terminalreporter.stats.get(outcome, []):
            if "granflow_conformance" in getattr(rep, "keywords", {}) and rep.when in (
                    "call", "setup") and "[" in rep.nodeid:
                pid = rep.nodeid.rsplit("[", 1)[1].rstrip("]")
                plugin, _, chk = pid.partition("-")
                if chk:
                    rows.setdefault(plugin, {})[chk] = outcome
    if not rows:
        return
    mark = {"passed": "ok", "failed": "FAIL", "skipped": "skip", "xfailed": "xfail",
            "xpassed": "XPASS"}
    terminalreporter.section("granflow conformance")
    for plugin, res in sorted(rows.items()):
        bad = [c for c, o in res.items() if o in ("failed", "xpassed")]
        summary = f"{sum(o == 'passed' for o in res.values())}/{len(res)} passed"
        terminalreporter.write_line(f"{plugin:32s} {summary}" + (
            "  FAILED: " + ", ".join(bad) if bad else ""))
        terminalreporter.write_line("    " + " ".join(f"{c.split('_')[0]}:{mark[o]}"
                                                      for c, o in res.items()))
