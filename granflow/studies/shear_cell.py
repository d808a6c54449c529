"""A simulated vibrating Jenike shear tester (thesis chapter 3, method B) on the 3D slot engine.

The cell is a periodic shear box: periodic in the shear direction x and in the vibration
direction y, between a rough base and a rough lid. ``wall_shape: sawtooth`` (the default) makes
each a sawtooth of triangles (granflow.geometry.sawtooth: ridges along y, ``tooth_height`` 1 d
high every ``tooth_pitch`` 2 d), with the powder's own friction: the particles in the grooves
move with the wall, so the sample fails inside the bulk. It relies on walls repeating with the
period (a ridge that crosses the boundary keeps its contacts) and on mesh contacts merging at
shared edges (docs/physics.md, section 8). ``wall_shape: plane`` gives the first cell's flat
planes, rough by a ball-wall friction ``wall_friction`` (2.0) alone; their first layer slipped by
0.06-0.28 of the lid's speed. The ``shear_cell`` diagnostic measures that slip (``slip_lid``,
``slip_base``). Glued particles would do for the base, but a particle's ``fix`` bits hold its
velocity constant, so they cannot follow the lid's servo or vibrate with the cell.

The lid is moved by the ``shear_lid`` driver (normal servo, staged shear, vibration), the base by
a ``sinusoidal`` driver in y: the whole cell vibrates in phase. The procedure of one trial:

    0 consolidation   servo to sigma_pre, no shear            (the thesis' twists: none)
    1 pre-shear       shear at v_shear under sigma_pre         to the steady state
    2 unload          shear servo to tau = 0, normal servo to sigma_shear
    3 shear           shear at failure_speed v_shear under sigma_shear, to failure (the peak)

with vibration at ``frequency``, ``v_peak`` from the start of pre-shear on (method B). The
``shear_cell`` diagnostic records tau(t), sigma(t), the lid's dilation and the stage summaries;
:func:`trial_table` writes the trials of a locus in the yield-locus table layout that
``granflow shear`` reads (kPa).

Scaling (the real powder, d50 = 1.6 um, is out of reach; docs/studies/shear-cell.md): lengths
in the particle diameter d, stresses in sigma_ref, so the material is fixed by dimensionless
numbers that do not depend on d:

    kappa = k1 / (sigma_ref d)                 stiffness: overlaps ~ d / kappa
    k2/k1, kc/k1, kt/k1, mu, mu_r, phi_f       the Luding law's shape
    coh0  = f0 / (sigma_ref d^2)               constant adhesion over the contact force scale
    I     = gamma_dot d sqrt(rho / sigma_pre)  inertial number of the shear (quasi-static < 1e-2)

The granular Bond number Bo = f_coh / (m g) is then Bo = coh_eff sigma_ref / (rho g d pi/6):
with d = 1 mm about 200 coh_eff, against about 4e5 for limestone's van der Waals force, so it is
not matched; what gravity does in the cell is set by rho g H / sigma (about 0.06 in the thesis'
cell and in this one), which is matched. Units SI unless a name says otherwise.
"""
from __future__ import annotations

import csv
import math
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from typing import Any

import yaml

from granflow.geometry.sawtooth import sawtooth_triangles

LIMESTONE_DENSITY = 2714.0  # kg/m^3, thesis Table 3 (solid density)
LIMESTONE_D50 = 1.6e-6  # m, thesis Table 3
SIGMA_REF = 2650.0  # Pa: YL1's pre-shear normal stress (thesis Table A2)
# thesis Tables A2/A3 (kPa): pre-shear and shear normal stresses of the two loci
THESIS_LOCI = {1: (2.650, (2.232, 1.810, 1.390, 1.111)),
               2: (4.051, (3.352, 2.514, 1.813, 1.533))}


WALL_SHAPES = ("plane", "sawtooth")


@dataclass(frozen=True)
class ShearCellSpec:
    """One trial of the simulated tester, in the scaled units of the module docstring."""

    sigma_pre: float = SIGMA_REF  # Pa
    sigma_shear: float = 0.75 * SIGMA_REF  # Pa
    v_peak: float = 0.0  # m/s
    frequency: float = 50.0  # Hz
    # geometry, in particle diameters d
    d: float = 1.0e-3  # m, mean diameter
    polydispersity: float = 0.2  # radii uniform in d/2 (1 -+ this)
    box_x: float = 6.0
    box_y: float = 6.0
    height: float = 10.0  # sample height after consolidation (estimate, sets the count)
    solid_fraction: float = 0.5  # expected after consolidation (sets the count)
    # material
    density: float = LIMESTONE_DENSITY
    sigma_ref: float = SIGMA_REF  # Pa, the stress scale of the material's numbers
    kappa: float = 1000.0
    k2_k1: float = 5.0
    kc_k1: float = 1.0
    kt_k1: float = 0.5
    coh0: float = 0.0
    phi_f: float | None = None
    friction: float = 0.5
    wall_friction: float = 0.5  # ball-wall contacts (planes: 2.0 makes them rough)
    # walls: "sawtooth" (ridges along y of triangles, granflow.geometry.sawtooth) or "plane"
    # (flat, rough by wall_friction only); tooth sizes in d
    wall_shape: str = "sawtooth"
    tooth_height: float = 1.0
    tooth_pitch: float = 2.0
    tooth_piece: float = 2.0  # the triangles' length along y (at most)
    mu_r: float = 0.1
    beta_n: float = 0.1
    # procedure
    inertial_number: float = 5e-3
    consolidation_time: float = 150.0  # in t_sigma = d sqrt(rho / sigma_pre)
    preshear_strain: float = 4.0  # tau levels off near 2.5 in the 12 d cell (shear-cell.md)
    unload_time: float = 50.0  # in t_sigma
    shear_strain: float = 0.25
    max_speed: float = 0.03  # in sqrt(sigma_pre / rho)
    approach_speed: float = 0.1  # m/s: the lid's speed down to the loose packing
    gain_factor: float = 0.45  # servo gain = gain_factor d^2 / (k_contact dt): see ``gain``
    lid_contacts: float = 0.45  # contacts per d^2 on the lid (measured: 0.42-0.5, sawtooth)
    failure_speed: float = 0.5  # the shear stage's speed over the pre-shear's (see ``gain``)
    dt_factor: float = 0.12  # dt = dt_factor sqrt(m_min / k_contact)
    seed: int = 1
    samples: int = 1500  # shear_cell samples over the run
    extra: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self):
        if not self.failure_speed > 0.0:
            raise ValueError(f"ShearCellSpec.failure_speed must be > 0 (got {self.failure_speed})")
        if self.wall_shape not in WALL_SHAPES:
            raise ValueError(f"ShearCellSpec.wall_shape: {self.wall_shape!r} is not one of "
                             f"{', '.join(WALL_SHAPES)}")

    # -- derived quantities ------------------------------------------------------------------
    @property
    def box(self) -> tuple[float, float]:
        """Periodic lengths (m) in x and y."""
        return self.box_x * self.d, self.box_y * self.d

    @property
    def area(self) -> float:
        lx, ly = self.box
        return lx * ly

    @property
    def crest(self) -> float:
        """Height of the base's crests above z = 0 (m): its valleys are at z = 0."""
        return self.tooth_height * self.d if self.wall_shape == "sawtooth" else 0.0

    @property
    def t_sigma(self) -> float:
        """Time scale d sqrt(rho / sigma_pre) (s)."""
        return self.d * math.sqrt(self.density / self.sigma_pre)

    @property
    def k1(self) -> float:
        """Particle loading stiffness (N/m; contacts take two in series)."""
        return self.kappa * self.sigma_ref * self.d

    @property
    def f0(self) -> float:
        return self.coh0 * self.sigma_ref * self.d**2

    @property
    def r_range(self) -> tuple[float, float]:
        r = 0.5 * self.d
        return r * (1.0 - self.polydispersity), r * (1.0 + self.polydispersity)

    @property
    def dt(self) -> float:
        rlo = self.r_range[0]
        m_min = self.density * 4.0 / 3.0 * math.pi * rlo**3
        k_contact = self.k1 * self.k2_k1  # the stiffest branch of a ball-wall contact (series
        # with a wall of the same material halves it: a margin)
        return self.dt_factor * math.sqrt(m_min / k_contact)

    @property
    def gain(self) -> float:
        """Normal servo gain g (m/(s Pa)): gain_factor d^2 / (k_w dt), k_w = k2/2 the stiffest
        branch of a ball-wall contact (two springs in series).

        The rule (docs/studies/shear-cell.md, "The servo"): the proportional servo lags a lid
        that has to rise at a dilation rate zdot by sigma - sigma_target = zdot / g, so the gain
        should be as large as the two stability limits of ``shear_lid`` allow
        (:meth:`servo_factors`: stiffness g k_w n_c dt / A < 0.5 and dashpot g c_n n_c / A < 1,
        n_c the lid's contacts), and the shear stage, where the sample dilates through failure
        at zdot of about 0.1-0.2 of the shear speed, runs ``failure_speed`` times slower than
        the pre-shear. Measured on the small cell (264 spheres): 1, 2, 4 and 8 times the gain
        of gain_factor 0.15 gave sigma fluctuations of 90, 40, 30 and 200 Pa in the shear
        stage; at 8 times the dashpot factor is 1.6 and the servo rattles.

        The shear servo (the unload stage) has the same gain: on a sawtooth a shear motion of
        the lid presses its 45-degree faces, so it meets the contacts' normal stiffness and
        dashpot too (with 9 times this gain, the first cell's 0.25 A / d^2 times, it rattled
        between +-max_speed every step and stopped short of tau = 0)."""
        return self.gain_factor * self.d**2 / (0.5 * self.k1 * self.k2_k1 * self.dt)

    def servo_factors(self) -> dict[str, float]:
        """The normal servo's two stability factors (``shear_lid``'s rule) for ``lid_contacts``
        contacts per d^2 on the lid: ``stiffness`` g k_w n_c dt / A (keep below 0.5) and
        ``dashpot`` g c_n n_c / A with c_n = 2 beta_n sqrt(m k_w) of a mean sphere (below 1)."""
        k_w = 0.5 * self.k1 * self.k2_k1
        m = self.density * math.pi / 6.0 * self.d**3
        per_area = self.lid_contacts / self.d**2  # n_c / A
        c_n = 2.0 * self.beta_n * math.sqrt(m * k_w)
        return {"stiffness": self.gain * k_w * per_area * self.dt,
                "dashpot": self.gain * c_n * per_area}

    @property
    def v_shear(self) -> float:
        """Shear speed (m/s) for the inertial number over the sample height."""
        gamma_dot = self.inertial_number / self.t_sigma
        return gamma_dot * self.height * self.d

    @property
    def stage_ends(self) -> tuple[float, float, float, float]:
        """End times (s) of consolidation, pre-shear, unloading and shear."""
        t0 = self.consolidation_time * self.t_sigma
        t1 = t0 + self.preshear_strain * self.height * self.d / self.v_shear
        t2 = t1 + self.unload_time * self.t_sigma
        t3 = t2 + self.shear_strain * self.height * self.d / (self.v_shear * self.failure_speed)
        return t0, t1, t2, t3

    @property
    def count(self) -> int:
        v = self.area * self.height * self.d * self.solid_fraction
        rlo, rhi = self.r_range
        mean_r3 = (rhi**4 - rlo**4) / (4.0 * (rhi - rlo))
        return max(1, int(round(v / (4.0 / 3.0 * math.pi * mean_r3))))

    def numbers(self) -> dict[str, float]:
        """The dimensionless numbers of the scaling (module docstring), and their values for
        limestone where they are defined by the particle size alone."""
        m = self.density * math.pi / 6.0 * self.d**3
        g = 9.81
        k2 = self.k1 * self.k2_k1
        kc = self.k1 * self.kc_k1
        # pull-off after a preload f_sigma = sigma_pre d^2 on the k1 line (two in series)
        dmax = self.sigma_pre * self.d**2 / (0.5 * self.k1)
        f_pull = 0.5 * kc * (k2 - self.k1) / (k2 + kc) * dmax + self.f0
        out = {"kappa": self.kappa, "coh0": self.coh0,
               "coh_eff": f_pull / (self.sigma_pre * self.d**2),
               "bond": f_pull / (m * g),
               "inertial_number": self.inertial_number,
               "rho_g_H_over_sigma": self.density * self.solid_fraction * g * self.height
               * self.d / self.sigma_pre,
               "v_peak_over_v_shear": self.v_peak / self.v_shear,
               "vibration_amplitude_over_d": self.v_peak / (2 * math.pi * self.frequency) / self.d,
               **{f"servo_{k}": v for k, v in self.servo_factors().items()}}
        return out


def limestone_numbers(hamaker: float = 1.0e-19, z0: float = 4.0e-10) -> dict[str, float]:
    """Bond number of the thesis' limestone (d50 1.6 um): van der Waals pull-off of two equal
    spheres F = A R / (12 z0^2) (R = d/4, the reduced radius) over the weight (Hamaker constant
    A, J; separation z0, m: textbook values for calcite), and that force over sigma_ref d^2."""
    d = LIMESTONE_D50
    f = hamaker * d / 4.0 / (12.0 * z0**2)
    m = LIMESTONE_DENSITY * math.pi / 6.0 * d**3
    return {"f_vdw_N": f, "bond": f / (m * 9.81), "coh_eff": f / (SIGMA_REF * d**2),
            "rho_g_H_over_sigma": 579.0 * 9.81 * 0.029 / SIGMA_REF}


# -- the config ------------------------------------------------------------------------------
def _r(x: float) -> float:
    return float(f"{x:.9g}")


PARTS = ("trial", "preshear", "shear")


def config(spec: ShearCellSpec, part: str = "trial", stem: str = "preshear") -> dict:
    """The run config (a plain dict, as YAML would give it) of one trial: ``part`` "trial" runs
    all four stages; "preshear" the consolidation and pre-shear alone (to the end of stage 1,
    its output ``<stem>.h5``); "shear" the unloading and the shear, starting from the
    pre-shear's checkpoint ``<stem>.checkpoint.h5`` with its clock (``start_from``, time
    continue). Why the split: the four shear points of a locus share their packing and
    pre-shear, which is most of a trial's cost; a sweep's ``fill:`` stage runs it once per
    packing (configs/sweeps/shear_cell_yl1_large.yaml)."""
    if part not in PARTS:
        raise ValueError(f"shear_cell.config: part {part!r} is not one of {', '.join(PARTS)}")
    d = spec.d
    lx, ly = spec.box
    t0, t1, t2, t3 = spec.stage_ends
    # loose packing above the base's crests: a solid fraction of about 0.3
    n = spec.count
    h_pack = spec.height * d * spec.solid_fraction / 0.3
    z_lid = spec.crest + h_pack + d  # the lid's plane or crests
    rlo, rhi = spec.r_range
    vmax = spec.max_speed * math.sqrt(spec.sigma_pre / spec.density)
    k2 = spec.k1 * spec.k2_k1
    mat = {"density": spec.density, "friction": spec.friction, "k1": _r(spec.k1),
           "k2": _r(k2), "kc": _r(spec.k1 * spec.kc_k1), "kt": _r(spec.k1 * spec.kt_k1)}
    # the walls' surface: the powder's stiffness and cohesion, friction such that the
    # geometric mean with the powder's is wall_friction (friction_rule geometric)
    wall = dict(mat, friction=_r(spec.wall_friction**2 / spec.friction))
    normal: dict[str, Any] = {"kind": "luding"}
    if spec.f0 > 0:
        normal["f0"] = _r(spec.f0)
    if spec.phi_f is not None:
        normal["phi_f"] = spec.phi_f
        mat["kp"] = _r(k2)
        mat["k2"] = _r(k2)
    contact: dict[str, Any] = {"normal": normal,
                               "damping": {"kind": "viscous", "beta_n": spec.beta_n, "beta_t": 0.0},
                               "tangential": {"kind": "linear_history"},
                               "friction_rule": "geometric"}
    if spec.mu_r > 0:
        contact["rolling"] = {"kind": "epsd", "mu_r": spec.mu_r}
    stages = [{"until": _r(t0), "stress": spec.sigma_pre},
              {"until": _r(t1), "stress": spec.sigma_pre, "value": _r(spec.v_shear)},
              {"until": _r(t2), "stress": spec.sigma_shear, "mode": "stress", "value": 0.0},
              {"stress": spec.sigma_shear, "value": _r(spec.v_shear * spec.failure_speed)}]
    walls = _walls(spec, z_lid)
    title = (f"Vibrating shear cell: sigma_pre {spec.sigma_pre:g} Pa, shear at "
             f"{spec.sigma_shear:g} Pa, v_peak {spec.v_peak * 1e3:g} mm/s")
    cfg = {
        "title": title,
        "dimension": 3,
        "gravity": [0.0, 0.0, -9.81],
        "domain": {"periodic_x": [0.0, _r(lx)], "periodic_y": [0.0, _r(ly)]},
        "materials": {"powder": mat, "wall": wall},
        "contact": contact,
        "pack": {"region": {"kind": "box", "lo": [0.0, 0.0, _r(spec.crest + 0.5 * d)],
                            "hi": [_r(lx), _r(ly), _r(spec.crest + 0.5 * d + h_pack)]},
                 "radius": {"kind": "uniform", "lo": _r(rlo), "hi": _r(rhi)},
                 "count": n, "material": "powder", "seed": spec.seed},
        "walls": walls,
        "wall_drivers": [
            {"kind": "shear_lid", "walls": ["lid"], "area": _r(spec.area),
             "direction": [0.0, 0.0, -1.0], "shear_direction": [1.0, 0.0, 0.0],
             "gain": _r(spec.gain), "shear_gain": _r(spec.gain),
             "max_speed": _r(vmax), "approach_speed": spec.approach_speed,
             "frequency": spec.frequency, "v_peak": spec.v_peak,
             "vibration_direction": [0.0, 1.0, 0.0], "vibration_start": _r(t0),
             "stages": stages},
            {"kind": "sinusoidal", "walls": ["base"], "frequency": spec.frequency,
             "v_peak": spec.v_peak, "direction": [0.0, 1.0, 0.0], "start": _r(t0)}],
        "integration": {"dt": _r(spec.dt), "duration": _r(t3)},
        "diagnostics": [{"kind": "shear_cell", "lid": "lid", "base": "base",
                         "every": _r(t3 / spec.samples), "layer": _r(d),
                         **({"gap_offset": _r(spec.crest)} if spec.crest > 0 else {})}],
    }
    if part == "preshear":
        cfg["integration"]["duration"] = _r(t1)
        cfg["output"] = {"path": f"{stem}.h5"}
    elif part == "shear":
        del cfg["pack"]
        cfg["start_from"] = {"checkpoint": f"{stem}.checkpoint.h5", "time": "continue"}
        cfg["integration"]["duration"] = _r(t3 - t1)
    for key, value in spec.extra.items():
        cfg[key] = value
    return cfg


def _walls(spec: ShearCellSpec, z_lid: float) -> list[dict]:
    """The base (valleys or plane at z = 0) and the lid (crests or plane at z_lid): two planes,
    or two sawtooth surfaces of triangles (wall ids base.k, lid.k in the groups base and lid;
    the lid's crests half a pitch off the base's)."""
    if spec.wall_shape == "plane":
        return [{"id": "base", "plane": {"point": [0.0, 0.0, 0.0], "normal": [0.0, 0.0, 1.0]},
                 "material": "wall"},
                {"id": "lid", "plane": {"point": [0.0, 0.0, _r(z_lid)],
                                        "normal": [0.0, 0.0, -1.0]}, "material": "wall"}]
    d = spec.d
    lx, ly = spec.box
    pitch, piece = spec.tooth_pitch * d, spec.tooth_piece * d
    out = []
    for name, crest, facing, shift in (("base", spec.crest, 1, 0.0),
                                       ("lid", z_lid, -1, 0.5 * pitch)):
        tris = sawtooth_triangles(lx, ly, pitch, spec.crest, crest, facing, piece, shift)
        out += [{"id": f"{name}.{k}", "triangle": [[_r(x) for x in v] for v in tri],
                 "material": "wall", "groups": [name]} for k, tri in enumerate(tris)]
    return out


class _Dumper(yaml.SafeDumper):
    """YAML with one line per triangle wall (a sawtooth cell has hundreds)."""


def _represent_dict(dumper, data):
    flow = "triangle" in data
    return dumper.represent_mapping("tag:yaml.org,2002:map", data.items(), flow_style=flow or None)


_Dumper.add_representer(dict, _represent_dict)


def write_config(spec: ShearCellSpec, path: str | Path, part: str = "trial",
                 stem: str = "preshear") -> Path:
    """Write the trial's config (or a part of it: :func:`config`) as YAML, headed by its spec
    (the builder's inputs)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    head = "\n".join(f"#   {k}: {v}" for k, v in asdict(spec).items() if k != "extra")
    numbers = "\n".join(f"#   {k}: {v:.4g}" for k, v in spec.numbers().items())
    text = ("# Generated by granflow.studies.shear_cell.write_config (docs/studies/shear-cell.md);"
            "\n# regenerate, do not edit: python -m granflow.studies.shear_cell configs configs/shear_cell"
            "\n# spec:\n" + head + "\n# dimensionless numbers:\n" + numbers + "\n"
            + yaml.dump(config(spec, part, stem), Dumper=_Dumper, sort_keys=False, width=120,
                        default_flow_style=None))
    path.write_text(text)
    return path


# -- the trial table -------------------------------------------------------------------------
TABLE_COLUMNS = ("sigma_pre_kPa", "tau_pre_kPa", "sigma_kPa", "tau_kPa", "rho_b_kg_m3",
                 "porosity", "a_e_m_s2", "a_r_m_s2")


def trial_row(measured: dict[str, float], v_peak: float, frequency: float = 50.0,
              prefix: str = "shear_cell", peak: str = "tau_peak") -> dict[str, float]:
    """One trial as a yield-locus table row (kPa; accelerations v_peak omega, m/s^2: the
    cell's own, exciter and response alike) from the ``shear_cell`` diagnostic's measured
    quantities (names ``<prefix>.<key>``, Pa)."""
    def get(key):
        name = f"{prefix}.{key}"
        if name not in measured:
            raise KeyError(f"trial_row: '{name}' not measured (have: "
                           f"{', '.join(sorted(k for k in measured if k.startswith(prefix)))})")
        return float(measured[name])

    a = v_peak * 2.0 * math.pi * frequency
    return {"sigma_pre_kPa": get("sigma_pre") / 1e3, "tau_pre_kPa": get("tau_pre") / 1e3,
            "sigma_kPa": get("sigma") / 1e3, "tau_kPa": get(peak) / 1e3,
            "rho_b_kg_m3": get("rho_b"), "porosity": get("porosity"), "a_e_m_s2": a,
            "a_r_m_s2": a}


def trial_table(rows: list[dict[str, float]], path: str | Path) -> Path:
    """Write trial rows (:func:`trial_row`) as a yield-locus CSV table; name it like
    ``sim_yield_locus_0mms_YL1.csv`` so that ``granflow shear`` takes v_peak and the locus
    number from the name."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=TABLE_COLUMNS)
        w.writeheader()
        for r in rows:
            w.writerow({k: f"{r[k]:.6g}" for k in TABLE_COLUMNS})
    return path


PRESHEAR_KEYS = ("sigma_pre", "tau_pre", "rho_b", "porosity")  # measured in the pre-shear


def table_from_sweep(summary_csv: str | Path, path: str | Path, v_peak: float,
                     frequency: float = 50.0, prefix: str = "shear_cell") -> Path:
    """The yield-locus table of one ``granflow sweep`` of a locus (its ``outputs`` must list
    the shear_cell names :func:`trial_row` reads): the runs of status ok, in run order. A run
    started from a pre-shear fill (``part="shear"``) takes the pre-shear's quantities
    (:data:`PRESHEAR_KEYS`) from its fill's output: the fill in ``fills.csv`` beside the
    summary whose parameters (the seed) are the run's."""
    summary_csv = Path(summary_csv)
    with summary_csv.open(newline="") as fh:
        runs = [r for r in csv.DictReader(fh) if r.get("status") == "ok"]
    if not runs:
        raise ValueError(f"{summary_csv}: no run with status ok")
    fills = _fills(summary_csv.parent / "fills.csv")
    rows = []
    for r in runs:
        m = {k: float(x) for k, x in r.items() if k.startswith(prefix + ".") and x}
        if not math.isfinite(m.get(f"{prefix}.sigma_pre", math.nan)) and fills:
            m.update(_fill_of(r, fills, summary_csv, prefix))
        rows.append(trial_row(m, v_peak, frequency, prefix))
    return trial_table(rows, path)


def _fills(fills_csv: Path) -> list[tuple[dict, Path]]:
    """(parameters, output file) of each finished fill of a sweep (none without fills.csv)."""
    if not fills_csv.is_file():
        return []
    skip = {"run_id", "status", "action", "wall_s", "error", "output"}
    with fills_csv.open(newline="") as fh:
        return [({k: v for k, v in f.items() if k not in skip}, Path(f["output"]))
                for f in csv.DictReader(fh) if f.get("status") == "ok"]


def _fill_of(run: dict, fills: list[tuple[dict, Path]], source: Path, prefix: str) -> dict:
    """The pre-shear quantities of the run's fill, from the fill's output's summary."""
    import h5py

    found = [out for params, out in fills
             if params and all(run.get(k) == v for k, v in params.items())]
    if len(found) != 1:
        raise ValueError(f"{source}: run {run.get('run_id')} matches {len(found)} fills "
                         f"(fills.csv beside it), not one")
    with h5py.File(found[0], "r") as f:
        attrs = f["summary"].attrs
        return {f"{prefix}.{k}": float(attrs[f"{prefix}.{k}"]) for k in PRESHEAR_KEYS}


# -- shipped configs ------------------------------------------------------------------------
def shipped_specs() -> dict[str, ShearCellSpec]:
    """The configs under configs/shear_cell/: the base trial of each locus (YL1, YL2) and a
    small one for tests."""
    yl1 = ShearCellSpec(sigma_pre=THESIS_LOCI[1][0] * 1e3, sigma_shear=THESIS_LOCI[1][1][1] * 1e3)
    yl2 = replace(yl1, sigma_pre=THESIS_LOCI[2][0] * 1e3, sigma_shear=THESIS_LOCI[2][1][1] * 1e3)
    small = replace(yl1, height=8.0, consolidation_time=100.0, preshear_strain=0.5,
                    shear_strain=0.1, unload_time=30.0, samples=600)
    return {"trial_yl1.yaml": yl1, "trial_yl2.yaml": yl2, "small.yaml": small,
            "preshear_yl1_large.yaml": LARGE_YL1, "shear_yl1_large.yaml": LARGE_YL1}


# the larger YL1 cell (12 d x 12 d x 10 d, about 1,300 spheres), split into its pre-shear
# and its shear (configs/sweeps/shear_cell_yl1_large.yaml runs the pre-shear once per packing)
LARGE_YL1 = ShearCellSpec(sigma_pre=THESIS_LOCI[1][0] * 1e3,
                          sigma_shear=THESIS_LOCI[1][1][1] * 1e3, box_x=12.0, box_y=12.0)


def shipped_part(name: str) -> tuple[str, str]:
    """(part, stem) of a shipped config (:func:`config`), from its file name: preshear_X and
    shear_X are the two parts of X, with the pre-shear's output preshear_X.h5."""
    stem = Path(name).stem
    for part in ("preshear", "shear"):
        if stem.startswith(part + "_"):
            return part, "preshear_" + stem[len(part) + 1:]
    return "trial", "preshear"


def main(argv: list[str] | None = None) -> int:
    import argparse

    ap = argparse.ArgumentParser(prog="python -m granflow.studies.shear_cell",
                                 description="the simulated shear tester's configs and tables")
    sub = ap.add_subparsers(dest="what", required=True)
    c = sub.add_parser("configs", help="write the shipped configs (configs/shear_cell)")
    c.add_argument("folder")
    t = sub.add_parser("table", help="a locus sweep's summary.csv as a yield-locus table")
    t.add_argument("summary")
    t.add_argument("out", help="e.g. sim_yield_locus_0mms_YL1.csv (granflow shear reads the "
                   "locus number and v_peak from the name)")
    t.add_argument("--v-peak", type=float, required=True, help="the runs' v_peak (m/s)")
    a = ap.parse_args(argv)
    if a.what == "configs":
        for name, spec in shipped_specs().items():
            print(write_config(spec, Path(a.folder) / name, *shipped_part(name)))
    else:
        print(table_from_sweep(a.summary, a.out, a.v_peak))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
