"""The on-disk cache of generated kernel modules (engine/fuse.py writes the fused cycles there).

``cache_dir`` is ``$GRANFLOW_CACHE_DIR/kernels`` (default ``~/.cache/granflow/kernels``);
``import_generated`` writes a generated module there and imports it, registered in
``sys.modules`` before it runs (numba's cache needs that); ``package_sources`` lists the files
whose contents a fused module's name hashes; ``sanitise_engine_cache`` flushes numba's own cache
of the engine-wide functions when any engine file has changed.
"""
from __future__ import annotations

import hashlib
import importlib.util
import os
import sys
from pathlib import Path

_ENGINE_DIRS = ("engine", "laws")


def cache_dir() -> Path:
    root = os.environ.get("GRANFLOW_CACHE_DIR") or os.path.join(
        os.path.expanduser("~"), ".cache", "granflow")
    path = Path(root) / "kernels"
    path.mkdir(parents=True, exist_ok=True)
    return path


def package_sources(module_name: str) -> list[Path]:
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


def _engine_files() -> list[Path]:
    gf = Path(__file__).resolve().parent.parent
    return [p for d in _ENGINE_DIRS for p in sorted((gf / d).rglob("*.py"))]


def sanitise_engine_cache() -> None:
    """The engine's fixed functions (neighbour rebuild, energy pass, step loop, wall geometry) use
    numba's own cache, which only notices edits to their own file. When any engine file has
    changed since the last kernel build, their cache entries are flushed, so no stale machine
    code survives an edit of a helper module (layout constants, geometry)."""
    h = hashlib.sha256()
    for p in _engine_files():
        h.update(p.name.encode())
        h.update(p.read_bytes())
    digest = h.hexdigest()
    from granflow.engine import frame, loop, mesh_merge, step, verlet, wall_bins, walls

    cached = (verlet.rebuild, step.energy_pass, step.remove_walls, walls.wall_normal,
              walls.image_point, walls.translate, walls.closest_on_triangle,
              mesh_merge.block_end, mesh_merge.merge_triangle_contacts,
              wall_bins.wall_box, wall_bins.find_wall_pairs_binned, frame.tangent_basis,
              frame.kinematics, frame.slot_torque, loop.run_chunk, loop.n_chunks, loop.threaded,
              loop.pair_blocks, loop.wall_blocks, loop.particle_blocks, loop.pair_phase,
              loop.wall_phase, loop.particle_phase)
    stamp = Path(cached[0]._cache.cache_path) / "granflow-engine-sources.sha256"
    if stamp.exists() and stamp.read_text() == digest:
        return
    for fn in cached:
        fn._cache.flush()
    stamp.parent.mkdir(parents=True, exist_ok=True)
    stamp.write_text(digest)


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
