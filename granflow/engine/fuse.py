"""Fuse a slot selection into a cycle module, cached on disk (see engine/cycle.py).

The fused module is ``engine/cycle.py`` with its *selection block* replaced: imports of the
chosen sub-model kernels under the names the cycle calls, and the compile-time flags. Its file
name hashes the rendered source, the engine's and every plugin package's sources, and the
numba and Python versions, so an edited plugin never runs stale machine code; the module is
registered in ``sys.modules`` before first use (numba's cache needs it). Nothing else is
generated. ``GRANFLOW_CACHE_DIR`` moves the cache (default ``~/.cache/granflow``).
"""
from __future__ import annotations

import hashlib
import sys
from dataclasses import dataclass, field
from pathlib import Path

import numba

from granflow.abi import SLOTS
from granflow.engine import fnptr, loop
from granflow.engine.kernel_cache import import_generated, package_sources, sanitise_engine_cache

BEGIN = "# >>> selection"
END = "# <<< selection"
_NONE = "granflow.engine.slot_none"
MAX_DRIVERS = 4  # wall-driver kinds in one fused cycle (config: MAX_SLOT_DRIVERS)


@dataclass(frozen=True)
class SlotSelection:
    """What one fused cycle is specialised for."""

    dim: int
    submodels: dict = field(default_factory=dict)  # slot -> SubModel class (composites repeat)
    particle_dampings: tuple = ()                   # legacy particle-scope DampingScheme classes
    wall_drivers: tuple = ()                        # WallDriver classes (places 0..MAX_DRIVERS-1)
    energy: bool = False
    ranged: bool = False                            # a slot acts beyond touch (interaction range)
    need_a: bool = False
    normal_sets_fncrit: bool = False
    fncrit_total: bool = True
    fncrit_positive: bool = False                   # with fncrit_total: max(F, 0), not |F|
    lever_contact_point: bool = False
    sink: bool = False
    wall_events: bool = False
    events: bool = False                            # contact events recorded (serial)
    forces: bool = False                            # each contact's force stored (Pairs.cf)
    coef_offsets: tuple = ()                        # (start, stop) per slot, SLOTS order
    hist_offsets: tuple = ()
    parallel: bool = True

    def describe(self) -> str:
        parts = [f"{s}.{self.submodels[s].name}" for s in SLOTS if s in self.submodels]
        parts += [f"particle_damping.{d.name}" for d in self.particle_dampings]
        parts += [f"wall_driver.{d.name}" for d in self.wall_drivers]
        flags = [n for n, on in (("energy", self.energy), ("sink", self.sink),
                                 ("wall events", self.wall_events),
                                 ("contact events", self.events),
                                 ("contact forces", self.forces),
                                 ("contact-point lever", self.lever_contact_point)) if on]
        return f"{self.dim}D " + " + ".join(parts) + (f" [{', '.join(flags)}]" if flags else "")


def pair_force_width(sel: SlotSelection) -> int:
    """Columns of ``pairs.pf`` the fused cycle of ``sel`` uses (cycle.py: NPF): none on one
    thread (pass 1 adds the forces directly); else the force on i (D), n x F_t (R), the slot
    torque (R) with a rolling or twisting slot, half the overlap with the contact-point lever."""
    if not sel.parallel:
        return 0
    nr = 1 if sel.dim == 2 else 3
    rolls = "rolling" in sel.submodels or "twisting" in sel.submodels
    return sel.dim + nr * (2 if rolls else 1) + (1 if sel.lever_contact_point else 0)


def _module_of(fn) -> str:
    return fn.py_func.__module__ if hasattr(fn, "py_func") else fn.__module__


def selection_block(sel: SlotSelection) -> str:
    lines = [BEGIN + ": written by granflow.engine.fuse for " + sel.describe()]
    called: set[type] = set()
    for slot in SLOTS:
        cls = sel.submodels.get(slot)
        if cls is None or cls in called and slot != cls.slots()[0]:
            # an empty slot, or a composite's later slot (its kernel ran at the first one)
            lines.append(f"from {_NONE} import kernel as {slot}_kernel")
            continue
        called.add(cls)
        lines.append(f"from {_module_of(cls.kernel)} import {cls.kernel.__name__} as {slot}_kernel")
    if len(sel.particle_dampings) > 2:
        raise ValueError("at most two particle-damping schemes can be combined")
    for k in range(2):
        if k < len(sel.particle_dampings):
            fn = sel.particle_dampings[k].damp
            lines.append(f"from {_module_of(fn)} import {fn.__name__} as pdamp_{k}")
        else:
            lines.append(f"from {_NONE} import particle_damping as pdamp_{k}")
    if len(sel.wall_drivers) > MAX_DRIVERS:
        raise ValueError(f"at most {MAX_DRIVERS} wall-driver kinds can be combined")
    for k in range(MAX_DRIVERS):
        if k < len(sel.wall_drivers):
            fn = sel.wall_drivers[k].velocity
            lines.append(f"from {_module_of(fn)} import {fn.__name__} as driver_{k}")
        else:
            lines.append(f"from {_NONE} import driver as driver_{k}")
    nr = 1 if sel.dim == 2 else 3
    flags = {
        "DIM": sel.dim, "NR": nr, "ENERGY": sel.energy, "RANGED": sel.ranged,
        "ROLLING": "rolling" in sel.submodels, "TWISTING": "twisting" in sel.submodels,
        "NEED_A": sel.need_a, "NORMAL_SETS_FNCRIT": sel.normal_sets_fncrit,
        "FNCRIT_TOTAL": sel.fncrit_total, "FNCRIT_POSITIVE": sel.fncrit_positive,
        "LEVER_CONTACT_POINT": sel.lever_contact_point,
        "SINK": sel.sink, "WALL_EVENTS": sel.wall_events, "EVENTS": sel.events,
        "FORCES": sel.forces,
        "N_PDAMP": len(sel.particle_dampings), "N_DRIVERS": len(sel.wall_drivers),
        **{f"FEEDBACK_{k}": k < len(sel.wall_drivers)
           and bool(getattr(sel.wall_drivers[k], "feedback", False)) for k in range(MAX_DRIVERS)},
        "ANY_FEEDBACK": any(getattr(d, "feedback", False) for d in sel.wall_drivers),
        "PARALLEL": sel.parallel,
    }
    # the slot kernels are re-jitted with numba's IR inlining, so each call vanishes into
    # _evaluate (a plain call costs ~80 ns per contact: argument marshalling of four arrays)
    for slot in SLOTS:
        lines.append(f"{slot}_kernel = njit(inline='always')({slot}_kernel.py_func)")
    lines += [f"{k} = {v!r}" for k, v in flags.items()]
    for prefix, offs in (("C", sel.coef_offsets), ("H", sel.hist_offsets)):
        names = ", ".join(f"{prefix}_{s[0].upper() if s != 'twisting' else 'W'}{e}"
                          for s in SLOTS for e in (0, 1))
        values = ", ".join(str(v) for pair in offs for v in pair)
        lines.append(f"{names} = {values}")
    lines.append(END)
    return "\n".join(lines)


def render(sel: SlotSelection) -> str:
    src = (Path(__file__).parent / "cycle.py").read_text()
    head, rest = src.split(BEGIN, 1)
    _, tail = rest.split(END, 1)
    return head + selection_block(sel) + tail


def _key(sel: SlotSelection, source: str) -> str:
    h = hashlib.sha256()
    h.update(source.encode())
    h.update(f"numba {numba.__version__} python {sys.version}".encode())
    gf = Path(__file__).resolve().parent.parent
    files = [p for d in ("engine", "laws") for p in sorted((gf / d).rglob("*.py"))]
    files.append(gf / "abi.py")
    modules = {c.__module__ for c in sel.submodels.values()}
    modules.update(c.__module__ for c in sel.particle_dampings + sel.wall_drivers)
    for m in sorted(modules):
        files += package_sources(m)
    for p in sorted(set(files)):
        h.update(p.name.encode())
        h.update(p.read_bytes())
    return h.hexdigest()[:20]


def cycle_module(sel: SlotSelection):
    """Import (rendering if needed) the fused cycle module of a selection."""
    sanitise_engine_cache()
    source = render(sel)
    return import_generated(f"granflow_cycle_{_key(sel, source)}", source)


def bind(kernel, state) -> None:
    """Compile (or load from numba's cache) the functions the step loop calls through their
    addresses, write the addresses and the cycle's flags into ``state.tab.link``, and compile
    (or load) the step loop. Another state of the same selection gets the same addresses."""
    args = state.args()
    link = state.tab.link
    for index, on in kernel.flags().items():
        link[index] = int(on)
    calls = list(kernel.callees(*args)) + loop.callees(*args)
    for index, fn, call_args in calls:
        link[index] = fnptr.address(fn, call_args)
    loop.run_chunk(0, *args)
    for index, fn, call_args in calls:
        fnptr.check(index, fn.__name__, call_args)
