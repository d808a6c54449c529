"""``granflow new-plugin NAME [--dir DIR]``: write a separately installable contact-model
package (its own pyproject with the ``granflow`` entry point, a working linear law to edit,
conformance tests, an example config and a README).

NAME is the contact model's ``kind`` (letters, digits, '_'); the distribution is called
``granflow-<name>`` and the import package ``granflow_<name>``. Then::

    pip install -e DIR/granflow-<name>
    granflow check-plugin granflow-<name>
"""
from __future__ import annotations

import re
import sys
from pathlib import Path

FILES = {
    "pyproject.toml": '''\
[build-system]
requires = ["setuptools>=77", "wheel"]
build-backend = "setuptools.build_meta"

[project]
name = "{dist}"
version = "0.1.0"
description = "A granflow contact model: {name}"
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
''',
    "src/{pkg}/__init__.py": '''\
"""{dist}: publishes the ``{name}`` contact model to granflow."""
from granflow.plugin_api import hookimpl

__version__ = "0.1.0"


@hookimpl
def granflow_contact_models():
    from {pkg}.model import {cls}

    return [{cls}]
''',
    "src/{pkg}/model.py": '''\
"""The ``{name}`` contact law (edit me): a linear spring with a Coulomb slider.

    fn = kn * delta  (delta > 0; 0 otherwise),   Delta fs = -ks * vt * dt,  |fs| <= mu * fn

delta: overlap (m), vt: tangential contact velocity (m/s); kn, ks: contact stiffnesses (N/m),
the particles' springs in series. Document your law, its units and its source here: this text
is what `granflow plugins` and the conformance report show.
"""
from __future__ import annotations

from typing import Literal

import numpy as np
from numba import njit
from pydantic import BaseModel, ConfigDict, Field

from granflow.laws.mixing import series
from granflow.laws.shear_spring import incremental_coulomb
from granflow.plugin_api import ContactModel, ContactModelParams, HistoryField

KN, KS = range(2)  # positions in the coefficient vector made by pack()


class {cls}Material(BaseModel):
    """Per-material parameters (beside granflow's own density and friction)."""

    model_config = ConfigDict(extra="forbid", frozen=True)
    kn: float = Field(gt=0, description="particle normal stiffness", json_schema_extra={{"unit": "N/m"}})
    ks: float = Field(ge=0, description="particle shear stiffness", json_schema_extra={{"unit": "N/m"}})


class {cls}Params(ContactModelParams):
    """Model-wide options of the contact_model section."""

    kind: Literal["{name}"] = "{name}"


@njit
def normal_force(delta, ddelta, r_eff, m_eff, c, h):
    kn = c[KN]
    fn = kn * delta if delta > 0.0 else 0.0
    return fn, kn, c[KS], fn, 0.5 * fn * fn / kn


@njit
def tangential_force(vt, dt, ks, mu, fn_friction, fn_damp, ft_damp, c, h):
    return incremental_coulomb(vt, dt, ks, mu, fn_friction, ft_damp, h, 0, False)


class {cls}(ContactModel):
    """Linear spring and Coulomb slider (the template law: replace it with yours)."""

    name = "{name}"
    Params = {cls}Params
    MaterialParams = {cls}Material
    history = (HistoryField("fs", "shear spring force along the tangent", "N", kind="tangential"),)
    elastic = True  # conserves energy without damping (checked by the suite)
    normal_force = normal_force
    tangential_force = tangential_force
    # parameter sets the conformance suite runs the model with (two different materials)
    examples = ({{"materials": [{{"kn": 1e6, "ks": 1e6}}, {{"kn": 2e6, "ks": 1.5e6}}]}},)

    @classmethod
    def pack(cls, params, mat_i, mat_j, wall):
        return np.array([series(mat_i.kn, mat_j.kn), series(mat_i.ks, mat_j.ks)])

    @classmethod
    def particle_stiffness(cls, material):
        return max(material.kn, material.ks)

    @classmethod
    def linear_stiffness(cls, coeff):
        return float(coeff[KN]), float(coeff[KS])
''',
    "tests/test_conformance.py": '''\
"""The model passes granflow's conformance suite (one test per law: pytest -k C6)."""
from granflow.testing import ContactModelConformance

from {pkg}.model import {cls}


class Test{cls}(ContactModelConformance):
    plugin = {cls}
    # expected_failures = {{"C12_analytic_properties": "why this law knowingly fails it"}}
''',
    "examples/collision.yaml": '''\
title: head-on collision with the {name} contact model
materials:
  grain: {{density: 2500.0, friction: 0.4, kn: 1.0e6, ks: 1.0e6}}
particles:
  - {{x: -0.0101, y: 0.0, radius: 0.01, material: grain, vx: 0.5}}
  - {{x: 0.0101, y: 0.0, radius: 0.01, material: grain, vx: -0.5}}
contact_model: {{kind: {name}}}
integration: {{dt: auto, safety: 0.05, duration: 6.0e-4}}
diagnostics:
  - {{kind: energy, every_steps: 10}}
''',
    "README.md": '''\
# {dist}

A granflow contact model, `{name}`, packaged on its own.

```bash
pip install -e .                      # granflow finds it through [project.entry-points.granflow]
granflow plugins --kind contact_model # lists {name}
granflow check-plugin {dist}          # the conformance suite, readable report
granflow run examples/collision.yaml  # an experiment with it
pytest                                # the same suite as tests (pytest -k C6 for one law)
```
''',
}


def add_parser(sub) -> None:
    p = sub.add_parser("new-plugin", help="write a new contact-model plugin package",
                       description=__doc__.split("\n\n", 1)[1])
    p.add_argument("name", help="the contact model's kind, e.g. my_law")
    p.add_argument("--dir", default=".", help="folder to create granflow-<name>/ in (default: .)")
    p.add_argument("--force", action="store_true", help="overwrite an existing folder's files")
    p.set_defaults(func=main)


def scaffold(name: str, where: str | Path = ".", force: bool = False) -> Path:
    if not re.fullmatch(r"[a-z][a-z0-9_]*", name):
        raise ValueError(f"'{name}': use lower-case letters, digits and '_', starting with a "
                         "letter")
    dist = f"granflow-{name.replace('_', '-')}"
    pkg = f"granflow_{name}"
    cls = "".join(part.title() for part in name.split("_"))
    root = Path(where) / dist
    if root.exists() and any(root.iterdir()) and not force:
        raise FileExistsError(f"{root} exists and is not empty (use --force to overwrite)")
    for rel, text in FILES.items():
        path = root / rel.format(pkg=pkg)
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text.format(name=name, dist=dist, pkg=pkg, cls=cls))
    return root


def main(args) -> int:
    try:
        root = scaffold(args.name, args.dir, args.force)
    except (ValueError, FileExistsError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    print(f"wrote {root}/")
    for rel in FILES:
        print(f"  {rel.format(pkg=f'granflow_{args.name}')}")
    dist = root.name
    print(f"next:\n  pip install -e {root}\n  granflow check-plugin {dist}\n"
          f"  granflow run {root}/examples/collision.yaml")
    return 0
