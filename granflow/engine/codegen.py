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
import importlib.util
import os
import sys
import textwrap
from dataclasses import dataclass
from pathlib import Path

import numba

from granflow.engine import kernel_template

_ENGINE_DIRS = ("engine", "laws")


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


def cache_dir() -> Path:
    root = os.environ.get("GRANFLOW_CACHE_DIR") or os.path.join(
        os.path.expanduser("~"), ".cache", "granflow")
    path = Path(root) / "kernels"
    path.mkdir(parents=True, exist_ok=True)
    return path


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


def _package_sources(module_name: str) -> list[Path]:
    top = module_name.split(".")[0]
    spec = importlib.util.find_spec(top)
    if spec is None or not spec.origin:
        return []
    origin = Path(spec.origin)
    if origin.name != "__init__.py":
        return [origin]
    root = origin.parent
    return sorted(p for p in root.rglob("*.py") if _in_package(p, root))


def _in_package(path: Path, root: Path) -> bool:
    """True for the package's own modules: every folder from ``root`` down to the file has an
    ``__init__.py`` (so examples or data folders inside the package tree don't count)."""
    d = path.parent
    while (d / "__init__.py").exists():
        if d == root:
            return True
        d = d.parent
    return False


def cache_key(sel: Selection, source: str) -> str:
    h = hashlib.sha256()
    h.update(source.encode())
    h.update(f"numba {numba.__version__} python {sys.version}".encode())
    files = _engine_files()
    modules = {sel.contact_model.__module__}
    modules.update(c.__module__ for c in sel.dashpots + sel.particle_dampings + sel.wall_drivers)
    for m in sorted(modules):
        files += _package_sources(m)
    for p in sorted(set(files)):
        h.update(str(p.name).encode())
        h.update(p.read_bytes())
    return h.hexdigest()[:20]


def _engine_files() -> list[Path]:
    gf = Path(__file__).resolve().parent.parent
    return [p for d in _ENGINE_DIRS for p in sorted((gf / d).rglob("*.py"))]


def sanitise_engine_cache() -> None:
    """The engine's big fixed functions (neighbour rebuild, CSR index, energy pass) use
    numba's own cache, which only notices edits to their own file. When any engine file has
    changed since the last kernel build, their cache entries are flushed, so no stale machine
    code survives an edit of a helper module (layout constants, geometry)."""
    h = hashlib.sha256()
    for p in _engine_files():
        h.update(p.name.encode())
        h.update(p.read_bytes())
    digest = h.hexdigest()
    from granflow.engine import energy, frame, loop, mesh_merge, neighbours, step, verlet, walls

    cached = (neighbours.rebuild, neighbours.build_csr, energy.energy_pass, verlet.rebuild,
              step.energy_pass, step.remove_walls, walls.wall_normal, walls.image_point,
              walls.translate, walls.closest_on_triangle, mesh_merge.block_end,
              mesh_merge.merge_triangle_contacts, frame.tangent_basis, frame.kinematics, frame.slot_torque,
              loop.run_chunk, loop.n_chunks, loop.blocks, loop.pair_blocks, loop.wall_blocks,
              loop.particle_blocks,
              loop.pair_phase, loop.wall_phase, loop.particle_phase)
    stamp = Path(cached[0]._cache.cache_path) / "granflow-engine-sources.sha256"
    if stamp.exists() and stamp.read_text() == digest:
        return
    for fn in cached:
        fn._cache.flush()
    stamp.parent.mkdir(parents=True, exist_ok=True)
    stamp.write_text(digest)


def kernel_module(sel: Selection):
    """Import (rendering if needed) the fused kernel module for a selection."""
    sanitise_engine_cache()
    source = render(sel)
    return import_generated(f"granflow_fused_{cache_key(sel, source)}", source)


def import_generated(name: str, source: str):
    """Write ``source`` as ``<cache>/<name>.py`` (atomically, if absent or different) and
    import it, registered in ``sys.modules`` before it runs (numba's cache needs that)."""
    if name in sys.modules:
        return sys.modules[name]
    path = cache_dir() / f"{name}.py"
    if not path.exists() or path.read_text() != source:
        tmp = path.with_suffix(f".tmp{os.getpid()}")
        tmp.write_text(source)
        os.replace(tmp, path)
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return module
