"""Fuse one plugin combination into a single numba kernel module, cached on disk.

For a selection (contact model, dashpots, particle dampings, wall drivers, engine capabilities)
``kernel_module`` renders ``kernel_template.TEMPLATE`` into ``fused_<hash>.py`` under the cache
directory, imports it (registered in ``sys.modules`` before first use, which numba's cache
needs) and returns the module. Plugin functions are imported by module and name, so the calls
are direct and inlined by LLVM (no closures, no function pointers). The hash covers the
template, the engine and every plugin package's sources plus the numba and Python versions, so
an edited plugin never runs stale machine code. ``GRANFLOW_CACHE_DIR`` overrides the cache
location (default: ``~/.cache/granflow``).
"""
from __future__ import annotations

import hashlib
import sys
import textwrap
from dataclasses import dataclass

import numba

from granflow.engine import kernel_template
from granflow.engine.kernel_cache import (
    _engine_files,
    import_generated,
    package_sources,
    sanitise_engine_cache,
)


@dataclass(frozen=True)
class Selection:
    """The plugin classes a kernel is specialised for (order matters for dashpots)."""

    contact_model: type
    dashpots: tuple[type, ...] = ()
    particle_dampings: tuple[type, ...] = ()
    wall_drivers: tuple[type, ...] = ()
    energy: bool = False
    events: bool = False
    rolling: bool = False

    def describe(self) -> str:
        parts = [f"contact_model.{self.contact_model.name}"]
        parts += [f"damping.{d.name}" for d in self.dashpots + self.particle_dampings]
        parts += [f"wall_driver.{d.name}" for d in self.wall_drivers]
        caps = [c for c, on in (("energy", self.energy), ("events", self.events),
                                ("rolling resistance", self.rolling)) if on]
        return " + ".join(parts) + (f" [{', '.join(caps)}]" if caps else "")


def _import_line(fn, alias: str) -> str:
    module = fn.py_func.__module__ if hasattr(fn, "py_func") else fn.__module__
    return f"from {module} import {fn.__name__} as {alias}"


def render(sel: Selection) -> str:
    """The kernel module's source for a selection."""
    cm = sel.contact_model
    imports = [_import_line(cm.normal_force, "cm_normal"),
               _import_line(cm.tangential_force, "cm_tangential")]
    dash = []
    for k, d in enumerate(sel.dashpots):
        imports.append(_import_line(d.dashpot, f"dashpot_{k}"))
        dash.append(f"a, b = dashpot_{k}(fn + fn_d, ddelta, vt, kn, ks, m_eff, dpc[{k}])\n"
                    "fn_d += a\nft_d += b")
    pdamp = []
    for k, d in enumerate(sel.particle_dampings):
        imports.append(_import_line(d.damp, f"pdamp_{k}"))
        pdamp.append(f"fd += pdamp_{k}(f, v, pdc[{k}])")
    drivers = []
    for k, d in enumerate(sel.wall_drivers):
        imports.append(_import_line(d.velocity, f"driver_{k}"))
        args = "t, drvc[row], fb" if getattr(d, "feedback", False) else "t, drvc[row]"
        # a driver returns (vx, vy) or (vx, vy, vz); this 2D engine takes the first two
        drivers.append(f"if kind == {k}:\n    v = driver_{k}({args})\n    vx = v[0]\n    vy = v[1]")
    indent = "    "
    def block(lines):
        return textwrap.indent("\n".join(lines) or "pass", indent)
    return kernel_template.TEMPLATE.format(
        description=sel.describe(), imports="\n".join(imports), energy=sel.energy,
        events=sel.events, parallel=not sel.events, loop="range" if sel.events else "prange",
        rolling=sel.rolling, rolling_column=len(cm.history),
        dashpot_calls=block(dash), particle_damping_calls=block(pdamp),
        driver_calls=block(drivers))


def cache_key(sel: Selection, source: str) -> str:
    h = hashlib.sha256()
    h.update(source.encode())
    h.update(f"numba {numba.__version__} python {sys.version}".encode())
    files = _engine_files()
    modules = {sel.contact_model.__module__}
    modules.update(c.__module__ for c in sel.dashpots + sel.particle_dampings + sel.wall_drivers)
    for m in sorted(modules):
        files += package_sources(m)
    for p in sorted(set(files)):
        h.update(str(p.name).encode())
        h.update(p.read_bytes())
    return h.hexdigest()[:20]


def kernel_module(sel: Selection):
    """Import (rendering if needed) the fused kernel module for a selection."""
    sanitise_engine_cache()
    source = render(sel)
    return import_generated(f"granflow_fused_{cache_key(sel, source)}", source)
