"""The granflow pytest plugin: inert by default; base classes and --granflow-target work."""
from __future__ import annotations

import re

import pytest

pytest_plugins = ["pytester"]
QUIET = ("-p", "no:cacheprovider", "-W", "ignore::pytest.PytestAssertRewriteWarning")


def test_plugin_is_inert_by_default(pytester):
    pytester.makepyfile("def test_one():\n    assert True\n")
    res = pytester.runpytest_inprocess(*QUIET)
    res.assert_outcomes(passed=1)
    assert "granflow conformance" not in res.stdout.str()


def test_base_class_reports_each_law(pytester):
    pytester.makepyfile(test_mine="""
from granflow.testing import ContactModelConformance
from tests.testing_plugin.broken import Lopsided


class TestHooke(ContactModelConformance):
    plugin = "hooke"
    engine = False


class TestLopsided(ContactModelConformance):
    plugin = Lopsided
    select = ["C6_"]
""")
    res = pytester.runpytest_inprocess(*QUIET, "-q")
    outcomes = res.parseoutcomes()
    assert outcomes.get("failed") == 1 and outcomes.get("passed", 0) >= 8, outcomes
    out = res.stdout.str()
    assert "contact_model.lopsided-C6_equal_and_opposite" in out
    assert "equal and opposite forces" in out
    assert "granflow conformance" in out  # the summary table


def test_target_option_runs_the_suite(pytester):
    res = pytester.runpytest_inprocess(*QUIET, "-q",
                                       "--granflow-target=local", "--granflow-no-engine")
    res.assert_outcomes(passed=5)
    assert "damping.local" in res.stdout.str()


def test_unknown_target_is_a_usage_error(pytester):
    res = pytester.runpytest_inprocess(*QUIET, "--granflow-target=nope_xyz")
    assert res.ret != 0
    assert "no installed plugin" in res.stdout.str() + res.stderr.str()


# "N checks ...: N passed" (N depends on the checks registered in this process so far: the
# pytester runs above may add their own)
ALL_PASSED = re.compile(r"(\d+) checks in [^:]*: \1 passed\n")


@pytest.mark.parametrize("argv, code, words", [
    (["check-plugin", "local", "sinusoidal", "--no-engine"], 0,
     ["damping.local", "PASS  D1_never_adds_energy", "wall_driver.sinusoidal", ALL_PASSED]),
    (["check-plugin", "no_such_plugin_xyz"], 1, ["no installed plugin"]),
    (["check-plugin", "builtin", "--check", "C1_"], 0, ["contact_model.hooke", "PASS  C1"]),
])
def test_check_plugin_cli(capsys, argv, code, words):
    from granflow.cli import main

    assert main(argv) == code
    out = capsys.readouterr().out
    for w in words:
        found = w.search(out) if isinstance(w, re.Pattern) else w in out
        assert found, (w, out)


def test_check_plugin_pytest_runs_the_suite_only(tmp_path, monkeypatch, capsys):
    """``granflow check-plugin --pytest`` with the plugin's pytest11 entry point installed: it
    starts (the plugin is not registered twice) and collects the suite only, not the current
    folder (which here holds a failing test)."""
    from granflow.cli import main

    (tmp_path / "test_elsewhere.py").write_text("def test_not_ours():\n    assert False\n")
    monkeypatch.chdir(tmp_path)
    rc = main(["check-plugin", "contact_model.hooke", "--pytest", "--no-engine", "--check", "C1_"])
    out = capsys.readouterr().out
    assert rc == 0, out
    assert "contact_model.hooke" in out and "1 passed" in out and "test_not_ours" not in out
