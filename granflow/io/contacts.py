"""The contact network stored with each particle snapshot (the snapshots diagnostic's
``contacts: true``; layout in docs/output-format.md), what LIGGGHTS users get from
``compute pair/gran/local``.

Contacts are ragged (a different number per snapshot), so each is stored flat over all
snapshots, with per-snapshot ``offset`` (first row) and ``count`` (rows), appendable::

    /contacts/pairs/   step, time (T,): hard links to /particles/all/position's
                       offset, count (T,) int64: the rows of snapshot k are offset[k] .. + count[k]
                       i, j (K,) int64: the particles' H5MD ids (config indices), i < j by slot
                       force_n, force_t (K, 3) N: the contact force on i, normal and tangential
                       components (on j: minus them)
                       branch (K, 3) m: from i's centre to j's (j's periodic image where the
                       pair spans a periodic boundary); normal (K, 3): its unit vector
    /contacts/walls/   step, time, offset, count as above
                       i (K,) int64: the particle's id; wall (K,) int64: the wall row (index
                       into /walls/id, /walls/kind, ...)
                       force (K, 3) N: the wall's force on the particle (not split: the wall's
                       normal at the contact point is not stored by the engine)

Vectors have three components (z = 0 in 2D), like the particle elements. Every dataset with a
physical unit has a ``unit`` attribute (udunits notation).
"""
from __future__ import annotations

import h5py
import numpy as np

from granflow.io import h5md

GROUP = "contacts"
PAIRS = f"{GROUP}/pairs"
WALLS = f"{GROUP}/walls"
PAIR_FIELDS = {"i": None, "j": None, "force_n": "N", "force_t": "N", "branch": "m",
               "normal": "1"}
WALL_FIELDS = {"i": None, "wall": None, "force": "N"}
# the snapshots diagnostic's option that stores them (named in errors of the readers)
OPTION = "snapshots diagnostic option 'contacts: true'"


def split_pairs(net: dict, pos: np.ndarray, id_of_slot: np.ndarray) -> dict[str, np.ndarray]:
    """The ball-ball part of ``sim.contact_network()`` (slots) as the stored fields: ids ``i``,
    ``j``, the force on i split along the branch vector into ``force_n`` and ``force_t`` (N),
    ``branch`` (m) and its unit ``normal``, vectors as (K, 3). ``pos`` (N, D) by slot, m;
    ``id_of_slot`` the config index of each slot."""
    i, j = np.asarray(net["i"], np.int64), np.asarray(net["j"], np.int64)
    branch = h5md.as_three(pos[j] + net["shift"] - pos[i]) if len(i) else np.zeros((0, 3))
    dist = np.linalg.norm(branch, axis=1)
    if np.any(dist <= 0.0):
        raise ValueError("contact network: a pair with coincident centres has no normal")
    normal = branch / dist[:, None]
    force = h5md.as_three(net["force"]) if len(i) else np.zeros((0, 3))
    fn = np.einsum("kd,kd->k", force, normal)[:, None] * normal
    return {"i": id_of_slot[i], "j": id_of_slot[j], "force_n": fn, "force_t": force - fn,
            "branch": branch, "normal": normal}


def wall_rows(net: dict, id_of_slot: np.ndarray) -> dict[str, np.ndarray]:
    """The ball-wall part of ``sim.contact_network()`` as the stored fields: particle id ``i``,
    ``wall`` row, ``force`` (K, 3) N on the particle."""
    wi = np.asarray(net["wall_i"], np.int64)
    force = h5md.as_three(net["wall_force"]) if len(wi) else np.zeros((0, 3))
    return {"i": id_of_slot[wi], "wall": np.asarray(net["wall_row"], np.int64), "force": force}


def _append_ragged(f: h5py.File, where: str, fields: dict, rows: dict[str, np.ndarray]) -> None:
    pos = f[h5md.PARTICLES]["position"]
    k = len(pos["step"]) - 1
    g = f.require_group(where)
    if "offset" not in g:
        g["step"], g["time"] = pos["step"], pos["time"]
        for name in ("offset", "count"):
            g.create_dataset(name, shape=(0,), maxshape=(None,), dtype=np.int64, chunks=(64,))
        for name, unit in fields.items():
            a = rows[name]
            d = g.create_dataset(name, shape=(0,) + a.shape[1:], dtype=a.dtype,
                                 maxshape=(None,) + a.shape[1:], chunks=(1024,) + a.shape[1:])
            if unit:
                d.attrs["unit"] = unit
    if len(g["count"]) != k:
        raise ValueError(f"{where} of snapshot {k}: {len(g['count'])} snapshots of contacts "
                         "stored (one per snapshot, appended after it)")
    start = g["i"].shape[0]
    n = len(rows["i"])
    for name in fields:
        d = g[name]
        d.resize(start + n, axis=0)
        d[start:] = rows[name]
    for name, v in (("offset", start), ("count", n)):
        d = g[name]
        d.resize(k + 1, axis=0)
        d[k] = v


def append(f: h5py.File, pairs: dict[str, np.ndarray], walls: dict[str, np.ndarray]) -> None:
    """Append the contacts of the snapshot just appended (``h5md.append_frame``): ``pairs`` as
    from ``split_pairs``, ``walls`` as from ``wall_rows``."""
    _append_ragged(f, PAIRS, PAIR_FIELDS, pairs)
    _append_ragged(f, WALLS, WALL_FIELDS, walls)


def has_contacts(f: h5py.File) -> bool:
    """Whether an open h5py file stores contact networks with its snapshots."""
    return f"{PAIRS}/offset" in f


def read(f: h5py.File, k: int) -> dict[str, dict[str, np.ndarray]]:
    """{"pairs": {field: rows}, "walls": {field: rows}} of snapshot ``k`` (0 the first); a
    ValueError naming the option when the file stores none."""
    if not has_contacts(f):
        raise ValueError(f"{f.filename}: no contact network stored (run with the {OPTION})")
    out = {}
    for name, where, fields in (("pairs", PAIRS, PAIR_FIELDS), ("walls", WALLS, WALL_FIELDS)):
        g = f[where]
        k0, n = int(g["offset"][k]), int(g["count"][k])
        out[name] = {field: g[field][k0:k0 + n] for field in fields}
    return out


def truncate(f: h5py.File, frames: int) -> None:
    """Keep the contacts of the first ``frames`` snapshots (a resumed run writes the later ones
    again)."""
    if not has_contacts(f) or len(f[PAIRS]["count"]) <= frames:
        return
    if frames == 0:
        del f[GROUP]
        return
    for where, fields in ((PAIRS, PAIR_FIELDS), (WALLS, WALL_FIELDS)):
        g = f[where]
        end = int(g["offset"][frames - 1] + g["count"][frames - 1])
        for name in ("offset", "count"):
            g[name].resize(frames, axis=0)
        for name in fields:
            g[name].resize(end, axis=0)
