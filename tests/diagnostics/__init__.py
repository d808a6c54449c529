"""Tests of the discharge diagnostics (flow, wall_forces, porosity, unbalanced, pictures) and the
plotting helpers. Every engine run here uses the same kernel combination (Hooke contacts,
viscous dashpots, no energy or events), so it is compiled once."""
from __future__ import annotations

import copy

from granflow.experiment import build_simulation
from tests.conftest import build

G = 10.0           # m/s^2
R = 0.005          # m, particle radius
DT = 1e-5          # s


def base(particles, walls=(), diagnostics=(), duration=0.1, beta_n=0.0, beta_s=0.0,
         friction=0.0, kn=1e6, **extra) -> dict:
    """A config with the tests' one kernel combination: Hooke + viscous dashpots."""
    raw = {
        "gravity": [0.0, -G],
        "materials": {"ball": {"density": 1000.0, "friction": friction, "kn": kn, "ks": kn},
                      "steel": {"friction": friction, "kn": kn, "ks": kn}},
        "particles": [dict(p) for p in particles],
        "walls": [dict(w) for w in walls],
        "contact_model": {"kind": "hooke"},
        "damping": [{"kind": "viscous", "beta_n": beta_n, "beta_s": beta_s}],
        "integration": {"dt": DT, "duration": duration},
        "diagnostics": [dict(d) for d in diagnostics],
    }
    raw.update(copy.deepcopy(extra))
    return raw


def ball(x, y, r=R, **kw) -> dict:
    return {"x": x, "y": y, "radius": r, "material": "ball", **kw}


def wall(wid, points, **kw) -> dict:
    return {"id": wid, "points": [list(p) for p in points], "material": "steel", **kw}


def simulate(raw):
    """Run a config to its end (or its requested stop), then call every finish(sim, None)."""
    sim = build_simulation(build(raw))
    sim.run()
    for d in sim.diagnostics:
        d.finish(sim, None)
    return sim
