"""``granflow new-plugin NAME [--dir DIR] [--slot SLOT]``: write a separately installable
contact sub-model package (its own pyproject with the ``granflow`` entry point, a working
linear law to edit, conformance tests, a 2D and a 3D example config and a README).

NAME is the law's ``kind`` (letters, digits, '_'); the distribution is called
``granflow-<name>`` and the import package ``granflow_<name>``. The package holds a sub-model
for one contact slot (``--slot``, default ``normal``), published by ``granflow_submodels``
and written against the ABI of ``granflow.abi``: one source for 2D and 3D. Sub-model slots
are the only kind of contact law granflow runs (the whole-law engine is retired). Then::

    pip install -e DIR/granflow-<name>
    granflow check-plugin normal.<name>
"""
from __future__ import annotations

import re
from pathlib import Path

from granflow.abi import ABI_VERSION, SLOTS
from granflow.cli import verbosity

PYPROJECT = '''\
[build-system]
requires = ["setuptools>=77", "wheel"]
build-backend = "setuptools.build_meta"

[project]
name = "{dist}"
version = "0.1.0"
description = "A granflow {slot} sub-model: {name}"
readme = "README.md"
requires-python = ">=3.11"
dependencies = ["granflow>=0.1"]

[project.optional-dependencies]
test = ["granflow[testing]", "pytest>=8", "hypothesis>=6.90"]

# granflow discovers the plugin through this entry point
[project.entry-points.granflow]
{name} = "{pkg}"

[tool.setuptools.packages.find]
where = ["src"]

[tool.pytest.ini_options]
testpaths = ["tests"]
'''

SLOT_FILES = {
    "normal": {
        "pyproject.toml": PYPROJECT.replace("{slot}", "normal"),
        "src/{pkg}/__init__.py": '''\
"""{dist}: publishes the ``{name}`` normal sub-model to granflow."""
from granflow.plugin_api import hookimpl

__version__ = "0.1.0"


@hookimpl
def granflow_submodels():
    from {pkg}.model import {cls}

    return [{cls}]
''',
        "src/{pkg}/model.py": '''\
"""The ``{name}`` normal sub-model (edit me): a linear normal spring.

    f_n = k_n delta  (delta > 0; 0 otherwise),   k_n = k_i k_j / (k_i + k_j)

delta: overlap (m); k_n: the contact stiffness, the particles' springs ``kn`` (N/m) in series
(ball-wall: the ball's and the wall material's). Stored energy f_n^2 / (2 k_n) (J). The kernel
works in the contact frame (granflow.abi), so this one source runs in 2D and in 3D. Document
your law, its units and its source here: this text is what `granflow plugins` and the
conformance report show.
"""
from __future__ import annotations

import math
from typing import Literal

import numpy as np
from numba import njit
from pydantic import BaseModel, ConfigDict, Field

from granflow.abi import G_DELTA, O_FN, O_KN, O_U
from granflow.laws.mixing import series
from granflow.plugin_api import FiniteFloat, PluginParams, SubModel

KN = 0  # position in the coefficient vector made by pack()


class {cls}Material(BaseModel):
    """Per-material parameters (beside granflow's own density and friction)."""

    model_config = ConfigDict(extra="forbid", frozen=True)
    # FiniteFloat: a finite number; true/false, text, inf and nan are config errors
    kn: FiniteFloat = Field(gt=0, description="particle normal stiffness",
                            json_schema_extra={{"unit": "N/m"}})


class {cls}Params(PluginParams):
    """Model-wide options of the contact.normal section."""

    kind: Literal["{name}"] = "{name}"


@njit
def kernel(g, c, h, out):
    d = g[G_DELTA]
    kn = c[KN]
    out[O_KN] = kn  # dF_n/d(delta): what damping and rolling slots read
    if d > 0.0:
        fn = kn * d
        out[O_FN] = fn
        out[O_U] += 0.5 * fn * fn / kn


class {cls}(SubModel):
    """Linear normal spring, the particles' springs in series (the template law: replace it)."""

    slot = "normal"
    name = "{name}"
    abi_version = {abi}  # the granflow.abi.ABI_VERSION this kernel was written against
    Params = {cls}Params
    MaterialParams = {cls}Material
    kernel = kernel
    flags = frozenset({{"elastic"}})  # conserves energy by itself
    # parameter sets the conformance suite runs the sub-model with (two different materials)
    examples = ({{"materials": [{{"kn": 1e6}}, {{"kn": 2e6}}]}},)

    @classmethod
    def pack(cls, params, mat_i, mat_j, wall):
        return np.array([series(mat_i.kn, mat_j.kn)])

    @classmethod
    def timestep_hint(cls, coeff, m_eff, r_eff):
        # t_c / 10 of the undamped pair: `dt: auto` runs at `safety` times the smallest hint;
        # a coarser step lets the integration error create energy (checks S8, S9)
        return 0.1 * math.pi * math.sqrt(m_eff / coeff[KN])
''',
        "tests/test_conformance.py": '''\
"""The sub-model passes granflow's conformance suite (one test per check: pytest -k S9) and
its example configs run, in 3D and in 2D, with their checks passing."""
from pathlib import Path

import pytest

from granflow.testing import PluginConformance

from {pkg}.model import {cls}

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"


class Test{cls}(PluginConformance):
    plugin = {cls}
    # expected_failures = {{"S9_engine_3d": "why this law knowingly fails it"}}


def test_found_through_the_entry_point():
    from granflow.plugin_api.registry import discover

    assert discover().get("submodel", "normal.{name}") is {cls}


@pytest.mark.parametrize("config", ["collision3d.yaml", "collision2d.yaml"])
def test_example_runs_and_its_checks_pass(config):
    from granflow.config import load_config
    from granflow.experiment import run_experiment

    res = run_experiment(load_config(EXAMPLES / config), None, echo=lambda *a: None,
                         progress=False)
    assert res.checks and res.passed, [c.detail for c in res.checks]
''',
        "examples/collision3d.yaml": '''\
# Two spheres meet head-on in 3D; the {name} spring is elastic, so they come apart at their
# approach speed. Run: granflow run examples/collision3d.yaml
title: head-on collision with the {name} normal sub-model, 3D
dimension: 3
materials:
  bead: {{density: 2500, friction: 0.3, kn: 2.0e6, kt: 2.0e6}}
contact:
  normal: {{kind: {name}}}
  tangential: {{kind: linear_history}}
  lever_arm: contact_point  # LAMMPS' lever; the conformance suite's collisions use it too
particles:
  - {{x: -0.0102, y: 0, z: 0, radius: 0.01, material: bead, vx: 0.2}}
  - {{x: 0.0102, y: 0, z: 0, radius: 0.01, material: bead, vx: -0.2}}
gravity: [0, 0, 0]
integration: {{dt: 2.0e-7, duration: 2.0e-3}}
checks:
  - label: speed after the collision equals the approach speed (elastic law)
    measured: final.particle.1.vx
    expected: "0.2"
    rtol: 1.0e-3
''',
        "examples/collision2d.yaml": '''\
# The same collision in 2D (disks in the x-y plane), with the same plugin source.
# Run: granflow run examples/collision2d.yaml
title: head-on collision with the {name} normal sub-model, 2D
dimension: 2
materials:
  bead: {{density: 2500, friction: 0.3, kn: 2.0e6, kt: 2.0e6}}
contact:
  normal: {{kind: {name}}}
  tangential: {{kind: linear_history}}
  lever_arm: contact_point  # LAMMPS' lever; the conformance suite's collisions use it too
particles:
  - {{x: -0.0102, y: 0, radius: 0.01, material: bead, vx: 0.2}}
  - {{x: 0.0102, y: 0, radius: 0.01, material: bead, vx: -0.2}}
gravity: [0, 0]
integration: {{dt: 2.0e-7, duration: 2.0e-3}}
checks:
  - label: speed after the collision equals the approach speed (elastic law)
    measured: final.particle.1.vx
    expected: "0.2"
    rtol: 1.0e-3
''',
        "README.md": '''\
# {dist}

A granflow normal sub-model (contact slot), `{name}`, packaged on its own: one source that
runs in 2D and in 3D beside any damping, tangential, rolling or twisting sub-model.

```bash
pip install -e .                          # granflow finds it through [project.entry-points.granflow]
granflow check-plugin normal.{name}       # the conformance suite, readable report
granflow run examples/collision3d.yaml    # the same collision in 3D ...
granflow run examples/collision2d.yaml    # ... and in 2D
python -m pytest                          # the same suite as tests, plus the examples
```

Use it in a config as `contact: {{normal: {{kind: {name}}}, tangential: {{kind: linear_history}}}}`
with the material key `kn` (N/m).
''',
    },
}
"""Files written for ``--slot SLOT``, per supported slot."""


def add_parser(sub) -> None:
    p = sub.add_parser("new-plugin", help="write a new contact-law plugin package",
                       description=__doc__.split("\n\n", 1)[1])
    p.add_argument("name", help="the law's kind, e.g. my_law")
    p.add_argument("--dir", default=".", help="folder to create granflow-<name>/ in (default: .)")
    p.add_argument("--force", action="store_true", help="overwrite an existing folder's files")
    p.add_argument("--slot", default="normal", metavar="SLOT",
                   help="the contact slot the sub-model fills (default: normal; supported: "
                   f"{', '.join(SLOT_FILES)})")
    p.set_defaults(func=main)


def _files(slot: str) -> dict[str, str]:
    if slot not in SLOT_FILES:
        allowed = ", ".join(SLOT_FILES)
        why = (f"scaffolding a {slot} sub-model is not supported yet" if slot in SLOTS else
               f"not a contact slot (the slots are {', '.join(SLOTS)})")
        raise ValueError(f"--slot {slot!r}: {why}; allowed: {allowed}")
    return SLOT_FILES[slot]


def installed_clash(name: str, slot: str = "normal") -> str | None:
    """Why ``name`` would clash with what is installed, or None: a short-form contact model
    (``contact_model: {kind: NAME}``) or a sub-model of ``slot`` of that name, or a package
    ``granflow-<name>`` or an entry point ``<name>`` in the ``granflow`` group (the new
    package's own names)."""
    import importlib.metadata

    from granflow.plugin_api.registry import ENTRY_POINT_GROUP, get_registry

    reg = get_registry()
    taken = [f"an installed {what} has this name ({reg.origin.get(reg.plugins[kind][key], '?')})"
             for kind, key, what in (("contact_model", name, "contact model"),
                                     ("submodel", f"{slot}.{name}", f"{slot} sub-model"))
             if key in reg.plugins[kind]]
    if taken:
        return "; ".join(taken)
    dist = f"granflow-{name.replace('_', '-')}"
    try:
        importlib.metadata.distribution(dist)
        return f"a package '{dist}' is installed"
    except importlib.metadata.PackageNotFoundError:
        pass
    if any(ep.name == name for ep in importlib.metadata.entry_points(group=ENTRY_POINT_GROUP)):
        return f"an installed package has the entry point '{name}' in the granflow group"
    return None


def scaffold(name: str, where: str | Path = ".", force: bool = False,
             slot: str = "normal") -> Path:
    if not re.fullmatch(r"[a-z][a-z0-9_]*", name):
        raise ValueError(f"'{name}': use lower-case letters, digits and '_', starting with a "
                         "letter")
    files = _files(slot)
    clash = installed_clash(name, slot)
    if clash:
        raise ValueError(f"'{name}': {clash}; choose another name")
    dist = f"granflow-{name.replace('_', '-')}"
    pkg = f"granflow_{name}"
    cls = "".join(part.title() for part in name.split("_"))
    root = Path(where) / dist
    if root.exists() and any(root.iterdir()) and not force:
        raise FileExistsError(f"{root} exists and is not empty (use --force to overwrite)")
    for rel, text in files.items():
        path = root / rel.format(pkg=pkg)
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text.format(name=name, dist=dist, pkg=pkg, cls=cls, abi=ABI_VERSION))
    return root


def main(args) -> int:
    slot = getattr(args, "slot", "normal")
    try:
        root = scaffold(args.name, args.dir, args.force, slot)
    except (ValueError, FileExistsError) as exc:
        return verbosity.fail(args, f"error: {exc}")
    print(f"wrote {root}/")
    for rel in _files(slot):
        print(f"  {rel.format(pkg=f'granflow_{args.name}')}")
    print(f"next:\n  pip install -e {root}\n  granflow check-plugin {slot}.{args.name}\n"
          f"  granflow run {root}/examples/collision3d.yaml\n"
          f"  granflow run {root}/examples/collision2d.yaml")
    return 0
