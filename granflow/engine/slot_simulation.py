"""Python side of a slot-engine run (2D or 3D): build the state from a config with a
``contact:`` section, fuse the cycle, drive it in chunks between diagnostic samples.

Nothing here runs per particle or per contact. The run loop itself (chunking, sampling,
Ctrl-C, checkpoints) is ``granflow.engine.run_loop``.
"""
from __future__ import annotations

import dataclasses
import math
import time

import numba
import numpy as np

from granflow.abi import SLOTS
from granflow.engine import constants as K
from granflow.engine import fuse, loop
from granflow.engine.layout import FB_AREA, FB_LENGTH, N_FB
from granflow.engine.run_loop import RunInterrupted, RunLoop, set_mass_and_inertia, step_count
from granflow.engine.slot_state import SlotState
from granflow.engine.timestep import pfc_critical_timestep
from granflow.geometry.mesh import mesh_triangles
from granflow.laws.mixing import combine_friction
from granflow.plugin_api.registry import Registry, get_registry
from granflow.plugin_api.submodels import has_range

__all__ = ["SlotSimulation", "RunInterrupted"]

_FIX_BITS = {"vx": K.FIX_VX, "vy": K.FIX_VY, "vz": K.FIX_VZ, "spin": K.FIX_SPIN}
_WALL_KIND = {"segment": K.WALL_SEGMENT, "plane": K.WALL_PLANE, "triangle": K.WALL_TRIANGLE,
              "cylinder": K.WALL_CYLINDER, "annulus": K.WALL_ANNULUS}


def _unit(v) -> np.ndarray:
    a = np.asarray(v, float)
    return a / np.linalg.norm(a)


def wall_rows(w) -> list[tuple[int, np.ndarray]]:
    """(wall kind, geometry row) for each primitive of a config wall."""
    rows = []
    if w.points is not None:
        for a, b in zip(w.points[:-1], w.points[1:], strict=True):
            g = np.zeros(K.N_GEO)
            g[0:2], g[3:5] = a, b
            rows.append((K.WALL_SEGMENT, g))
        return rows
    g = np.zeros(K.N_GEO)
    if w.plane is not None:
        g[0:3], g[3:6] = w.plane.point, _unit(w.plane.normal)
        rows.append((K.WALL_PLANE, g))
    elif w.triangle is not None:
        g[0:9] = np.asarray(w.triangle, float).ravel()
        rows.append((K.WALL_TRIANGLE, g))
    elif w.cylinder is not None:
        c = w.cylinder
        g[0:3], g[3:6], g[6] = c.point, _unit(c.axis), c.radius
        g[7] = math.inf if c.length is None else 0.5 * c.length
        rows.append((K.WALL_CYLINDER, g))
    elif w.annulus is not None:
        c = w.annulus
        g[0:3], g[3:6], g[6], g[7] = c.centre, _unit(c.normal), c.inner_radius, c.outer_radius
        rows.append((K.WALL_ANNULUS, g))
    elif w.cone is not None:
        c = w.cone
        g[0:3], g[3:6], g[6] = c.point, _unit(c.axis), c.radius_start
        g[7] = (c.radius_end - c.radius_start) / c.length
        g[8], g[9] = 0.0, c.length
        rows.append((K.WALL_CONE, g))
    elif w.mesh is not None:
        for tri in mesh_triangles(w.mesh):
            g = np.zeros(K.N_GEO)
            g[0:9] = tri.ravel()
            rows.append((K.WALL_TRIANGLE, g))
    return rows


def wall_size(kind: int, g: np.ndarray) -> float:
    """A wall row's length (2D segment, m) or area (3D, m^2; inf for a plane or an infinite
    cylinder): what a feedback driver divides its force by."""
    if kind == K.WALL_SEGMENT:
        return float(math.hypot(g[3] - g[0], g[4] - g[1]))
    if kind == K.WALL_TRIANGLE:
        return float(0.5 * np.linalg.norm(np.cross(g[3:6] - g[0:3], g[6:9] - g[0:3])))
    if kind == K.WALL_ANNULUS:
        return math.pi * (g[7] ** 2 - g[6] ** 2)
    if kind == K.WALL_CYLINDER:
        return 2.0 * math.pi * g[6] * 2.0 * g[7]
    if kind == K.WALL_CONE:
        length = g[9] - g[8]
        r0, r1 = g[6] + g[7] * g[8], g[6] + g[7] * g[9]
        return math.pi * (r0 + r1) * math.hypot(length, r1 - r0)
    return math.inf


class SlotSimulation(RunLoop):
    """One experiment on the slot engine, ready to run: ``SlotSimulation(cfg).run()`` (the run
    loop is ``granflow.engine.run_loop.RunLoop``)."""

    def __init__(self, cfg, registry: Registry | None = None, restore=None, start=None):
        """``restore``: a loaded checkpoint of this same config, to continue bit for bit.
        ``start``: the loaded checkpoint named by the config's ``start_from`` (particles,
        contacts and walls of another run; ``granflow.experiment.build_simulation`` loads it).
        The engine reads no files: a saved state is any object with
        ``particle_arrays(material_index)`` and ``adopt(sim, full)``."""
        if start is not None and cfg.start_from is None:
            raise ValueError("start= is the loaded checkpoint of the config's start_from, but "
                             "this config has no start_from")
        if restore is None and cfg.start_from is not None and start is None:
            raise ValueError(f"the config starts from {cfg.start_from.checkpoint}: pass it, "
                             "loaded (granflow.io.checkpoint.load), as start=, or build the "
                             "run with granflow.experiment.build_simulation(cfg)")
        saved = restore if restore is not None else start
        self.cfg = cfg
        self.registry = reg = registry or get_registry()
        self.dim = dim = cfg.dimension
        spec = cfg.contact
        self.submodels: dict[str, type] = {}
        self.slot_params: dict[str, object] = {}
        for slot in SLOTS:
            p = getattr(spec, slot)
            if p is None:
                continue
            cls = reg.get("submodel", f"{slot}.{p.kind}")
            for s in cls.slots():
                self.submodels[s] = cls
            self.slot_params[slot] = p
        self.particle_dampings = [(reg.get("damping", d.kind), d) for d in cfg.damping]
        diag_classes = [reg.get("diagnostic", d.kind) for d in cfg.diagnostics]
        needs = set().union(*[c.capabilities(p) for c, p in zip(diag_classes, cfg.diagnostics,
                                                                  strict=True)])
        self.material_names = list(cfg.materials)
        walls = cfg.all_walls()  # a geometry builder's walls, then the config's own
        self.regions = cfg.geometry.regions() if cfg.geometry is not None else {}
        self.wall_ids: list[str] = []
        rows = []
        for w in walls:
            for kind, g in wall_rows(w):
                rows.append((w, kind, g))
                self.wall_ids.append(w.id)
        self._build_slot_layout()
        self.driver_classes: list[type] = []
        for d in cfg.wall_drivers:
            c = reg.get("wall_driver", d.kind)
            if c not in self.driver_classes:
                self.driver_classes.append(c)
        energy = "energy" in needs
        events = "contact_events" in needs
        forces = "contact_forces" in needs
        wall_events = any(w.remove_at is not None for w in walls) or bool(cfg.events)
        provides = set().union(*[c.provides for c in self.submodels.values()])
        requires = set().union(*[c.requires for c in self.submodels.values()])
        self.selection = fuse.SlotSelection(
            dim=dim, submodels=dict(self.submodels),
            particle_dampings=tuple(c for c, _ in self.particle_dampings), energy=energy,
            ranged=any(has_range(c) for c in self.submodels.values()),
            wall_drivers=tuple(self.driver_classes),
            need_a=("contact_radius" in requires or "twisting" in self.submodels)
            and "contact_radius" not in provides,
            normal_sets_fncrit="fn_crit" in self.submodels["normal"].provides,
            fncrit_total=spec.fn_crit in ("total", "total_positive"),
            fncrit_positive=spec.fn_crit == "total_positive",
            lever_contact_point=spec.lever_arm == "contact_point",
            sink=cfg.domain.sink is not None, wall_events=wall_events, events=events,
            forces=forces,
            coef_offsets=self.coef_offsets, hist_offsets=self.hist_offsets)
        self.generation = None  # the PackResult (3D) or GenerationResult (2D), if any
        particles = self._particle_arrays(saved, resume=restore is not None)
        n = len(particles["rad"])
        self.state = SlotState(n, len(rows), dim, self.hist_width, energy,
                               len(self.material_names), self.coef_width,
                               max([len(c.pack(p)) for c, p in self.particle_dampings] + [1]),
                               events=events, forces=forces)
        self._build_particles(particles)
        self._build_walls(rows, cfg.events)
        self._build_tables()
        self.dt = self._time_step()
        integ = cfg.integration
        self.n_steps = step_count(integ, self.dt)
        self._init_scalars()
        self.threads = self._thread_count(cfg.threads)
        # one thread: the serial cycle (compiles in about half the time of the parallel one);
        # contact events are recorded in order, by one thread
        self.selection = dataclasses.replace(self.selection,
                                             parallel=self.threads > 1 and not events)
        self.state.set_pair_force_width(fuse.pair_force_width(self.selection))
        self.ids = np.arange(n)
        self.slot_of = np.arange(n)
        self.resorts = 0
        self.kernel = None
        self.compile_seconds: float | None = None
        self.compile_cached = False
        self.wall_seconds = 0.0
        self.out = None
        self.stop_reason: str | None = None
        self.started = False
        self.next_sample: list[int | None] = []
        self.diagnostics = [c(p, self) for c, p in zip(diag_classes, cfg.diagnostics, strict=True)]
        if saved is not None:  # continue that run (restore), or take its contacts (start)
            saved.adopt(self, full=restore is not None)
            # saved by a run with another thread count: the pair force rows are scratch
            self.state.set_pair_force_width(fuse.pair_force_width(self.selection))

    # -- building -----------------------------------------------------------------------------
    def _build_slot_layout(self) -> None:
        """Column offsets of each slot's coefficients and history (SLOTS order), and each
        material's slot parameters."""
        mats = self.cfg.materials
        self.slot_materials: dict[str, dict[str, object]] = {}
        coef, hist = [], []
        c0 = h0 = 0
        seen: set[type] = set()
        self.history_columns = []
        for slot in SLOTS:
            cls = self.submodels.get(slot)
            if cls is None or cls in seen:
                coef.append((c0, c0))
                hist.append((h0, h0))
                continue
            seen.add(cls)
            mp = cls.MaterialParams
            per = {}
            for name, m in mats.items():
                extra = m.model_extra or {}
                per[name] = None if mp is None else mp.model_validate(
                    {k: v for k, v in extra.items() if k in mp.model_fields})
            self.slot_materials[slot] = per
            first = self.material_names[0]
            width = len(cls.pack(self.slot_params[slot], per[first], per[first], False))
            coef.append((c0, c0 + width))
            c0 += width
            hist.append((h0, h0 + len(cls.history)))
            h0 += len(cls.history)
            self.history_columns += list(cls.history)
        self.coef_offsets = tuple(coef)
        self.hist_offsets = tuple(hist)
        self.coef_width = c0
        self.hist_width = h0

    def _particle_arrays(self, saved=None, resume: bool = False) -> dict[str, np.ndarray]:
        """Positions, velocities, spins, radii, materials and fixity bits from the config's
        particle list, its packing (3D), its generation (2D) or a saved state (in its slot
        order)."""
        cfg = self.cfg
        dim = self.dim
        index = {n: k for k, n in enumerate(self.material_names)}
        nr = 1 if dim == 2 else 3
        if saved is not None:
            pa = saved.particle_arrays(index, resume_on="slots" if resume else None)
            return {**pa, "omg": np.asarray(pa["omg"], float).reshape(len(pa["rad"]), nr)}
        if cfg.generate is not None:
            from granflow.geometry.generate import generate

            g = self.generation = generate(cfg.generate, self.regions)
            n = len(g.x)
            return {"pos": np.column_stack([g.x, g.y]), "vel": np.zeros((n, 2)),
                    "omg": np.zeros((n, 1)), "rad": np.asarray(g.r_final, float),
                    "mat": np.full(n, index[cfg.generate.material], np.int64),
                    "fix": np.zeros(n, np.int64)}
        if cfg.pack is not None:
            from granflow.geometry.pack3d import pack

            g = self.generation = pack(cfg.pack)
            n = len(g.rad)
            return {"pos": g.pos, "vel": np.tile(np.asarray(cfg.pack.velocity, float), (n, 1)),
                    "omg": np.zeros((n, nr)), "rad": g.rad,
                    "mat": np.full(n, index[cfg.pack.material], np.int64),
                    "fix": np.zeros(n, np.int64)}
        ps = cfg.particles

        def spin(p):
            w = p.spin if isinstance(p.spin, tuple) else (0.0, 0.0, float(p.spin))
            return (w[2],) if dim == 2 else w

        return {"pos": np.array([(p.x, p.y, p.z)[:dim] for p in ps], float).reshape(-1, dim),
                "vel": np.array([(p.vx, p.vy, p.vz)[:dim] for p in ps], float).reshape(-1, dim),
                "omg": np.array([spin(p) for p in ps], float).reshape(-1, nr),
                "rad": np.array([p.radius for p in ps], float),
                "mat": np.array([index[p.material] for p in ps], np.int64),
                "fix": np.array([sum(_FIX_BITS[f] for f in set(p.fix)) for p in ps], np.int64)}

    def _build_particles(self, pa: dict[str, np.ndarray]) -> None:
        cfg, P = self.cfg, self.state.P
        for name in ("pos", "vel", "omg", "rad", "mat", "fix"):
            getattr(P, name)[:] = pa[name]
        set_mass_and_inertia(cfg, self.material_names, P.rad, P.mat, P.mass, P.inertia)
        P.pos_ref[:] = P.pos

    def _build_walls(self, rows, events) -> None:
        index = {n: k for k, n in enumerate(self.material_names)}
        removed_at: dict[str, float] = {}
        for e in events:
            for wid in self.cfg.resolve_walls(e.remove):
                removed_at[wid] = min(e.at, removed_at.get(wid, math.inf))
        W = self.state.W
        for k, (w, kind, g) in enumerate(rows):
            W.kind[k] = kind
            W.geo[k] = g
            v = tuple(w.velocity) + (0.0,) * (3 - len(w.velocity))
            W.base[k] = v
            W.vel[k] = v
            W.mat[k] = index[w.material]
            t_rm = w.remove_at if w.remove_at is not None else math.inf
            W.t_remove[k] = min(t_rm, removed_at.get(w.id, math.inf))
        self._build_drivers()

    def _build_drivers(self) -> None:
        """Each driven wall's driver place and parameter row (a row per config entry; all the
        rows of one wall id, e.g. a mesh's triangles, move together)."""
        cfg, st = self.cfg, self.state
        packed = []
        for row, d in enumerate(cfg.wall_drivers):
            cls = self.registry.get("wall_driver", d.kind)
            packed.append(np.asarray(cls.pack(d), float))
            for wid in cfg.resolve_walls(d.walls):
                for k, own in enumerate(self.wall_ids):
                    if own == wid:
                        st.W.drv[k] = self.driver_classes.index(cls)
                        st.W.drow[k] = row
        if packed:
            drvc = np.zeros((len(packed), max(len(c) for c in packed)))
            for row, c in enumerate(packed):
                drvc[row, :len(c)] = c
            fb = np.zeros((len(packed), N_FB))
            for k in range(len(self.wall_ids)):
                if st.W.drv[k] >= 0:
                    col = FB_LENGTH if st.W.kind[k] == K.WALL_SEGMENT else FB_AREA
                    fb[st.W.drow[k], col] += wall_size(int(st.W.kind[k]), st.W.geo[k])
            st.tab = st.tab._replace(drvc=drvc, drvfb=fb)

    def _build_tables(self) -> None:
        st = self.state
        names = self.material_names
        mats = self.cfg.materials
        rule = self.cfg.contact.friction_rule
        tab = st.tab
        for a, na in enumerate(names):
            for b, nb in enumerate(names):
                for slot, (c0, c1) in zip(SLOTS, self.coef_offsets, strict=True):
                    if c1 == c0:
                        continue
                    cls = self.submodels[slot]
                    per = self.slot_materials[slot]
                    p = self.slot_params[slot]
                    tab.coef[a, b, c0:c1] = cls.pack(p, per[na], per[nb], False)
                    tab.wcoef[a, b, c0:c1] = cls.pack(p, per[na], per[nb], True)
                    tab.rng[a, b] = max(tab.rng[a, b], cls.interaction_range(tab.coef[a, b, c0:c1]))
                    tab.wrng[a, b] = max(tab.wrng[a, b],
                                         cls.interaction_range(tab.wcoef[a, b, c0:c1]))
                tab.mu[a, b] = combine_friction(rule, mats[na].friction, mats[nb].friction)
                tab.wmu[a, b] = tab.mu[a, b]
        tab.hist_init[:] = [h.initial for h in self.history_columns]
        for k, (cls, p) in enumerate(self.particle_dampings):
            c = cls.pack(p)
            st.pdc[k, : len(c)] = c

    def _worst_pairs(self):
        """(coefficient table, material a, material b, m_eff, r_eff) of every material pair
        present, ball-ball and ball-wall, for the lightest and smallest particles of each
        material (the worst case of time steps and contact durations)."""
        P = self.state.P
        used = sorted(set(P.mat.tolist()))
        m_min = {m: float(P.mass[P.mat == m].min()) for m in used}
        r_min = {m: float(P.rad[P.mat == m].min()) for m in used}
        tab = self.state.tab
        for a in used:
            for b in used:
                yield (tab.coef, a, b, m_min[a] * m_min[b] / (m_min[a] + m_min[b]),
                       r_min[a] * r_min[b] / (r_min[a] + r_min[b]))
            for w in sorted(set(self.state.W.mat.tolist())):
                yield tab.wcoef, a, w, m_min[a], r_min[a]

    def timestep_hints(self) -> dict[str, float]:
        """The smallest time-step hint (s) of each sub-model over the material pairs present
        (lightest and smallest particles of each material), ball-ball and ball-wall."""
        hints: dict[str, float] = {}
        for slot, (c0, c1) in zip(SLOTS, self.coef_offsets, strict=True):
            cls = self.submodels.get(slot)
            if cls is None:
                continue
            for table, a, b, m, r in self._worst_pairs():
                h = cls.timestep_hint(table[a, b, c0:c1], m, r)
                if h is not None and h > 0:
                    key = f"{slot}.{cls.name}"
                    hints[key] = min(hints.get(key, math.inf), float(h))
        return hints

    def contact_duration(self, speed: float = 1.0) -> float | None:
        """The shortest undamped contact duration (s) of the normal slot's closed form at the
        approach speed ``speed`` (m/s) over the material pairs present (lightest and smallest
        particles; ball-ball and ball-wall); None if the normal slot declares none."""
        cls = self.submodels["normal"]
        c0, c1 = self.coef_offsets[0]
        durations = []
        for table, a, b, m, r in self._worst_pairs():
            found = cls.analytic_collision(table[a, b, c0:c1], m, r, speed)
            if found and found.get("t_c"):
                durations.append(found["t_c"])
        return min(durations) if durations else None

    def critical_timestep(self) -> float:
        """The smallest sub-model time-step hint (s): ``dt: auto`` is safety times this; with
        ``integration.particle_stiffness`` (the short form's preset), PFC's t_crit instead."""
        if self.cfg.integration.particle_stiffness is not None:
            return pfc_critical_timestep(self.cfg.integration.particle_stiffness,
                                         self.material_names, self.state.P)
        hints = self.timestep_hints()
        if not hints:
            raise ValueError("dt: auto needs a sub-model with a time-step hint; give "
                             "integration.dt in s")
        return min(hints.values())

    def _time_step(self) -> float:
        integ = self.cfg.integration
        if integ.dt == "auto":
            return integ.safety * self.critical_timestep()
        return float(integ.dt)

    def _init_scalars(self) -> None:
        st, cfg = self.state, self.cfg
        f, iv = st.S.f, st.S.i
        f[K.F_DT] = self.dt
        g = tuple(cfg.gravity) + (0.0,) * (3 - len(cfg.gravity))
        f[K.F_GX:K.F_GZ + 1] = g
        f[K.F_SINK] = -math.inf if cfg.domain.sink is None else cfg.domain.sink
        P = st.P
        r_min = float(P.rad.min()) if len(P.rad) else 1.0
        self.skin = cfg.integration.skin or 0.2 * r_min
        f[K.F_SKIN] = self.skin
        f[K.F_RMAX] = float(P.rad.max()) if len(P.rad) else 0.0
        f[K.F_RANGE] = float(max(st.tab.rng.max(), st.tab.wrng.max()))
        for a, name in enumerate(("periodic_x", "periodic_y", "periodic_z")):
            iv_ = getattr(cfg.domain, name)
            if iv_ is not None:
                iv[K.I_PER + a] = 1
                f[K.F_PLO + a], f[K.F_PHI + a] = iv_
        iv[K.I_REBUILD] = 1

    # -- particle order -----------------------------------------------------------------------
    def resort(self) -> None:
        """Re-order particles by cell so neighbours sit close in memory; contact lists are
        renumbered (history kept, label swaps applied with each column's on_swap factor)."""
        self.drain_events()  # events name particles by slot: hand them over before renumbering
        st = self.state
        P = st.P
        n = len(P.pos)
        if n == 0:
            return
        h = 2.0 * float(P.rad.max()) + self.skin
        cells = np.floor((P.pos - P.pos.min(axis=0)) / h).astype(np.int64)
        keys = [P.pos[:, 0]] + [cells[:, a] for a in range(self.dim)]
        order = np.lexsort(keys)
        st.S.i[K.I_RESORT_AT] = st.S.i[K.I_NREBUILDS] + self.RESORT_EVERY
        if np.array_equal(order, np.arange(n)):
            return
        new_of_old = np.empty(n, np.int64)
        new_of_old[order] = np.arange(n)
        st.P = type(P)(*(a[order].copy() for a in P))
        self.ids = self.ids[order]
        self.slot_of = new_of_old[self.slot_of]
        self._renumber_pairs(new_of_old)
        st.S.i[K.I_REBUILD] = 1
        self.resorts += 1

    def _renumber_pairs(self, new_of_old: np.ndarray) -> None:
        st = self.state
        n = int(st.S.i[K.I_NPAIRS])
        p = st.pairs
        i, j = new_of_old[p.i[:n]], new_of_old[p.j[:n]]
        swap = i > j
        lo, hi = np.where(swap, j, i), np.where(swap, i, j)
        factors = np.array([c.on_swap for c in self.history_columns])
        if len(factors):
            p.hist[:n][swap] *= factors
        p.sh[:n][swap] *= -1.0
        p.t1[:n][swap] *= -1.0  # n and t1 flip, t2 = n x t1 stays
        if p.cf.shape[1]:
            cf = p.cf[:n]
            sw = cf[swap]
            sw[:, K.CF_N:K.CF_N + 3] *= -1.0
            sw[:, K.CF_FD:K.CF_FD + 3] *= -1.0
            sw[:, [K.CF_LI, K.CF_LJ]] = sw[:, [K.CF_LJ, K.CF_LI]]
            cf[swap] = sw
        order = np.lexsort((hi, lo))
        p.i[:n], p.j[:n] = lo[order], hi[order]
        for a in (p.sh, p.act, p.hist, p.t0, p.t1, p.cf):
            a[:n] = a[:n][order]
        nw = int(st.S.i[K.I_NWPAIRS])
        q = st.wpairs
        qi = new_of_old[q.i[:nw]]
        order = np.lexsort((q.w[:nw], qi))
        q.i[:nw] = qi[order]
        for a in (q.w, q.act, q.hist, q.t0, q.t1, q.cf):
            a[:nw] = a[:nw][order]

    # -- running ------------------------------------------------------------------------------
    @property
    def time(self) -> float:
        return float(self.state.S.f[K.F_T])

    @property
    def step(self) -> int:
        return int(self.state.S.i[K.I_STEP])

    def compile(self) -> float:
        """Fuse and compile (or load from cache) the cycle; returns the seconds it took."""
        if self.kernel is not None:
            return 0.0
        t0 = time.perf_counter()
        self.kernel = fuse.cycle_module(self.selection)
        fuse.bind(self.kernel, self.state)
        self.compile_seconds = time.perf_counter() - t0
        self.compile_cached = bool(sum(self.kernel.pair_chunks.stats.cache_hits.values()))
        return self.compile_seconds

    def advance(self, n: int) -> None:
        """Run n steps, growing buffers as the cycle asks."""
        self.compile()
        numba.set_num_threads(self.threads)
        st = self.state
        st.tab.link[loop.F_THREADS] = self.threads
        iv = st.S.i
        target = self.step + n
        t0 = time.perf_counter()
        # the passes' threads take their chunks as they come free (loop.GRAB)
        chunksize = numba.set_parallel_chunksize(1)
        try:
            self._run_to(target, st, iv)
        finally:
            numba.set_parallel_chunksize(chunksize)
        self.wall_seconds += time.perf_counter() - t0
        if iv[K.I_LOST]:
            raise RuntimeError(f"{iv[K.I_LOST]} active contacts vanished at a neighbour-list "
                               "rebuild (an engine bug: please report it with the config)")

    def _run_to(self, target: int, st, iv) -> None:
        """The cycle to step ``target``, growing buffers and handling its stops."""
        while self.step < target:
            loop.run_chunk(target - self.step, *st.args())
            status = int(iv[K.I_STATUS])
            if status == K.STATUS_DONE:
                continue
            needed = int(iv[K.I_NEEDED])
            if status == K.STATUS_GROW_PAIRS:
                st.grow_pairs(needed)
            elif status == K.STATUS_GROW_WPAIRS:
                st.grow_wall_pairs(needed)
            elif status == K.STATUS_GROW_CELLS:
                st.grow_cells(needed)
            elif status == K.STATUS_RESORT:
                self.resort()
            elif status == K.STATUS_EVENTS_FULL:
                if st.S.i[K.I_NEVENTS] == 0:
                    st.grow_events(len(st.pairs.i) + len(st.wpairs.i) + 16)
                self.drain_events()
            elif status == K.STATUS_BOX_TOO_SMALL:
                raise ValueError(
                    "periodic box too small: each periodic length must hold at least 3 cells of "
                    f"2*r_max + skin = {2 * st.S.f[K.F_RMAX] + self.skin:.4g} m")
            else:
                raise RuntimeError(f"cycle stopped with unknown status {status}")

    def drain_events(self) -> None:
        """Hand the recorded contact events (rows EV_*, engine/layout.py) to the diagnostics
        that asked for them, and empty the buffer."""
        S = self.state.S
        n = int(S.i[K.I_NEVENTS])
        if n == 0:
            return
        batch = S.ev[:n].copy()
        S.i[K.I_NEVENTS] = 0
        for d in self.diagnostics:
            if "contact_events" in d.requires:
                d.on_events(self, batch)

    # -- read-outs ----------------------------------------------------------------------------
    def wall_names(self) -> list[str]:
        """Wall ids, then wall group names."""
        return list(dict.fromkeys(self.wall_ids)) + sorted(self.cfg.wall_groups())

    def segments_of(self, name: str) -> np.ndarray:
        """Rows of bundle W (a 2D wall's segments, a 3D wall's primitives) of a wall group,
        or else of a wall id (as the config resolves them)."""
        try:
            ids = set(self.cfg.resolve_walls([name]))
        except ValueError:
            raise ValueError(f"unknown wall or group '{name}' (known: "
                             f"{', '.join(self.wall_names()) or 'none'})") from None
        return np.array([k for k, w in enumerate(self.wall_ids) if w in ids], np.int64)

    def wall_forces(self) -> np.ndarray:
        """(rows of W, D): the particles' force on each wall row at the last force evaluation
        (N)."""
        return self.state.W.frc[:, : self.dim]

    def contact_network(self) -> dict[str, np.ndarray]:
        """The active contacts at the last force evaluation, particles by slot: ball-ball
        ``i``, ``j`` (i < j), ``shift`` (D, m: j's periodic image is at pos[j] + shift) and
        ``force`` (D, N, on i; -force on j); ball-wall ``wall_i``, ``wall_row`` (row of bundle
        W) and ``wall_force`` (D, N, on the particle). Ball-ball forces are stored only for a
        diagnostic that ``requires`` "contact_forces"."""
        st = self.state
        n = int(st.S.i[K.I_NPAIRS])
        nw = int(st.S.i[K.I_NWPAIRS])
        if not self.selection.forces:
            raise RuntimeError("contact forces are stored only for a diagnostic that "
                               "requires 'contact_forces'")
        act = st.pairs.act[:n] != 0
        wact = st.wpairs.act[:nw] != 0
        return {"i": st.pairs.i[:n][act], "j": st.pairs.j[:n][act],
                "shift": st.pairs.sh[:n][act],
                "force": st.pairs.cf[:n, K.CF_F:K.CF_F + self.dim][act],
                "wall_i": st.wpairs.i[:nw][wact], "wall_row": st.wpairs.w[:nw][wact],
                "wall_force": st.wpairs.wf[:nw, : self.dim][wact]}

    def energies(self) -> dict[str, float]:
        """Energy terms (J) at the last force evaluation, time-centred (docs/physics.md)."""
        S = self.state.S
        acc, last = S.en_acc, S.en_last

        def centred(k):
            return float(acc[k] - 0.5 * last[k])

        e = {
            "kinetic": float(S.en_state[K.ES_KINETIC]),
            "strain": float(S.en_state[K.ES_STRAIN]),
            "slip": float(acc[K.E_SLIP]),
            "normal_loss": float(acc[K.E_NORMAL]),
            "dashpot": centred(K.E_DASHPOT) + float(acc[K.E_SLOT_DAMP]),
            "local_damping": centred(K.E_LOCAL),
            "gravity_work": centred(K.E_GRAVITY),
            "wall_work": centred(K.E_WALLS),
            "constraint_work": centred(K.E_CONSTRAINT),
        }
        e["balance"] = (e["kinetic"] + e["strain"] + e["slip"] + e["normal_loss"] + e["dashpot"]
                        + e["local_damping"] - e["gravity_work"] - e["wall_work"]
                        - e["constraint_work"])
        return e

    def kinetic_energy(self) -> float:
        """Kinetic energy from the current half-step velocities (J)."""
        P = self.state.P
        return float(0.5 * np.sum(P.mass * np.sum(P.vel**2, axis=1))
                     + 0.5 * np.sum(P.inertia * np.sum(P.omg**2, axis=1)))
