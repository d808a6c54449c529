"""The slot engine in 3D (and its 2D form) against closed forms and conservation laws.

Tolerances are stated per test; every closed form is in docs/physics.md.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from granflow.analysis.analytic import hooke_dashpot_collision
from granflow.config import validate
from granflow.engine import constants as K
from granflow.engine.slot_simulation import SlotSimulation

RHO = 2500.0
R = 0.01


def sphere_mass(r=R):
    return 4.0 / 3.0 * math.pi * r**3 * RHO


def head_on(contact, material, v=1.0, dt=1e-7, duration=2e-3, gap=1e-5, diagnostics=()):
    return validate({
        "dimension": 3, "gravity": [0, 0, 0],
        "materials": {"g": {"density": RHO, "friction": 0.0, **material}},
        "contact": contact,
        "particles": [
            {"x": -R - gap, "y": 0.0, "z": 0.0, "radius": R, "material": "g", "vx": v},
            {"x": R + gap, "y": 0.0, "z": 0.0, "radius": R, "material": "g", "vx": -v}],
        "integration": {"dt": dt, "duration": duration},
        "diagnostics": list(diagnostics),
    })


def collide(cfg):
    """Step until the pair separates: (contact time (s), e_n, simulation)."""
    sim = SlotSimulation(cfg)
    sim.compile()
    in_contact = 0
    touched = False
    v0 = sim.state.P.vel[0, 0] - sim.state.P.vel[1, 0]
    while sim.step < sim.n_steps:
        sim.advance(1)
        if sim.state.S.i[K.I_NCONTACTS]:
            in_contact += 1
            touched = True
        elif touched:
            break
    v1 = sim.state.P.vel[0, 0] - sim.state.P.vel[1, 0]
    return in_contact * sim.dt, -v1 / v0, sim


def test_hertz_head_on_sphere_collision_matches_closed_form():
    e, nu = 1e7, 0.3
    cfg = head_on({"normal": {"kind": "hertz"}, "tangential": {"kind": "mindlin"}},
                  {"youngs_modulus": e, "poisson_ratio": nu})
    t_c, e_n, sim = collide(cfg)
    e_star = 1.0 / (2 * (1 - nu**2) / e)
    k = 4.0 / 3.0 * e_star * math.sqrt(R / 2)
    m = sphere_mass() / 2
    d_max = (1.25 * m * 2.0**2 / k) ** 0.4
    expected = 2.943275 * d_max / 2.0
    assert t_c == pytest.approx(expected, rel=5e-3)   # acceptance: 0.5 %
    assert e_n == pytest.approx(1.0, abs=1e-6)        # elastic: no loss
    assert sim.state.P.vel[0, 1:].tolist() == [0.0, 0.0]  # head-on stays on its line


def test_hooke_viscous_head_on_matches_damped_oscillator():
    kn, beta = 1e5, 0.3
    cfg = head_on({"normal": {"kind": "hooke"}, "damping": {"kind": "viscous", "beta_n": beta},
                   "tangential": {"kind": "linear_history"}},
                  {"kn": 2 * kn, "kt": 2 * kn}, dt=2e-7, duration=5e-3)
    t_c, e_n, _ = collide(cfg)
    want = hooke_dashpot_collision(kn, sphere_mass() / 2, beta, tension=True)
    assert e_n == pytest.approx(want["e_n"], rel=2e-3)
    assert t_c == pytest.approx(want["t_c"], rel=2e-3)


def _bed(n_side=4, friction=0.5, seed=3, steps=4000, extra=None):
    return validate(bed_raw(n_side, friction, seed, steps, extra))


def bed_raw(n_side=4, friction=0.5, seed=3, steps=4000, extra=None) -> dict:
    """3 layers of n_side^2 spheres (radii 8-10.5 mm, random velocities) dropped on a floor in
    an x-y periodic box: Hooke + linear_history, energy accounting (a config dict)."""
    rng = np.random.default_rng(seed)
    particles = []
    box = 0.1
    h = box / n_side
    for ix in range(n_side):
        for iy in range(n_side):
            for iz in range(3):
                particles.append({
                    "x": (ix + 0.5) * h, "y": (iy + 0.5) * h, "z": 0.012 + iz * 0.022,
                    "radius": float(rng.uniform(0.008, 0.0105)), "material": "g",
                    "vx": float(rng.normal(0, 0.3)), "vy": float(rng.normal(0, 0.3)),
                    "vz": float(rng.normal(0, 0.3))})
    raw = {
        "dimension": 3, "gravity": [0, 0, -9.81],
        "domain": {"periodic_x": [0, box], "periodic_y": [0, box]},
        "materials": {"g": {"density": RHO, "friction": friction, "kn": 2e5, "kt": 2e5}},
        "contact": {"normal": {"kind": "hooke"}, "tangential": {"kind": "linear_history"}},
        "particles": particles,
        "walls": [{"id": "floor", "plane": {"point": [0, 0, 0], "normal": [0, 0, 1]},
                   "material": "g"}],
        "integration": {"dt": 2e-6, "steps": steps},
        "diagnostics": [{"kind": "energy", "every_steps": 50}],
    }
    if extra:
        raw.update(extra)
    return raw


def test_energy_balance_closes_in_undamped_3d_bed():
    """Friction, gravity, a floor, periodic x and y: everything except slip is conservative,
    so kinetic + strain + slip - gravity work stays constant to 1e-4 of the largest term."""
    sim = SlotSimulation(_bed())
    sim.run()
    diag = sim.diagnostics[0]
    err, scale = diag.balance_error()
    e = sim.energies()
    assert e["slip"] > 0 and e["gravity_work"] > 0 and sim.state.S.i[K.I_NCONTACTS] > 0
    assert err / scale < 1e-4


def test_momentum_conserved_without_gravity_and_walls():
    cfg = _bed(extra={"gravity": [0, 0, 0], "walls": [],
                      "domain": {"periodic_x": [0, 0.1], "periodic_y": [0, 0.1],
                                 "periodic_z": [-0.05, 0.1]}})
    sim = SlotSimulation(cfg)
    P = sim.state.P
    p0 = (P.mass[:, None] * P.vel).sum(axis=0)
    sim.run()
    p1 = (P.mass[:, None] * P.vel).sum(axis=0)
    scale = (P.mass[:, None] * np.abs(P.vel)).sum()
    assert np.abs(p1 - p0).max() < 1e-12 * scale


def _single_sphere(contact, v=(0.0, 0.0, 0.0), spin=(0.0, 0.0, 0.0), duration=0.05,
                   friction=0.5, walls=None, gravity=(0, 0, -9.81), fix=()):
    return validate({
        "dimension": 3, "gravity": list(gravity),
        "materials": {"g": {"density": RHO, "friction": friction, "kn": 2e6, "kt": 2e6}},
        "contact": contact,
        "particles": [{"x": 0.0, "y": 0.0, "z": R - sphere_mass() * 9.81 / 1e6, "radius": R,
                       "material": "g", "vx": v[0], "vy": v[1], "vz": v[2], "spin": list(spin),
                       "fix": list(fix)}],
        "walls": walls or [{"id": "floor", "plane": {"point": [0, 0, 0], "normal": [0, 0, 1]},
                            "material": "g"}],
        "integration": {"dt": 2e-6, "duration": duration},
    })


def test_rolling_sphere_decelerates_at_the_closed_form_rate():
    """Rolling without slip under a saturated rolling torque mu_r R F_n: dv/dt = -5/7 mu_r g
    (I = 2/5 m R^2). The elastic rolling spring first loads over ~1 ms; 1 % on the rate."""
    mu_r, v0 = 0.02, 0.2
    base = {"normal": {"kind": "hooke"}, "damping": {"kind": "viscous", "beta_n": 0.5},
            "tangential": {"kind": "linear_history"}}
    rolling = dict(base, rolling={"kind": "epsd", "mu_r": mu_r})
    times = (0.05, 0.1)
    speeds = []
    for t in times:
        sim = SlotSimulation(_single_sphere(rolling, v=(v0, 0, 0), spin=(0, v0 / R, 0),
                                            duration=t))
        sim.run()
        speeds.append(sim.state.P.vel[0, 0])
        assert sim.state.P.omg[0, 1] * R == pytest.approx(sim.state.P.vel[0, 0], rel=1e-3)
    rate = (speeds[0] - speeds[1]) / (times[1] - times[0])
    assert rate == pytest.approx(5.0 / 7.0 * mu_r * 9.81, rel=1e-2)


def test_twisting_resistance_stops_a_spinning_sphere_at_the_closed_form_rate():
    """A sphere spinning about the normal of the floor: the saturated twisting torque
    mu_tw F_n gives dw/dt = -mu_tw m g / I (3 % on the rate; the spring loads first)."""
    mu_tw, w0 = 1e-4, 20.0
    contact = {"normal": {"kind": "hooke"}, "damping": {"kind": "viscous", "beta_n": 0.5},
               "tangential": {"kind": "linear_history"},
               "twisting": {"kind": "sds", "k_twist": 1e-2, "mu_twist": mu_tw}}
    times = (0.02, 0.04)
    spins = []
    for t in times:
        sim = SlotSimulation(_single_sphere(contact, spin=(0, 0, w0), duration=t))
        sim.run()
        spins.append(sim.state.P.omg[0, 2])
    m = sphere_mass()
    rate = (spins[0] - spins[1]) / (times[1] - times[0])
    assert rate == pytest.approx(mu_tw * m * 9.81 / (0.4 * m * R * R), rel=3e-2)


def test_sliding_around_a_cylinder_keeps_friction_in_the_turning_contact_plane():
    """A sphere sliding along the inside of a cylinder (no gravity, spin held): the contact
    normal turns with it, and the frictional force must turn too (history carried in the
    contact frame). The centripetal load N = m v^2 / r gives v(t) = v0 / (1 + mu v0 t / r)."""
    rc, v0, mu = 0.1, 1.0, 0.2
    r_orbit = rc - R
    walls = [{"id": "drum", "cylinder": {"point": [0, 0, 0], "axis": [0, 0, 1], "radius": rc},
              "material": "g"}]
    cfg = validate({
        "dimension": 3, "gravity": [0, 0, 0],
        "materials": {"g": {"density": RHO, "friction": mu, "kn": 4e6, "kt": 4e6}},
        "contact": {"normal": {"kind": "hooke"}, "damping": {"kind": "viscous", "beta_n": 0.7},
                    "tangential": {"kind": "linear_history"}},
        "particles": [{"x": r_orbit, "y": 0.0, "z": 0.0, "radius": R, "material": "g",
                       "vy": v0, "fix": ["spin"]}],
        "walls": walls, "integration": {"dt": 1e-6, "duration": 0.5},
    })
    sim = SlotSimulation(cfg)
    sim.compile()
    P = sim.state.P
    checked = 0
    for _ in range(50):
        sim.advance(sim.n_steps // 50)
        wf = sim.state.wpairs.wf[0]
        radial = P.pos[0, :2] / np.linalg.norm(P.pos[0, :2])
        tangential = wf - np.dot(wf, np.append(-radial, 0.0)) * np.append(-radial, 0.0)
        vel = P.vel[0] / np.linalg.norm(P.vel[0])
        if np.linalg.norm(tangential) > 0:
            # opposite to the motion, in the contact plane (no radial or axial part left)
            assert np.dot(tangential, vel) / np.linalg.norm(tangential) == pytest.approx(-1, abs=1e-3)
            checked += 1
    assert checked > 40
    speed = float(np.linalg.norm(P.vel[0]))
    assert speed == pytest.approx(v0 / (1 + mu * v0 * sim.time / r_orbit), rel=1e-2)
    assert abs(P.pos[0, 2]) < 1e-12  # nothing pushed it along the axis


def test_label_swap_rules_keep_a_resorted_run_on_track():
    """Re-sorting swaps contact labels (i <-> j); with the declared on_swap factors the run
    continues as the un-resorted one, to round-off."""
    a = SlotSimulation(_bed(steps=1500, extra={"diagnostics": []}))
    b = SlotSimulation(_bed(steps=1500, extra={"diagnostics": []}))
    a.compile()
    b.compile()
    a.advance(500)
    b.advance(500)
    b.resort()
    assert b.resorts == 1
    a.advance(1000)
    b.advance(1000)
    pa = a.in_config_order(a.state.P.pos)
    pb = b.in_config_order(b.state.P.pos)
    assert np.abs(pa - pb).max() < 1e-9


def test_neighbour_lists_match_brute_force_in_a_periodic_3d_box():
    cfg = _bed(n_side=5, extra={"domain": {"periodic_x": [0, 0.1], "periodic_y": [0, 0.1],
                                           "periodic_z": [-0.05, 0.1]}, "walls": [],
                                "gravity": [0, 0, 0]})
    sim = SlotSimulation(cfg)
    sim.compile()
    sim.advance(1)
    P = sim.state.P
    n = len(P.rad)
    box = np.array([0.1, 0.1, 0.15])
    want = set()
    for i in range(n):
        for j in range(i + 1, n):
            d = P.pos[i] - P.pos[j]
            d -= box * np.round(d / box)
            if np.linalg.norm(d) < P.rad[i] + P.rad[j] + sim.skin:
                want.add((i, j))
    npairs = sim.state.S.i[K.I_NPAIRS]
    got = set(zip(sim.state.pairs.i[:npairs].tolist(), sim.state.pairs.j[:npairs].tolist(),
                  strict=True))
    assert want <= got  # every pair within the cutoff is a candidate
    assert want, "the test bed must have close pairs"


@pytest.mark.slow  # compiles a serial and a parallel kernel (~1 min)
def test_one_and_two_threads_give_bit_identical_runs():
    """One thread adds each pair's force straight to both particles; more threads write pair
    rows and gather them per particle. Same sums in the same order: identical bits."""
    contact = {"normal": {"kind": "hooke"}, "tangential": {"kind": "linear_history"},
               "rolling": {"kind": "epsd", "mu_r": 0.05},
               "twisting": {"kind": "sds", "k_twist": 1e-3, "mu_twist": 0.1},
               "lever_arm": "contact_point"}
    states = []
    for threads in (1, 2):
        sim = SlotSimulation(_bed(steps=1500, extra={"threads": threads, "contact": contact}))
        sim.run()
        assert sim.selection.parallel == (threads > 1)
        P = sim.state.P
        states.append((P.pos.copy(), P.vel.copy(), P.omg.copy()))
    for a, b in zip(*states, strict=True):
        assert np.array_equal(a, b)


def test_parallel_cycle_matches_the_one_thread_cycle_bit_for_bit():
    """The fast suite's check of the parallel cycle (threads > 1: pass 1 writes j's share
    into j's force rows, pass 2 sweeps them; rows of pairs that stop touching go back to
    zero): the same bits as the one-thread cycle, over a run with contacts made and broken
    and list rebuilds (the slow test above adds rolling, twisting and the contact lever)."""
    states = []
    for threads in (1, 2):
        sim = SlotSimulation(_bed(steps=20000, extra={"threads": threads, "diagnostics": []}))
        sim.compile()
        seen = 0
        for _ in range(40):  # a granular gas: contacts made and broken all the time
            sim.advance(500)
            seen += sim.state.S.i[K.I_NCONTACTS]
        assert sim.selection.parallel == (threads > 1)
        assert sim.state.S.i[K.I_NREBUILDS] >= 10 and seen >= 20
        P = sim.state.P
        states.append((P.pos.copy(), P.vel.copy(), P.omg.copy()))
    for a, b in zip(*states, strict=True):
        assert np.array_equal(a, b)
    # the force rows: pair k's share on j in row jrow[k]; touching pairs only (others zero)
    st = sim.state
    n = int(st.S.i[K.I_NPAIRS])
    rows = st.pairs.pf[st.idx.jrow[:n]]
    assert np.all(rows[st.pairs.act[:n] == 0] == 0.0)
    assert np.count_nonzero(np.any(rows != 0.0, axis=1)) == np.count_nonzero(st.pairs.act[:n])
