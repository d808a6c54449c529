"""A structural check of an HDF5 file against the H5MD 1.1 specification (nongnu.org/h5md),
for what granflow writes (granflow/io/h5md.py); pyh5md is not needed.

``problems(f)`` lists what does not conform, empty for a conforming file:

* ``/h5md``: attribute ``version`` = Integer[2] (1, 1); ``author`` with a String ``name``;
  ``creator`` with String ``name`` and ``version``; each group in ``modules`` with an
  Integer[2] ``version``;
* each ``/particles/<group>``: a ``box`` with Integer scalar ``dimension`` D and String[D]
  ``boundary`` of "periodic" / "none", its ``edges`` (if present) a (D,) or (D, D) dataset or a
  time-dependent element with such frames; every other member an H5MD element;
* an element is a time-independent dataset or a time-dependent group: ``step`` Integer, 1-D
  and strictly increasing (or scalar: a fixed increment), ``time`` (optional) Float of the same
  shape, ``value`` with as many frames as ``step`` has entries;
* ``position``, ``velocity``, ``force``, ``image`` frames are [N][D], ``species``, ``id``,
  ``mass``, ``charge`` frames [N], with the same N for all elements of a group;
* ``unit`` attributes (units module) are Strings;
* each ``/observables`` member an element, or a group of elements and groups.
"""
from __future__ import annotations

import h5py
import numpy as np

VECTORS = ("position", "velocity", "force", "image")
SCALARS = ("species", "id", "mass", "charge")


def _is_int(dtype) -> bool:
    return np.dtype(dtype).kind in "iu"


def _is_str(v) -> bool:
    return isinstance(v, str | bytes)


def _version(obj, where: str, want=None) -> list[str]:
    v = obj.attrs.get("version")
    if v is None:
        return [f"{where}: no 'version' attribute"]
    v = np.asarray(v)
    if v.shape != (2,) or not _is_int(v.dtype):
        return [f"{where}: 'version' must be Integer[2], is {v.dtype}{list(v.shape)}"]
    if want is not None and tuple(int(x) for x in v) != want:
        return [f"{where}: version {tuple(v)}, expected {want}"]
    return []


def _units(obj, where: str) -> list[str]:
    u = obj.attrs.get("unit")
    return [] if u is None or _is_str(u) else [f"{where}: 'unit' must be a String"]


def _element(obj, where: str) -> tuple[list[str], tuple | None]:
    """Problems of one H5MD element, and the shape of one frame of it (None if unknown)."""
    if isinstance(obj, h5py.Dataset):
        return _units(obj, where), tuple(obj.shape)
    out = []
    if "step" not in obj or "value" not in obj:
        return [f"{where}: a time-dependent element needs 'step' and 'value'"], None
    step, value = obj["step"], obj["value"]
    if not _is_int(step.dtype):
        out.append(f"{where}/step: must be Integer, is {step.dtype}")
    if step.ndim == 1:
        s = step[()]
        if len(s) > 1 and not np.all(np.diff(s) > 0):
            out.append(f"{where}/step: must increase strictly")
        if value.shape[:1] != (len(s),):
            out.append(f"{where}/value: {value.shape[:1]} frames, step has {len(s)}")
    elif step.ndim != 0:
        out.append(f"{where}/step: must be 1-D or scalar")
    if "time" in obj:
        time = obj["time"]
        if time.dtype.kind != "f":
            out.append(f"{where}/time: must be Float, is {time.dtype}")
        if time.shape != step.shape:
            out.append(f"{where}/time: shape {time.shape}, step has {step.shape}")
        out += _units(time, f"{where}/time")
    out += _units(value, f"{where}/value")
    return out, tuple(value.shape[1:]) if step.ndim == 1 else tuple(value.shape[1:])


def _h5md_group(f) -> list[str]:
    if "h5md" not in f:
        return ["no /h5md group"]
    g = f["h5md"]
    out = _version(g, "/h5md", (1, 1))
    for name, attrs in (("author", ("name",)), ("creator", ("name", "version"))):
        if name not in g:
            out.append(f"/h5md: no '{name}' group")
            continue
        for a in attrs:
            if not _is_str(g[name].attrs.get(a)):
                out.append(f"/h5md/{name}: no String attribute '{a}'")
    for name, module in g.get("modules", {}).items():
        out += _version(module, f"/h5md/modules/{name}")
    return out


def _box(box, where: str) -> tuple[list[str], int | None]:
    dim = box.attrs.get("dimension")
    if dim is None or np.ndim(dim) != 0 or not _is_int(np.asarray(dim).dtype):
        return [f"{where}: 'dimension' must be an Integer scalar"], None
    dim = int(dim)
    out = []
    boundary = box.attrs.get("boundary")
    values = [b.decode() if isinstance(b, bytes) else b for b in np.atleast_1d(boundary)] \
        if boundary is not None else []
    if len(values) != dim or any(b not in ("periodic", "none") for b in values):
        out.append(f"{where}: 'boundary' must be String[{dim}] of 'periodic' / 'none', is "
                   f"{values}")
    if "edges" in box:
        problems, frame = _element(box["edges"], f"{where}/edges")
        out += problems
        if frame is not None and frame not in ((dim,), (dim, dim)):
            out.append(f"{where}/edges: frames {frame}, expected ({dim},) or ({dim}, {dim})")
    elif "periodic" in values:
        out.append(f"{where}: periodic boundaries need 'edges'")
    return out, dim


def _particles(group, where: str) -> list[str]:
    if "box" not in group:
        return [f"{where}: no 'box'"]
    out, dim = _box(group["box"], f"{where}/box")
    n = None
    for name, obj in group.items():
        if name == "box":
            continue
        problems, frame = _element(obj, f"{where}/{name}")
        out += problems
        if frame is None:
            continue
        if name in VECTORS and (len(frame) != 2 or frame[1] != dim):
            out.append(f"{where}/{name}: frames {frame}, expected [N][{dim}]")
        if name in SCALARS and len(frame) != 1:
            out.append(f"{where}/{name}: frames {frame}, expected [N]")
        if frame:
            if n is not None and frame[0] != n:
                out.append(f"{where}/{name}: N = {frame[0]}, other elements have {n}")
            n = frame[0] if n is None else n
    return out


def _observables(group, where: str) -> list[str]:
    out = []
    for name, obj in group.items():
        if isinstance(obj, h5py.Group) and "value" not in obj:
            out += _observables(obj, f"{where}/{name}")
        else:
            out += _element(obj, f"{where}/{name}")[0]
    return out


def problems(f: h5py.File) -> list[str]:
    """What in the open file ``f`` does not conform to H5MD 1.1 (empty if it conforms)."""
    out = _h5md_group(f)
    for name, group in f.get("particles", {}).items():
        out += _particles(group, f"/particles/{name}")
    if "observables" in f:
        out += _observables(f["observables"], "/observables")
    return out
