"""Python side of a run: build the state from a config, fuse the kernel, drive the chunks.

Nothing here runs per particle or per contact: the cycle is the fused njit kernel; this class
schedules it in chunks between diagnostic samples, enlarges buffers when the kernel asks, and
drains contact events to the diagnostics that want them.
"""
from __future__ import annotations

import math
import time

import numba
import numpy as np

from granflow.engine import codegen
from granflow.engine.layout import (
    E_CONSTRAINT,
    E_DASHPOT,
    E_GRAVITY,
    E_LOCAL,
    E_SLIP,
    E_WALLS,
    ES_KINETIC,
    ES_STRAIN,
    F_DT,
    F_GX,
    F_GY,
    F_MU_ROLL,
    F_PX_HI,
    F_PX_LO,
    F_PY_HI,
    F_PY_LO,
    F_RANGE,
    F_RMAX,
    F_SINK_Y,
    F_SKIN,
    F_T,
    FB_LENGTH,
    FIX_SPIN,
    FIX_VX,
    FIX_VY,
    I_LOST,
    I_NEEDED,
    I_NEVENTS,
    I_NPAIRS,
    I_NREBUILDS,
    I_NWPAIRS,
    I_PER_X,
    I_PER_Y,
    I_REBUILD,
    I_RESORT_AT,
    I_STATUS,
    I_STEP,
    STATUS_BOX_TOO_SMALL,
    STATUS_DONE,
    STATUS_EVENTS_FULL,
    STATUS_GROW_CELLS,
    STATUS_GROW_PAIRS,
    STATUS_GROW_WPAIRS,
    STATUS_RESORT,
)
from granflow.engine.run_loop import (  # noqa: F401 - re-exported for the engine's users
    FIRST_CHECKPOINT_AFTER,
    STOP_SIGNALS,
    RunInterrupted,
    RunLoop,
    set_mass_and_inertia,
    step_count,
)
from granflow.engine.state import EngineState
from granflow.laws.mixing import combine_friction
from granflow.plugin_api.registry import Registry, get_registry

_FIX_BITS = {"vx": FIX_VX, "vy": FIX_VY, "spin": FIX_SPIN}


def _padded(rows: list[np.ndarray]) -> np.ndarray:
    width = max([len(r) for r in rows] + [1])
    out = np.zeros((max(len(rows), 1), width))
    for k, r in enumerate(rows):
        out[k, : len(r)] = r
    return out


class Simulation(RunLoop):
    """One experiment, ready to run: ``Simulation(cfg).run()``.

    ``restore``: a checkpoint (``granflow.io.checkpoint.load``) of this same config to continue
    from, bit for bit. A config with ``start_from`` takes its particles, contacts and walls
    from a checkpoint of another run instead: pass that one, loaded, as ``start``
    (``granflow.experiment.build_simulation`` loads it). The engine does not read files: a
    saved state is any object with ``particle_arrays(material_index)`` and
    ``adopt(sim, full)`` (:class:`granflow.io.checkpoint.Saved`).
    """

    def __init__(self, cfg, registry: Registry | None = None, restore=None, start=None):
        cfg = cfg.as_written()  # a short-form config translated into slots: its written form
        self.cfg = cfg
        self.registry = registry or get_registry()
        reg = self.registry
        self.law = reg.get("contact_model", cfg.contact_model.kind)
        self.law_params = cfg.contact_model
        damping = [(reg.get("damping", d.kind), d) for d in cfg.damping]
        self.dashpots = [(c, p) for c, p in damping if c.scope == "contact"]
        self.particle_dampings = [(c, p) for c, p in damping if c.scope == "particle"]
        driver_classes: list[type] = []
        for d in cfg.wall_drivers:
            c = reg.get("wall_driver", d.kind)
            if c not in driver_classes:
                driver_classes.append(c)
        diag_classes = [reg.get("diagnostic", d.kind) for d in cfg.diagnostics]
        needs = set().union(*[c.capabilities(p) for c, p in zip(diag_classes, cfg.diagnostics,
                                                                  strict=True)])
        self.selection = codegen.Selection(
            contact_model=self.law,
            dashpots=tuple(c for c, _ in self.dashpots),
            particle_dampings=tuple(c for c, _ in self.particle_dampings),
            wall_drivers=tuple(driver_classes),
            energy="energy" in needs,
            events="contact_events" in needs,
            rolling=cfg.contact_model.rolling_friction > 0.0,
        )
        self.material_names = list(cfg.materials)
        self._law_materials = {
            name: self.law.MaterialParams.model_validate(m.model_extra or {})
            for name, m in cfg.materials.items()
        }
        self.walls = cfg.all_walls()
        self.regions = cfg.geometry.regions() if cfg.geometry is not None else {}
        self.generation = None  # the GenerationResult when particles were generated
        n_segments = sum(len(w.points) - 1 for w in self.walls)
        saved = restore
        if start is not None and cfg.start_from is None:
            raise ValueError("start= is the loaded checkpoint of the config's start_from, but "
                             "this config has no start_from")
        if saved is None and cfg.start_from is not None:
            if start is None:
                raise ValueError(f"the config starts from {cfg.start_from.checkpoint}: pass it, "
                                 "loaded (granflow.io.checkpoint.load), as start=, or build the "
                                 "run with granflow.experiment.build_simulation(cfg)")
            saved = start
        particles = self._particle_arrays(saved)
        # history: the contact model's columns, then the engine's rolling torque if enabled
        width = len(self.law.history) + (1 if self.selection.rolling else 0)
        self.state = st = EngineState(len(particles["rad"]), n_segments, width,
                                      energy=self.selection.energy, events=self.selection.events,
                                      n_driver_rows=len(cfg.wall_drivers))
        self._build_particles(particles)
        self._build_walls(driver_classes)
        self.tables = self._build_tables()
        st.hist_init[: len(self.law.history)] = [h.initial for h in self.law.history]
        self.dt = self._time_step()
        integ = cfg.integration
        self.n_steps = step_count(integ, self.dt)
        self._init_scalars()
        self.threads = self._thread_count(cfg.threads)
        self.ids = np.arange(len(st.pos))      # config index of the particle in each slot
        self.slot_of = np.arange(len(st.pos))  # slot of each config index
        self.resorts = 0
        self.kernel = None
        self.compile_seconds: float | None = None
        self.compile_cached = False
        self.wall_seconds = 0.0
        self.out = None  # the run's output writer, set by run_experiment
        self.stop_reason: str | None = None
        self.started = False  # diagnostics started (a restored run is already started)
        self.next_sample: list[int | None] = []
        self.diagnostics = [c(p, self) for c, p in zip(diag_classes, cfg.diagnostics, strict=True)]
        if saved is not None:
            saved.adopt(self, full=restore is not None)

    # -- building -----------------------------------------------------------------------------
    def _particle_arrays(self, saved) -> dict[str, np.ndarray]:
        """Particle positions, velocities, radii, material indices and fixity bits from the
        config's source: the list, the generator, or a saved state (in its slot order)."""
        cfg = self.cfg
        index = {n: k for k, n in enumerate(self.material_names)}
        if saved is not None:
            return saved.particle_arrays(index)
        if cfg.generate is not None:
            from granflow.geometry.generate import generate

            g = self.generation = generate(cfg.generate, self.regions)
            n = len(g.x)
            return {"pos": np.column_stack([g.x, g.y]), "vel": np.zeros((n, 2)),
                    "omg": np.zeros(n), "rad": np.asarray(g.r_final, float),
                    "mat": np.full(n, index[cfg.generate.material], np.int64),
                    "fix": np.zeros(n, np.int64)}
        ps = cfg.particles
        return {"pos": np.array([(p.x, p.y) for p in ps], float).reshape(-1, 2),
                "vel": np.array([(p.vx, p.vy) for p in ps], float).reshape(-1, 2),
                "omg": np.array([p.spin for p in ps], float),
                "rad": np.array([p.radius for p in ps], float),
                "mat": np.array([index[p.material] for p in ps], np.int64),
                "fix": np.array([sum(_FIX_BITS[f] for f in set(p.fix)) for p in ps], np.int64)}

    def _build_particles(self, pa: dict[str, np.ndarray]) -> None:
        cfg, st = self.cfg, self.state
        for name in ("pos", "vel", "omg", "rad", "mat", "fix"):
            getattr(st, name)[:] = pa[name]
        set_mass_and_inertia(cfg, self.material_names, st.rad, st.mat, st.mass, st.inertia)
        st.pos_ref[:] = st.pos

    def _build_walls(self, driver_classes: list[type]) -> None:
        cfg = self.cfg
        index = {n: k for k, n in enumerate(self.material_names)}
        segs = []
        self.segment_wall: list[str] = []
        for w in self.walls:
            for a, b in zip(w.points[:-1], w.points[1:], strict=True):
                segs.append((w, a, b))
                self.segment_wall.append(w.id)
        st = self.state
        driver_rows = []
        by_id: dict[str, tuple[int, int]] = {}
        for d in cfg.wall_drivers:
            cls = self.registry.get("wall_driver", d.kind)
            row = len(driver_rows)
            driver_rows.append(cls.pack(d))
            for wid in cfg.resolve_walls(d.walls):
                by_id[wid] = (driver_classes.index(cls), row)
        removed_at: dict[str, float] = {}
        for e in cfg.events:
            for wid in cfg.resolve_walls(e.remove):
                removed_at[wid] = min(e.at, removed_at.get(wid, math.inf))
        for k, (w, a, b) in enumerate(segs):
            st.wa[k] = a
            st.wb[k] = b
            st.wbase[k] = w.velocity
            st.wmat[k] = index[w.material]
            if w.remove_at is not None:
                st.wt_remove[k] = w.remove_at
            if w.id in removed_at:
                st.wt_remove[k] = min(st.wt_remove[k], removed_at[w.id])
            if w.id in by_id:
                st.wdrv_kind[k], st.wdrv_row[k] = by_id[w.id]
                st.drv_fb[st.wdrv_row[k], FB_LENGTH] += math.hypot(b[0] - a[0], b[1] - a[1])
        self.driver_coeff = _padded(driver_rows)

    def wall_names(self) -> list[str]:
        """Wall ids, then wall group names."""
        return list(dict.fromkeys(self.segment_wall)) + sorted(self.cfg.wall_groups())

    def segments_of(self, name: str) -> np.ndarray:
        """Segment indices of a wall group, or else of a wall id (as the config resolves them)."""
        try:
            ids = set(self.cfg.resolve_walls([name]))
        except ValueError:
            raise ValueError(f"unknown wall or group '{name}' (known: "
                             f"{', '.join(self.wall_names()) or 'none'})") from None
        return np.array([k for k, w in enumerate(self.segment_wall) if w in ids], np.int64)

    def _build_tables(self) -> tuple:
        names = self.material_names
        nm = len(names)
        mats = self.cfg.materials
        lm = self._law_materials
        rule = self.law_params.friction_rule
        width = len(self.law.pack(self.law_params, lm[names[0]], lm[names[0]], False))
        cm_c = np.zeros((nm, nm, width))
        cm_wc = np.zeros((nm, nm, width))
        mu_t = np.zeros((nm, nm))
        rng_t = np.zeros((nm, nm))
        rng_wt = np.zeros((nm, nm))
        for a, na in enumerate(names):
            for b, nb in enumerate(names):
                cm_c[a, b] = self.law.pack(self.law_params, lm[na], lm[nb], False)
                cm_wc[a, b] = self.law.pack(self.law_params, lm[na], lm[nb], True)
                mu_t[a, b] = combine_friction(rule, mats[na].friction, mats[nb].friction)
                rng_t[a, b] = self.law.interaction_range(cm_c[a, b])
                rng_wt[a, b] = self.law.interaction_range(cm_wc[a, b])
        for r in (rng_t, rng_wt):
            if (r < 0).any():
                raise ValueError(f"contact model '{self.law.name}' declared a negative range")
        dpc = _padded([c.pack(p) for c, p in self.dashpots])
        pdc = _padded([c.pack(p) for c, p in self.particle_dampings])
        self.coeff = {"ball": cm_c, "wall": cm_wc, "mu": mu_t}
        # one friction table serves ball-ball and ball-wall pairs (the same combination rule)
        return (cm_c, cm_wc, mu_t, mu_t, rng_t, rng_wt, dpc, pdc, self.driver_coeff)

    def critical_timestep(self) -> float:
        """PFC's t_crit = min over particles of sqrt(m / k_particle) (s)."""
        st = self.state
        k = np.array([self.law.particle_stiffness(self._law_materials[n])
                      for n in self.material_names])
        return float(np.min(np.sqrt(st.mass / k[st.mat])))

    def _time_step(self) -> float:
        integ = self.cfg.integration
        if integ.dt == "auto":
            return integ.safety * self.critical_timestep()
        return float(integ.dt)

    def _init_scalars(self) -> None:
        st, cfg = self.state, self.cfg
        f, i = st.sim_f, st.sim_i
        f[F_DT] = self.dt
        f[F_MU_ROLL] = cfg.contact_model.rolling_friction
        f[F_SINK_Y] = -math.inf if cfg.domain.sink_y is None else cfg.domain.sink_y
        f[F_GX], f[F_GY] = cfg.gravity
        r_min = float(st.rad.min())
        self.skin = cfg.integration.skin or 0.2 * r_min
        f[F_SKIN] = self.skin
        f[F_RMAX] = float(st.rad.max())
        f[F_RANGE] = float(max(self.tables[4].max(), self.tables[5].max()))
        if cfg.domain.periodic_x is not None:
            i[I_PER_X] = 1
            f[F_PX_LO], f[F_PX_HI] = cfg.domain.periodic_x
        if cfg.domain.periodic_y is not None:
            i[I_PER_Y] = 1
            f[F_PY_LO], f[F_PY_HI] = cfg.domain.periodic_y
        i[I_REBUILD] = 1
        st.wvel[:] = st.wbase  # walls move with their velocity at t = -dt/2 .. dt/2


    # -- particle order -----------------------------------------------------------------------
    def resort(self) -> None:
        """Re-order particles by cell (rows of 2 r_max cells) so neighbours sit close in
        memory; the contact lists are renumbered, not rebuilt, so no history is lost. Results
        stay those of the same physics (sums may round differently). Runs re-sort at the start
        and then every RESORT_EVERY rebuilds, when the kernel stops for it (STATUS_RESORT)."""
        st = self.state
        self.drain_events()
        n = len(st.pos)
        h = 2.0 * float(st.rad.max()) + self.skin
        cx = np.floor((st.pos[:, 0] - st.pos[:, 0].min()) / h).astype(np.int64)
        cy = np.floor((st.pos[:, 1] - st.pos[:, 1].min()) / h).astype(np.int64)
        order = np.lexsort((st.pos[:, 0], cx, cy))
        st.sim_i[I_RESORT_AT] = st.sim_i[I_NREBUILDS] + self.RESORT_EVERY
        if np.array_equal(order, np.arange(n)):
            return
        new_of_old = np.empty(n, np.int64)
        new_of_old[order] = np.arange(n)
        for name in ("pos", "vel", "omg", "frc", "trq", "rad", "mass", "inertia", "mat", "fix",
                     "pos_ref", "vel_old", "omg_old", "fdamp"):
            setattr(st, name, getattr(st, name)[order].copy())
        self.ids = self.ids[order]
        self.slot_of = new_of_old[self.slot_of]
        self._renumber_pairs(new_of_old)
        st.sim_i[I_REBUILD] = 1  # rebuild cells, lists and the per-particle index
        self.resorts += 1

    def _renumber_pairs(self, new_of_old: np.ndarray) -> None:
        st = self.state
        n = int(st.sim_i[I_NPAIRS])
        p = st.pairs
        i, j = new_of_old[p["i"][:n]], new_of_old[p["j"][:n]]
        swap = i > j
        lo, hi = np.where(swap, j, i), np.where(swap, i, j)
        # swapping the labels flips the normal and the tangent together: the local-frame
        # history (normal and tangential force components) is unchanged, the image shift flips
        p["sh"][:n][swap] *= -1.0
        if self.selection.rolling:  # the rolling torque acts on i: it flips with the labels
            p["hist"][:n, -1][swap] *= -1.0
        if p["nrm"].shape[1]:
            p["nrm"][:n][swap] *= -1.0
        order = np.lexsort((hi, lo))
        p["i"][:n], p["j"][:n] = lo[order], hi[order]
        for key in ("sh", "act", "hist", "t0", "tf", "cf", "nrm"):
            p[key][:n] = p[key][:n][order]
        nw = int(st.sim_i[I_NWPAIRS])
        q = st.wpairs
        qi = new_of_old[q["i"][:nw]]
        order = np.lexsort((q["w"][:nw], qi))
        q["i"][:nw] = qi[order]
        for key in ("w", "act", "hist", "t0", "tf", "cf", "nrm"):
            q[key][:nw] = q[key][:nw][order]


    # -- running ------------------------------------------------------------------------------
    @property
    def time(self) -> float:
        return float(self.state.sim_f[F_T])

    @property
    def step(self) -> int:
        return int(self.state.sim_i[I_STEP])

    def compile(self) -> float:
        """Fuse and compile (or load from cache) the kernel; returns the seconds it took."""
        if self.kernel is not None:
            return 0.0
        t0 = time.perf_counter()
        self.kernel = codegen.kernel_module(self.selection)
        self.kernel.run_chunk(0, *self.state.kernel_args(self.tables))
        self.compile_seconds = time.perf_counter() - t0
        self.compile_cached = bool(sum(self.kernel.run_chunk.stats.cache_hits.values()))
        return self.compile_seconds

    def advance(self, n: int) -> None:
        """Run n steps, growing buffers and draining events as the kernel asks."""
        self.compile()
        numba.set_num_threads(self.threads)
        st = self.state
        target = self.step + n
        t0 = time.perf_counter()
        while self.step < target:
            self.kernel.run_chunk(target - self.step, *st.kernel_args(self.tables))
            status = int(st.sim_i[I_STATUS])
            if status == STATUS_DONE:
                continue
            needed = int(st.sim_i[I_NEEDED])
            if status == STATUS_GROW_PAIRS:
                st.grow_pairs(needed)
            elif status == STATUS_GROW_WPAIRS:
                st.grow_wall_pairs(needed)
            elif status == STATUS_GROW_CELLS:
                st.grow_cells(needed)
            elif status == STATUS_EVENTS_FULL:
                if st.sim_i[I_NEVENTS] == 0:
                    st.grow_events(len(st.pairs["i"]) + len(st.wpairs["i"]) + 16)
                self.drain_events()
            elif status == STATUS_RESORT:
                self.resort()
            elif status == STATUS_BOX_TOO_SMALL:
                raise ValueError(
                    "periodic box too small: each periodic length must hold at least 3 cells of "
                    f"2*r_max + skin = {2 * st.sim_f[F_RMAX] + self.skin:.4g} m")
            else:
                raise RuntimeError(f"kernel stopped with unknown status {status}")
        self.wall_seconds += time.perf_counter() - t0
        if st.sim_i[I_LOST]:
            raise RuntimeError(f"{st.sim_i[I_LOST]} active contacts vanished at a neighbour-list "
                               "rebuild (an engine bug: please report it with the config)")

    def drain_events(self) -> None:
        st = self.state
        n = int(st.sim_i[I_NEVENTS])
        if n == 0:
            return
        batch = st.events[:n].copy()
        st.sim_i[I_NEVENTS] = 0
        for d in self.diagnostics:
            if "contact_events" in d.requires:
                d.on_events(self, batch)

    # -- read-outs ----------------------------------------------------------------------------
    def wall_forces(self) -> np.ndarray:
        """(segments, 2): the particles' force on each wall segment at the last force
        evaluation (N)."""
        return self.state.wfrc

    def contact_network(self) -> dict[str, np.ndarray]:
        """The active contacts at the last force evaluation, particles by slot: ball-ball
        ``i``, ``j``, ``shift`` (m: j's periodic image is at pos[j] + shift) and ``force``
        (N, on i); ball-wall ``wall_i``, ``wall_row`` (segment) and ``wall_force`` (N, on the
        particle)."""
        st = self.state
        n = int(st.sim_i[I_NPAIRS])
        nw = int(st.sim_i[I_NWPAIRS])
        act = st.pairs["act"][:n] != 0
        wact = st.wpairs["act"][:nw] != 0
        return {"i": st.pairs["i"][:n][act], "j": st.pairs["j"][:n][act],
                "shift": st.pairs["sh"][:n][act], "force": st.pf[:n, 0:2][act],
                "wall_i": st.wpairs["i"][:nw][wact], "wall_row": st.wpairs["w"][:nw][wact],
                "wall_force": st.wf[:nw, 0:2][wact]}

    def energies(self) -> dict[str, float]:
        """Energy terms (J) at the last force evaluation, time-centred (see engine/energy.py)."""
        st = self.state
        acc, last = st.en_acc, st.en_last

        def centred(k):
            return float(acc[k] - 0.5 * last[k])

        e = {
            "kinetic": float(st.en_state[ES_KINETIC]),
            "strain": float(st.en_state[ES_STRAIN]),
            "slip": float(acc[E_SLIP]),
            "dashpot": centred(E_DASHPOT),
            "local_damping": centred(E_LOCAL),
            "gravity_work": centred(E_GRAVITY),
            "wall_work": centred(E_WALLS),
            "constraint_work": centred(E_CONSTRAINT),
        }
        e["balance"] = (e["kinetic"] + e["strain"] + e["slip"] + e["dashpot"]
                        + e["local_damping"] - e["gravity_work"] - e["wall_work"]
                        - e["constraint_work"])
        return e

    def kinetic_energy(self) -> float:
        """Kinetic energy from the current half-step velocities (J)."""
        st = self.state
        return float(0.5 * np.sum(st.mass * np.sum(st.vel**2, axis=1))
                     + 0.5 * np.sum(st.inertia * st.omg**2))
