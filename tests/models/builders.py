"""Config builders for the contact-model tests (plain dicts, validated by granflow.config)."""
from __future__ import annotations

import copy
import math

from granflow.config import validate

MATERIALS = {
    "hooke": {"kn": 1e8, "ks": 1e8},
    "hertz": {"shear_modulus": 1e9, "poisson_ratio": 0.3},
    "hysteretic": {"kn_load": 1e8, "kn_unload": 1.5e8, "ks": 1e8},
    "luding": {"k1": 1e8, "k2": 2e8, "kc": 2e7, "ks": 1e8},
}


# one kernel per contact model for the whole test set: collisions and the energy pass
DIAGNOSTICS = ({"kind": "collisions"}, {"kind": "energy", "every_steps": 1})


def pair(model="hooke", material=None, options=None, r1=0.5, r2=0.5, density=1.0, speed=50.0,
         impact=0.0, angle=0.0, centre=(0.0, 0.0), friction=0.0, spin_fixed=True, dt=1e-6,
         duration=None, damping=(), diagnostics=None, gap=5e-4, spin1=0.0, density2=None):
    """Two balls approaching head-on (impact parameter ``impact`` in units of r1 + r2) at
    relative speed 2*speed, the whole setup rotated by ``angle`` (rad) and shifted by
    ``centre``; ball 0 moves at +speed along the rotated x axis, ball 1 at -speed."""
    mat = dict(MATERIALS[model] if material is None else material)
    mat.update(density=density, friction=friction)
    rs = r1 + r2
    b = impact * rs
    x0 = math.sqrt(max(rs * rs - b * b, 0.0)) + gap
    ca, sa = math.cos(angle), math.sin(angle)

    def rot(x, y):
        return centre[0] + ca * x - sa * y, centre[1] + sa * x + ca * y

    p0 = rot(-0.5 * x0, 0.5 * b)
    p1 = rot(0.5 * x0, -0.5 * b)
    v0 = rot(speed, 0.0)
    v1 = rot(-speed, 0.0)
    fix = ["spin"] if spin_fixed else []
    if duration is None:
        duration = 4 * gap / speed + 2e-3
    raw = {
        "materials": {"ball": mat, "ball2": dict(mat, density=density2 or density)},
        "particles": [
            {"x": p0[0], "y": p0[1], "radius": r1, "material": "ball",
             "vx": v0[0] - centre[0], "vy": v0[1] - centre[1], "fix": fix, "spin": spin1},
            {"x": p1[0], "y": p1[1], "radius": r2, "material": "ball2",
             "vx": v1[0] - centre[0], "vy": v1[1] - centre[1], "fix": fix},
        ],
        "contact_model": {"kind": model, **(options or {})},
        "damping": list(damping),
        "integration": {"dt": dt, "duration": duration},
        "diagnostics": diagnostics if diagnostics is not None else list(DIAGNOSTICS),
    }
    return raw


def build(raw):
    return validate(copy.deepcopy(raw))


def record(sim):
    """The single collision record as a dict."""
    d = next(d for d in sim.diagnostics if d.name == "collisions")
    table = d.table()
    assert len(table["e_n"]) == 1, f"expected one collision, got {len(table['e_n'])}"
    return {k: float(v[0]) for k, v in table.items()}
