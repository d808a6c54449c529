"""Neighbour search against brute force at every step, and a settling bed that gains no energy."""
from __future__ import annotations

import numpy as np
import pytest
from granflow_plugins.diagnostics.energy import TERMS

from granflow.engine.constants import I_NPAIRS, I_NREBUILDS, I_NWPAIRS
from granflow.engine.slot_simulation import SlotSimulation
from granflow.experiment import build_simulation
from tests.conftest import build


def bed_config(n=300, width=0.2, periodic=False, seed=1, duration=0.05):
    rng = np.random.default_rng(seed)
    per_row = int(width / 0.0125)
    particles = []
    for k in range(n):
        row, col = divmod(k, per_row)
        particles.append({
            "x": 0.00625 + col * 0.0125 + rng.uniform(-5e-4, 5e-4),
            "y": 0.007 + row * 0.0125, "radius": float(rng.uniform(0.004, 0.006)),
            "material": "grain", "vx": float(rng.normal(0, 0.1)), "vy": float(rng.normal(0, 0.1)),
        })
    walls = [{"id": "floor", "points": [[-1.0, 0.0], [width + 1.0, 0.0]], "material": "steel"}]
    if not periodic:
        walls += [{"id": "left", "points": [[0.0, 0.0], [0.0, 1.0]], "material": "steel"},
                  {"id": "right", "points": [[width, 0.0], [width, 1.0]], "material": "steel"}]
    return {
        "gravity": [0.0, -9.81],
        "domain": {"periodic_x": [0.0, width]} if periodic else {},
        "materials": {"grain": {"density": 723.25, "friction": 0.3, "kn": 1e5, "ks": 1e5},
                      "steel": {"friction": 0.3, "kn": 1e5, "ks": 1e5}},
        "particles": particles,
        "walls": walls,
        "contact_model": {"kind": "hooke"},
        "damping": [{"kind": "viscous", "beta_n": 0.2}],
        "integration": {"dt": "auto", "safety": 0.3, "duration": duration},
        "diagnostics": [{"kind": "energy", "every_steps": 20}],
    }


def brute_force_contacts(pos, rad, wa, wb, period_x):
    d = pos[:, None, :] - pos[None, :, :]
    if period_x:
        d[..., 0] -= period_x * np.round(d[..., 0] / period_x)
    dist = np.hypot(d[..., 0], d[..., 1])
    overlap = rad[:, None] + rad[None, :] - dist
    i, j = np.nonzero(np.triu(overlap > 0, k=1))
    balls = set(zip(i.tolist(), j.tolist(), strict=True))
    walls = set()
    for w in range(len(wa)):
        e = wb[w] - wa[w]
        s = np.clip(((pos - wa[w]) @ e) / (e @ e), 0, 1)
        c = wa[w] + s[:, None] * e
        for p in np.nonzero(np.hypot(*(pos - c).T) < rad)[0]:
            walls.add((int(p), w))
    return balls, walls


@pytest.mark.parametrize("periodic", [False, True])
def test_neighbour_search_matches_brute_force_every_step(periodic):
    cfg = build(bed_config(n=240, periodic=periodic, duration=0.2))
    sim = build_simulation(cfg)
    st = sim.state
    width = 0.2 if periodic else 0.0
    sim.advance(sim.n_steps // 2)  # the bed has fallen and is compacting
    rebuilds = st.sim_i[I_NREBUILDS]
    for _ in range(1200):
        pos, wa, wb = st.pos.copy(), st.wa.copy(), st.wb.copy()
        sim.advance(1)
        n, nw = st.sim_i[I_NPAIRS], st.sim_i[I_NWPAIRS]
        p = st.pairs
        found = {(int(a), int(b)) for a, b, act in zip(p.i[:n], p.j[:n], p.act[:n],
                                                       strict=True) if act}
        q = st.wpairs
        found_w = {(int(a), int(b)) for a, b, act in zip(q.i[:nw], q.w[:nw], q.act[:nw],
                                                         strict=True) if act}
        balls, walls = brute_force_contacts(pos, st.rad, wa, wb, width)
        assert found == balls, (sim.step, found ^ balls)
        assert found_w == walls, (sim.step, found_w ^ walls)
    assert st.sim_i[I_NREBUILDS] > rebuilds  # the lists were rebuilt during the check
    assert len(balls) > 100  # and the bed is dense


def test_settling_bed_never_gains_energy():
    raw = bed_config(n=300, duration=0.3)
    raw["integration"]["safety"] = 0.1  # ~30 steps per contact
    cfg = build(raw)
    sim = build_simulation(cfg)
    sim.run()
    diag = sim.diagnostics[0]
    a = np.array(diag.rows)
    col = {k: a[:, n] for n, k in enumerate(TERMS)}
    mechanical = col["kinetic"] + col["strain"] - col["gravity_work"]
    scale = col["gravity_work"].max()
    # mechanical energy only goes down (dissipation), to the integrator's error
    assert np.all(np.diff(mechanical) <= 1e-4 * scale)
    assert np.all(np.diff(col["slip"] + col["dashpot"]) >= -1e-9 * scale)
    err, sc = diag.balance_error()
    assert err / sc < 1e-3
    # and the bed came to rest
    assert col["kinetic"][-1] < 1e-3 * scale


def test_results_independent_of_thread_count():
    """Fixed work chunks and a fixed summation order: 1 and 2 threads give identical bits."""
    import numba

    if numba.config.NUMBA_NUM_THREADS < 2:
        pytest.skip("needs 2 numba threads")
    runs = []
    for threads in (1, 2):
        raw = bed_config(n=300, duration=0.05)
        raw["threads"] = threads
        raw["diagnostics"] = []
        sim = build_simulation(build(raw))
        sim.run()
        st = sim.state
        runs.append((st.pos.copy(), st.vel.copy(), st.omg.copy(),
                     st.pairs.hist[: st.sim_i[I_NPAIRS]].copy()))
    for a, b in zip(*runs, strict=True):
        assert np.array_equal(a, b)


@pytest.mark.parametrize("rolling", [0.0, 0.2])
def test_resort_keeps_the_physics_and_the_particle_numbers(monkeypatch, rolling):
    """Re-sorting by cell renumbers slots and contact lists without losing history: a run with
    it follows the run without it (up to summation rounding), in config numbering."""
    import random

    raw = bed_config(n=1100, width=0.4, duration=0.06)
    random.Random(3).shuffle(raw["particles"])  # memory order unrelated to space
    raw["contact_model"]["rolling_friction"] = rolling  # its torque flips with the labels
    raw["diagnostics"] = [{"kind": "timeseries", "every_steps": 50,
                           "quantities": ["particle.7.x", "particle.7.vy"]}]
    finals = []
    for resort in (True, False):
        monkeypatch.setattr(SlotSimulation, "RESORT_BELOW", 1000 if resort else 10**9)
        monkeypatch.setattr(SlotSimulation, "RESORT_EVERY", 5)
        sim = build_simulation(build(raw))
        sim.run()
        assert (sim.resorts > 1) == resort
        finals.append((sim.in_config_order(sim.state.pos), np.array(sim.diagnostics[0].rows)))
    (p1, ts1), (p2, ts2) = finals
    assert np.max(np.abs(p1 - p2)) < 1e-9
    assert np.max(np.abs(ts1 - ts2)) < 1e-9
