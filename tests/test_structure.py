"""The package's structure: the import graph of ``granflow`` has no cycles, the engine stays
independent of I/O and analysis, and the framework core does not build on the studies.

The graph is read from the source with :mod:`ast`, without importing anything: an edge is every
``import`` / ``from ... import`` statement anywhere in a module (module level, inside functions,
under ``TYPE_CHECKING``), plus ``importlib.import_module("...")`` with a constant name. Relative
imports are resolved, and ``from pkg import name`` points at the submodule ``pkg.name`` when
there is one (else at ``pkg``). Imports of code outside ``granflow`` are ignored.
"""
from __future__ import annotations

import ast
from collections.abc import Iterable
from pathlib import Path

import pytest

PACKAGE = "granflow"
SOURCE = Path(__file__).resolve().parents[1] / PACKAGE

# granflow.studies is a collection of independent leaves (see its docstring); each study module
# is its own unit at the sub-package granularity. They cannot be one unit: the config schema
# uses the hopper study's geometry (``geometry: {kind: hopper}``) while the chapter 4 study
# drives the config and the engine.
PER_MODULE = ("granflow.studies",)

# Where the framework core may use a study: the config key ``geometry: {kind: hopper}``.
CORE_USES_OF_STUDIES = {("granflow.config.schema", "granflow.studies.hopper")}
# The application layer, which may use studies (the ``granflow shear`` / ``verify`` commands).
APPLICATION = ("granflow.cli",)


# -- the graph ------------------------------------------------------------------------------
def modules(root: Path, package: str = PACKAGE) -> dict[str, tuple[Path, bool]]:
    """Dotted module name -> (file, is a package's ``__init__``) for every module under root."""
    out = {}
    for path in sorted(root.rglob("*.py")):
        parts = [package, *path.relative_to(root).with_suffix("").parts]
        is_pkg = parts[-1] == "__init__"
        if is_pkg:
            parts = parts[:-1]
        out[".".join(parts)] = (path, is_pkg)
    return out


def _known(name: str, known: Iterable[str]) -> str | None:
    """The longest prefix of a dotted name that is a module of the package."""
    while name and name not in known:
        name = name.rpartition(".")[0]
    return name or None


def _imported(node: ast.AST, module: str, is_pkg: bool, known: dict) -> set[str]:
    """The package's modules one import statement (or import_module call) brings in."""
    top = module.split(".")[0]
    out: set[str] = set()
    if isinstance(node, ast.Import):
        for alias in node.names:
            if alias.name.split(".")[0] == top and (m := _known(alias.name, known)):
                out.add(m)
    elif isinstance(node, ast.ImportFrom):
        if node.level:
            base = module.split(".") if is_pkg else module.split(".")[:-1]
            base = base[: len(base) - (node.level - 1)]
            full = ".".join(base + ([node.module] if node.module else []))
        else:
            full = node.module or ""
        if full.split(".")[0] != top:
            return out
        for alias in node.names:
            sub = f"{full}.{alias.name}"
            m = sub if sub in known else _known(full, known)
            if m:
                out.add(m)
    elif isinstance(node, ast.Call):
        fn = node.func
        name = fn.attr if isinstance(fn, ast.Attribute) else getattr(fn, "id", None)
        if (name == "import_module" and node.args and isinstance(node.args[0], ast.Constant)
                and isinstance(node.args[0].value, str)
                and node.args[0].value.split(".")[0] == top
                and (m := _known(node.args[0].value, known))):
            out.add(m)
    return out


def import_graph(root: Path = SOURCE, package: str = PACKAGE) -> dict[str, set[str]]:
    """Module -> the package's modules it imports (itself excluded)."""
    known = modules(root, package)
    graph = {}
    for module, (path, is_pkg) in known.items():
        tree = ast.parse(path.read_text(encoding="utf-8"), str(path))
        deps: set[str] = set()
        for node in ast.walk(tree):
            deps |= _imported(node, module, is_pkg, known)
        deps.discard(module)
        graph[module] = deps
    return graph


def unit(module: str) -> str:
    """The sub-package granularity: ``granflow.engine.slot_simulation`` -> ``granflow.engine``
    (a top-level module is its own unit; a module under PER_MODULE too)."""
    if any(module == p or module.startswith(p + ".") for p in PER_MODULE):
        return module
    return ".".join(module.split(".")[:2])


def collapse(graph: dict[str, set[str]]) -> tuple[dict[str, set[str]], dict]:
    """The graph between units, and for each unit edge one module edge that makes it."""
    out: dict[str, set[str]] = {unit(m): set() for m in graph}
    why: dict[tuple[str, str], tuple[str, str]] = {}
    for a in sorted(graph):
        for b in sorted(graph[a]):
            ua, ub = unit(a), unit(b)
            if ua != ub:
                out[ua].add(ub)
                why.setdefault((ua, ub), (a, b))
    return out, why


def cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """One cycle (a closed path ``[a, b, ..., a]``) per strongly connected component with more
    than one node, found with Tarjan's algorithm (iterative)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    comps: list[set[str]] = []
    counter = 0
    for root in sorted(graph):
        if root in index:
            continue
        work = [(root, iter(sorted(graph.get(root, ()))))]
        index[root] = low[root] = counter
        counter += 1
        stack.append(root)
        on_stack.add(root)
        while work:
            v, it = work[-1]
            w = next(it, None)
            if w is not None:
                if w not in index:
                    index[w] = low[w] = counter
                    counter += 1
                    stack.append(w)
                    on_stack.add(w)
                    work.append((w, iter(sorted(graph.get(w, ())))))
                elif w in on_stack:
                    low[v] = min(low[v], index[w])
                continue
            work.pop()
            if work:
                low[work[-1][0]] = min(low[work[-1][0]], low[v])
            if low[v] == index[v]:
                comp = set()
                while True:
                    w = stack.pop()
                    on_stack.discard(w)
                    comp.add(w)
                    if w == v:
                        break
                if len(comp) > 1:
                    comps.append(comp)
    return [_path_in(comp, graph) for comp in comps]


def _path_in(comp: set[str], graph: dict[str, set[str]]) -> list[str]:
    """A shortest cycle through the smallest node of a strongly connected component."""
    start = min(comp)
    prev: dict[str, str] = {}
    frontier = [start]
    while frontier:
        nxt = []
        for v in frontier:
            for w in sorted(graph.get(v, ())):
                if w == start:
                    path = [v]
                    while path[-1] != start:
                        path.append(prev[path[-1]])
                    return [*reversed(path), start]
                if w in comp and w not in prev:
                    prev[w] = v
                    nxt.append(w)
        frontier = nxt
    raise AssertionError(f"no cycle through {start}")  # pragma: no cover - comp is an SCC


def _describe(path: list[str], why: dict | None = None) -> str:
    text = " -> ".join(path)
    if why:
        text += "".join(f"\n      {a} -> {b}: {why[(a, b)][0]} imports {why[(a, b)][1]}"
                        for a, b in zip(path, path[1:], strict=False))
    return text


# -- the graph builder itself ---------------------------------------------------------------
def test_graph_resolves_relative_submodule_and_function_level_imports(tmp_path):
    root = tmp_path / "pkg"
    (root / "a").mkdir(parents=True)
    (root / "b").mkdir()
    (root / "__init__.py").write_text("")
    (root / "a" / "__init__.py").write_text("from . import x\n")
    (root / "a" / "x.py").write_text("from .y import f\nfrom ..b import z\nimport os\n")
    (root / "a" / "y.py").write_text("def f():\n    from pkg.b.z import g\n")
    (root / "b" / "__init__.py").write_text("")
    (root / "b" / "z.py").write_text(
        "import importlib\nimport pkg.a.y\n\ndef g():\n"
        "    from pkg.b import missing\n    importlib.import_module('pkg.b.w')\n")
    (root / "b" / "w.py").write_text("")
    g = import_graph(root, "pkg")
    assert g == {"pkg": set(), "pkg.a": {"pkg.a.x"}, "pkg.a.x": {"pkg.a.y", "pkg.b.z"},
                 "pkg.a.y": {"pkg.b.z"}, "pkg.b": set(), "pkg.b.w": set(),
                 "pkg.b.z": {"pkg.a.y", "pkg.b", "pkg.b.w"}}
    assert cycles(g) == [["pkg.a.y", "pkg.b.z", "pkg.a.y"]]
    g["pkg.b.w"] = {"pkg.a.x"}  # a longer one: x -> z -> w -> x (through y as well)
    (c,) = cycles(g)
    assert c[0] == c[-1] == "pkg.a.x" and len(c) == 4
    assert all(b in g[a] for a, b in zip(c, c[1:], strict=False))
    units, why = collapse({"pkg.a.x": {"pkg.b.z"}, "pkg.b.z": {"pkg.a.y"}, "pkg.a.y": set()})
    assert cycles(units) == [["pkg.a", "pkg.b", "pkg.a"]]
    assert why[("pkg.b", "pkg.a")] == ("pkg.b.z", "pkg.a.y")


def test_graph_sees_the_package():
    g = import_graph()
    assert {"granflow.engine.slot_simulation", "granflow.config.schema", "granflow.studies.shear"} <= set(g)
    assert "granflow.plugin_api.registry" in g["granflow.config.schema"]
    assert "granflow.testing.checks_contract" in g["granflow.testing.runner"]  # function level


# -- the rules ------------------------------------------------------------------------------
def test_no_import_cycle_between_modules():
    found = cycles(import_graph())
    assert not found, "import cycles between granflow modules:\n" + "\n".join(
        "  " + _describe(c) for c in found)


def test_no_import_cycle_between_subpackages():
    units, why = collapse(import_graph())
    found = cycles(units)
    assert not found, "import cycles between granflow sub-packages:\n" + "\n".join(
        "  " + _describe(c, why) for c in found)


@pytest.mark.parametrize("forbidden", ["granflow.io", "granflow.analysis"])
def test_engine_imports_neither_io_nor_analysis(forbidden):
    bad = sorted((a, b) for a, deps in import_graph().items() if unit(a) == "granflow.engine"
                 for b in deps if unit(b) == forbidden)
    assert not bad, f"granflow.engine must not import {forbidden}:\n" + "\n".join(
        f"  {a} imports {b}" for a, b in bad)


def test_framework_core_does_not_build_on_studies():
    bad = sorted((a, b) for a, deps in import_graph().items()
                 if not a.startswith(("granflow.studies", *APPLICATION))
                 for b in deps if b.startswith("granflow.studies")
                 and (a, b) not in CORE_USES_OF_STUDIES)
    assert not bad, "only studies and the CLI may import granflow.studies:\n" + "\n".join(
        f"  {a} imports {b}" for a, b in bad)
