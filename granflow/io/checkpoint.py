"""Checkpoints: the complete state of a run in one HDF5 file, to resume it bit for bit or to
start other runs from it (``start_from`` in a config, e.g. every discharge from one filled
and settled hopper).

Layout (``/checkpoint``): attrs ``format``, ``granflow_version``, ``config_yaml``, ``step``,
``time`` (s), ``finished``, ``output`` (the run's output file), ``material_names``,
``segment_wall``, ``history`` (JSON lists), ``python`` (JSON: the run loop's schedule),
``engine`` (``whole-law`` or ``slots``); ``state/<array>`` every engine array
(``state/pairs/<field>`` etc. for the contact buffers; the slot engine's bundles as
``state/P/<field>``, ``state/pairs/<field>``, ...),
``ids``/``slot_of`` (particle order), ``diagnostics/<k>`` each diagnostic's state as plain
data (group attrs ``name`` and ``state``, JSON, with the arrays it names as datasets; see
``granflow.io.plain``): loading a checkpoint builds only lists, numbers and arrays, it never
runs code. Format 1 (written by earlier granflow versions) pickled that state: such files are still
read for ``start_from`` (particles, contacts, walls), never unpickled, so they do not resume.

Files are written to a temporary name and renamed, so a crash while writing, or a full disk,
leaves the previous checkpoint intact; the temporary file is removed
(:class:`CheckpointWriteError` says what failed).
"""
from __future__ import annotations

import json
import os
import time
from dataclasses import dataclass
from pathlib import Path

import h5py
import numpy as np

from granflow._version import __version__
from granflow.engine.constants import F_T, I_NPAIRS, I_NWPAIRS, I_REBUILD, I_STEP
from granflow.engine.constants import WALL_SEGMENT as K_WALL_SEGMENT
from granflow.io import plain

FORMAT = 2
READABLE_FORMATS = (1, 2)  # 1: pickled diagnostics' state, read for start_from only


class CheckpointError(ValueError):
    """A checkpoint that cannot be used for what was asked (says why)."""


class CheckpointWriteError(OSError):
    """A checkpoint could not be written (disk full, no permission, ...): the previous one,
    if any, is intact and the temporary file removed."""


@dataclass
class Saved:
    """A loaded checkpoint. ``Simulation(cfg, restore=saved)`` / ``start=saved`` builds a run
    from it through :meth:`particle_arrays` and :meth:`adopt` (the engine does not import
    this module)."""

    path: Path
    meta: dict
    state: dict          # array name -> array, or buffer name -> {field: array}
    ids: np.ndarray
    slot_of: np.ndarray
    python: dict
    diagnostics: list[tuple[str, object]]  # (name, state); state None in format 1

    @property
    def finished(self) -> bool:
        return bool(self.meta.get("finished", False))

    def particle_arrays(self, material_index: dict[str, int],
                        resume_on: str | None = None) -> dict[str, np.ndarray]:
        """:func:`particle_arrays` of this checkpoint; ``resume_on`` ("slots" or
        "whole-law"): the engine that is to resume it, refused first if it is the other."""
        saved_by = self.meta.get("engine", "whole-law")
        if resume_on is not None and saved_by != resume_on:
            raise CheckpointError(f"{self.path}: saved by the {saved_by} engine; this config "
                                  f"runs on the {resume_on} engine, which cannot resume it "
                                  "(use it as a config's start_from instead)")
        return particle_arrays(self, material_index)

    def adopt(self, sim, full: bool) -> None:
        """:func:`adopt`: put this checkpoint into a freshly built ``sim``."""
        adopt(sim, self, full)


def path_for(output: str | Path) -> Path:
    """Where a run with this output file keeps its checkpoint."""
    p = Path(output)
    return p.with_name(p.stem + ".checkpoint.h5")


def save(sim, path: str | Path, finished: bool = False, output: str | Path | None = None,
         run_id: str = "") -> Path:
    """Write the complete state of ``sim`` (between kernel chunks) to ``path``, through a
    temporary file renamed at the end: on any failure (e.g. ENOSPC) the temporary file is
    removed, the previous checkpoint is untouched and :class:`CheckpointWriteError` raised."""
    path = Path(path)
    tmp = path.with_name(path.name + f".tmp{os.getpid()}")
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        _write(sim, tmp, finished, output, run_id)
        os.replace(tmp, path)
    except BaseException as exc:
        tmp.unlink(missing_ok=True)
        if isinstance(exc, OSError | RuntimeError):  # h5py reports some write errors as these
            raise CheckpointWriteError(
                getattr(exc, "errno", None),
                f"checkpoint {path} could not be written ({getattr(exc, 'strerror', None) or exc}); "
                "the previous checkpoint, if any, is kept") from exc
        raise
    return path


def _write(sim, tmp: Path, finished: bool, output, run_id: str) -> None:
    from granflow.config.loader import dump_yaml

    st = sim.state
    with h5py.File(tmp, "w") as f:
        g = f.create_group("checkpoint")
        a = g.attrs
        a["format"] = FORMAT
        a["granflow_version"] = __version__
        a["created"] = time.strftime("%Y-%m-%dT%H:%M:%S%z")
        a["config_yaml"] = dump_yaml(sim.cfg)
        a["step"] = sim.step
        a["time"] = sim.time
        a["finished"] = bool(finished)
        a["output"] = "" if output is None else str(output)
        a["run_id"] = run_id  # the output file's run_id attribute: which run it belongs to
        a["kernel"] = sim.selection.describe()
        a["material_names"] = json.dumps(sim.material_names)
        a["engine"] = "slots"  # checkpoints of the retired whole-law engine say "whole-law"
        a["segment_wall"] = json.dumps(sim.wall_ids)
        a["history"] = json.dumps([h.name for h in sim.history_columns])
        a["contact_model"] = sim.selection.describe()
        a["python"] = json.dumps({
            "started": sim.started, "next_sample": sim.next_sample, "resorts": sim.resorts,
            "stop_reason": sim.stop_reason, "wall_seconds": sim.wall_seconds,
            "snapshots": len(sim.out.snapshot_times) if sim.out is not None else 0})
        sg = g.create_group("state")
        for name, v in vars(st).items():
            if isinstance(v, np.ndarray):
                sg.create_dataset(name, data=v)
            elif isinstance(v, dict) or hasattr(v, "_fields"):  # a buffer or a state bundle
                sub = sg.create_group(name)
                items = v._asdict().items() if hasattr(v, "_fields") else v.items()
                for k, arr in items:
                    if (name, k) not in PROCESS_LOCAL:
                        sub.create_dataset(k, data=arr)
        g.create_dataset("ids", data=sim.ids)
        g.create_dataset("slot_of", data=sim.slot_of)
        dg = g.create_group("diagnostics")
        for k, d in enumerate(sim.diagnostics):
            try:
                text, arrays = plain.encode(d.save_state())
            except TypeError as exc:
                raise TypeError(f"diagnostic '{d.name}': {exc}") from None
            sub = dg.create_group(str(k))
            sub.attrs["name"] = d.name
            sub.attrs["state"] = text
            for name, arr in arrays.items():
                sub.create_dataset(name, data=arr)


def load(path: str | Path) -> Saved:
    """Read a checkpoint; anything that is not a complete granflow checkpoint of a readable
    format (missing, truncated, corrupted, another program's HDF5, a directory) is a
    :class:`CheckpointError` that says which."""
    path = Path(path)
    if not path.exists():
        raise CheckpointError(f"checkpoint '{path}' does not exist (a run writes "
                              "<output stem>.checkpoint.h5 beside its output)")
    if path.is_dir():
        raise CheckpointError(f"checkpoint '{path}' is a directory; give the "
                              "<output stem>.checkpoint.h5 file inside it")
    if not h5py.is_hdf5(path):
        raise CheckpointError(f"'{path}' is not an HDF5 file (truncated, or not a granflow "
                              "checkpoint)")
    try:
        with h5py.File(path, "r") as f:
            return _read(path, f)
    except CheckpointError:
        raise
    except Exception as exc:  # h5py reports damage as OSError, KeyError, RuntimeError, ...
        raise CheckpointError(f"'{path}' cannot be read as a granflow checkpoint (truncated or "
                              f"corrupted: {type(exc).__name__}: {exc})") from None


def _read(path: Path, f) -> Saved:
    if "checkpoint" not in f:
        hint = path_for(path)
        hint = f"; did you mean {hint}?" if hint.exists() else ""
        raise CheckpointError(f"'{path}' is not a granflow checkpoint (no /checkpoint group)"
                              f"{hint}")
    g = f["checkpoint"]
    meta = {k: (v.decode() if isinstance(v, bytes) else v) for k, v in g.attrs.items()}
    fmt = int(meta.get("format", -1))
    if fmt not in READABLE_FORMATS:
        raise CheckpointError(f"'{path}': checkpoint format {fmt}, this granflow reads formats "
                              f"{', '.join(map(str, READABLE_FORMATS))}")
    missing = [k for k in ("config_yaml", "step", "python", "material_names", "engine")
               if k not in meta] + [k for k in ("state", "ids", "slot_of", "diagnostics")
                                    if k not in g]
    if missing:
        raise CheckpointError(f"'{path}' is an incomplete checkpoint (missing "
                              f"{', '.join(missing)})")
    state: dict = {}
    for name, obj in g["state"].items():
        if isinstance(obj, h5py.Group):
            state[name] = {k: obj[k][()] for k in obj}
        else:
            state[name] = obj[()]
    diags = []
    for k in sorted(g["diagnostics"], key=int):
        d = g["diagnostics"][k]
        name = d.attrs["name"]
        if fmt == 1:  # a pickle: never loaded (it could run code)
            diags.append((name, None))
            continue
        arrays = {a: d[a][()] for a in d}
        diags.append((name, plain.decode(d.attrs["state"], arrays)))
    meta["format"] = fmt
    return Saved(path, meta, state, g["ids"][()], g["slot_of"][()],
                 json.loads(meta["python"]), diags)


def particle_arrays(saved: Saved, material_index: dict[str, int]) -> dict[str, np.ndarray]:
    """The saved particles (in their slot order) with materials matched by name."""
    names = json.loads(saved.meta["material_names"])
    mat = (saved.state["P"] if saved.meta.get("engine") == "slots" else saved.state)["mat"]
    missing = sorted({names[m] for m in np.unique(mat)} - set(material_index))
    if missing:
        raise CheckpointError(f"{saved.path}: its particles use material(s) "
                              f"{', '.join(missing)}, which this config does not define "
                              f"(defined: {', '.join(material_index)})")
    remap = np.array([material_index.get(n, -1) for n in names], np.int64)
    s = saved.state["P"] if saved.meta.get("engine") == "slots" else saved.state
    return {"pos": s["pos"], "vel": s["vel"], "omg": s["omg"], "rad": s["rad"],
            "mat": remap[s["mat"]], "fix": s["fix"]}


def adopt(sim, saved: Saved, full: bool) -> None:
    """Put a saved state into a freshly built ``sim``.

    full: resume the same run, every array and the run loop's schedule as saved (the config
    must be the saved one). Otherwise (``start_from``): keep this config's everything but take
    the particles' contacts with their history and, when the walls are the same segments,
    the walls' positions and their contacts.
    """
    st = sim.state
    saved_slots = saved.meta.get("engine", "whole-law") == "slots"
    if full and not saved_slots:
        raise CheckpointError(f"{saved.path}: saved by the whole-law engine, which granflow no "
                              "longer has, so the run cannot be resumed; a config's start_from "
                              "can still start a new run from its particles and contacts")
    if full:
        _upgrade_force_rows(saved.state)
        for name, v in saved.state.items():
            cur = getattr(st, name, None)
            if hasattr(cur, "_fields"):  # a state bundle (slot engine): every field as saved
                local = {k for n, k in PROCESS_LOCAL if n == name}
                if set(v) - local != set(cur._fields) - local:
                    raise CheckpointError(f"{saved.path}: saved '{name}' has fields "
                                          f"{sorted(v)}, this run has {sorted(cur._fields)}")
                for k in _FIXED_SHAPES.get(name, ()):  # the contact buffers may have grown
                    if k in v and v[k].shape != getattr(cur, k).shape:
                        raise CheckpointError(f"{saved.path}: saved array '{name}.{k}' has "
                                              f"shape {v[k].shape}, this run has "
                                              f"{getattr(cur, k).shape}")
                setattr(st, name, cur._replace(**{k: np.array(a) for k, a in v.items()
                                                  if k not in local}))
            elif isinstance(cur, dict):
                setattr(st, name, {k: np.array(a) for k, a in v.items()})
            elif isinstance(cur, np.ndarray):
                if cur.shape != v.shape and name not in _GROWABLE:
                    raise CheckpointError(f"{saved.path}: saved array '{name}' has shape "
                                          f"{v.shape}, this run has {cur.shape}")
                setattr(st, name, np.array(v))
        sim.ids = np.array(saved.ids)
        sim.slot_of = np.array(saved.slot_of)
        py = saved.python
        sim.started = py["started"]
        sim.next_sample = py["next_sample"]
        sim.resorts = py["resorts"]
        sim.stop_reason = py["stop_reason"]
        sim.wall_seconds = py["wall_seconds"]
        if len(saved.diagnostics) != len(sim.diagnostics):
            raise CheckpointError(f"{saved.path}: {len(saved.diagnostics)} diagnostics saved, "
                                  f"the config has {len(sim.diagnostics)}")
        if saved.meta.get("format") == 1 and saved.diagnostics:
            raise CheckpointError(f"{saved.path}: a format-1 checkpoint keeps its diagnostics' "
                                  "state as Python pickles, which granflow no longer loads "
                                  "(loading one can run code); run again from the start, or "
                                  "use it as a config's start_from")
        for d, (name, state) in zip(sim.diagnostics, saved.diagnostics, strict=True):
            if name != d.name:
                raise CheckpointError(f"{saved.path}: saved diagnostic '{name}' where the config "
                                      f"has '{d.name}'")
            d.restore_state(state)
        return
    if saved_slots:  # an older run's state (whole-law engine) keeps this run's order
        sim.ids = np.array(saved.ids)
        sim.slot_of = np.array(saved.slot_of)
    _adopt_slots(sim, saved)


_GROWABLE = {"events", "cell_head", "pf", "wf", "jrow"}
# arrays whose shape the config fixes (a saved one of another shape is another run); the contact
# buffers (pairs, wpairs and their spares) and the index grow during a run, and are taken as saved
_FIXED_SHAPES = {"P": ("pos", "rad"), "S": ("f", "i"), "W": ("kind",), "tab": ("coef",)}
# state fields that mean something in this process only, never saved nor restored: the
# addresses of the compiled cycle functions (Tables.link, engine/loop.py)
PROCESS_LOCAL = {("tab", "link")}
_SLOT_PAIR_KEEP = ("i", "j", "sh", "act", "hist", "t0", "t1")
_SLOT_WPAIR_KEEP = ("i", "w", "act", "hist", "t0", "t1")


def _adopt_slots(sim, saved: Saved) -> None:
    """start_from on the slot engine: the particles are already the saved ones (in their
    slot order); take their contacts with history when the sub-models keep the same history
    columns, and the walls' positions (and their contacts) when the walls are the same rows.
    Everything else (laws, drivers, diagnostics, time unless ``time: continue``) is this
    config's."""
    st = sim.state
    if saved.meta.get("engine", "whole-law") != "slots":
        _adopt_whole_law_walls(sim, saved)
        return
    S_old = saved.state["S"]
    same_law = (json.loads(saved.meta["history"]) == [h.name for h in sim.history_columns]
                and saved.state["pairs"]["hist"].shape[1] == st.pairs.hist.shape[1]
                and saved.state["pairs"]["sh"].shape[1] == st.pairs.sh.shape[1])
    sim.adopted_contacts = same_law
    if same_law:
        st.pairs = _slot_buffer(st.pairs, saved.state["pairs"], _SLOT_PAIR_KEEP)
        st.spairs = _zeros_like(st.pairs)
        st.S.i[I_NPAIRS] = S_old["i"][I_NPAIRS]
    same_walls = (json.loads(saved.meta["segment_wall"]) == sim.wall_ids
                  and np.array_equal(saved.state["W"]["kind"], st.W.kind))
    sim.adopted_walls = same_walls
    if same_walls:
        st.W.geo[:] = saved.state["W"]["geo"]
        if same_law:
            st.wpairs = _slot_buffer(st.wpairs, saved.state["wpairs"], _SLOT_WPAIR_KEEP)
            st.swpairs = _zeros_like(st.wpairs)
            st.S.i[I_NWPAIRS] = S_old["i"][I_NWPAIRS]
    _start_clock(sim, S_old["f"][F_T])


def _start_clock(sim, saved_time: float) -> None:
    st = sim.state
    if sim.cfg.start_from.time == "continue":
        st.S.f[F_T] = saved_time
    else:  # contact creation times restart with the clock
        for buf in (st.pairs, st.wpairs):
            buf.t0[:] = 0.0
    st.S.i[I_STEP] = 0
    st.S.i[I_REBUILD] = 1


def _adopt_whole_law_walls(sim, saved: Saved) -> None:
    """start_from a whole-law engine's checkpoint on the slot engine (2D): its particles
    (already taken), its wall segments' positions when the segments are the same, and, when
    this config is the short form of the same law (translated into slots), the contacts with
    their history column by column (:func:`_whole_law_history`); else the contacts start
    afresh."""
    st = sim.state
    same_walls = (sim.dim == 2 and json.loads(saved.meta["segment_wall"]) == sim.wall_ids
                  and bool(np.all(st.W.kind == K_WALL_SEGMENT)))
    sim.adopted_walls = same_walls
    if same_walls:
        st.W.geo[:, 0:2] = saved.state["wa"]
        st.W.geo[:, 3:5] = saved.state["wb"]
    cols = _whole_law_history(sim, saved)
    sim.adopted_contacts = cols is not None
    if cols is not None:
        n = int(saved.state["sim_i"][I_NPAIRS])
        st.pairs = _from_whole_law(st.pairs, saved.state["pairs"], n, cols, "j")
        st.spairs = _zeros_like(st.pairs)
        st.S.i[I_NPAIRS] = n
        if same_walls:
            nw = int(saved.state["sim_i"][I_NWPAIRS])
            st.wpairs = _from_whole_law(st.wpairs, saved.state["wpairs"], nw, cols, "w")
            st.swpairs = _zeros_like(st.wpairs)
            st.S.i[I_NWPAIRS] = nw
    _start_clock(sim, saved.state["sim_f"][F_T])


def _whole_law_history(sim, saved: Saved) -> list[int | None] | None:
    """For each slot history column, the whole-law column it continues (None: starts at 0,
    the t2 component of a 2D shear force), when this config is the short form of the saved
    run's law; else None. Columns are matched by name, the whole law's scalar shear force
    ``fs`` (along t = (-n_y, n_x)) becoming the t1 component ``fs_t1``; a slot column with no
    counterpart means the histories differ, and nothing is taken."""
    written = sim.cfg.as_written()
    if written.contact_model is None or written.contact_model.kind != saved.meta["contact_model"]:
        return None
    names = json.loads(saved.meta["history"])
    cols: list[int | None] = []
    for h in sim.history_columns:
        if h.name in names:
            cols.append(names.index(h.name))
        elif h.name.endswith("_t1") and h.name[:-3] in names:
            cols.append(names.index(h.name[:-3]))
        elif h.name.endswith("_t2") and h.name[:-3] in names:
            cols.append(None)
        else:
            return None
    return cols


def _from_whole_law(cur, saved: dict, n: int, cols: list[int | None], second: str):
    """A slot-engine contact buffer from the first n rows of a whole-law one (pairs: second
    key "j"; wall pairs: "w"), sorted by (i, second) as the slot engine's merge needs."""
    cap = max(len(saved["i"]), len(cur.i))
    order = np.lexsort((saved[second][:n], saved["i"][:n]))
    out = {k: np.zeros((cap, *a.shape[1:]), a.dtype) for k, a in cur._asdict().items()}
    out["i"][:n] = saved["i"][:n][order]
    out[second][:n] = saved[second][:n][order]
    out["act"][:n] = saved["act"][:n][order]
    out["t0"][:n] = saved["t0"][:n][order]
    if "sh" in out:
        out["sh"][:n] = saved["sh"][:n][order]
    hist = saved["hist"][:n][order]
    for k, c in enumerate(cols):
        if c is not None:
            out["hist"][:n, k] = hist[:, c]
    return cur._replace(**out)


def _upgrade_force_rows(state: dict) -> None:
    """A state saved before Index.jrow (2026-12-21) has idx.jlist (jlist[s] = k, pair k's place
    among its j's pairs) and its force rows pairs.pf in pair order: turn them into jrow (the
    inverse) and rows in jrow's order, as the cycle now keeps them."""
    idx = state.get("idx")
    if idx is None or "jlist" not in idx or "jrow" in idx:
        return
    n = int(state["S"]["i"][I_NPAIRS])
    jlist = np.asarray(idx.pop("jlist"))
    jrow = np.zeros_like(jlist)
    jrow[jlist[:n]] = np.arange(n)
    idx["jrow"] = jrow
    pf = np.asarray(state["pairs"]["pf"])  # (the spare list's rows are scratch)
    rows = np.zeros_like(pf)
    rows[jrow[:n]] = pf[:n]
    state["pairs"]["pf"] = rows


def _zeros_like(buf):
    """A slot-engine contact buffer's scratch twin: the same fields and shapes, zero."""
    return buf._replace(**{k: np.zeros_like(a) for k, a in buf._asdict().items()})


def _slot_buffer(cur, saved: dict, keep: tuple[str, ...]):
    """A slot-engine contact buffer of the saved capacity: the fields in ``keep`` as saved,
    the others (stored energy terms, force rows: this run's widths) zero."""
    cap = len(saved["i"])
    return cur._replace(**{
        k: np.array(saved[k]) if k in keep else np.zeros((cap, *a.shape[1:]), a.dtype)
        for k, a in cur._asdict().items()})


