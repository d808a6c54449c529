# ruff: noqa: B023 -- the sampled closures run inside the loop iteration that defines them
"""Damping-scheme checks: never adds energy, no effect at rest (direct calls and a run)."""
from __future__ import annotations

import numpy as np

from granflow.testing import sampling
from granflow.testing.core import LawBroken, check

K = "damping"


def _c(target, p):
    return np.ascontiguousarray(np.asarray(target.cls.pack(p), dtype=np.float64))


@check(K, "D1_never_adds_energy", "a damping scheme never adds energy (dissipated power >= 0)")
def d1_power(target):
    cls = target.cls
    for p in target.param_examples():
        c = _c(target, p)
        if cls.scope == "contact":
            def one(fn, dd, vt, kn, ks, m):
                fd, ftd = cls.dashpot(fn, dd, vt, kn, ks, m, c)
                power = fd * dd - ftd * vt  # dissipated: fn_damp * ddelta - ft_damp * vt
                scale = abs(fd * dd) + abs(ftd * vt)
                if power < -1e-12 * scale or not np.isfinite(power):
                    raise LawBroken("a damping scheme never adds energy",
                                    f"the dashpot feeds {-power:.6g} W into the contact "
                                    f"(fn_damp={fd:.6g} N against ddelta={dd:.6g} m/s, "
                                    f"ft_damp={ftd:.6g} N against vt={vt:.6g} m/s)",
                                    {"fn": fn, "ddelta": dd, "vt": vt, "kn": kn, "ks": ks,
                                     "m_eff": m, "params": p.model_dump(mode="json")})

            sampling.run(one, fn=sampling.floats(0.0, 100.0), dd=sampling.floats(-2.0, 2.0),
                         vt=sampling.floats(-2.0, 2.0), kn=sampling.floats(1e2, 1e9),
                         ks=sampling.floats(0.0, 1e9), m=sampling.floats(1e-6, 10.0), n=80,
                         key=f"{target.label}-D1")
        else:
            def one(f, v):
                fd = cls.damp(f, v, c)
                if fd * v > 0 or not np.isfinite(fd):
                    raise LawBroken("a damping scheme never adds energy",
                                    f"the damping force {fd:.6g} N pushes along the velocity "
                                    f"{v:.6g} m/s (power {fd * v:.6g} W > 0)",
                                    {"f": f, "v": v, "params": p.model_dump(mode="json")})

            sampling.run(one, f=sampling.floats(-100.0, 100.0), v=sampling.floats(-2.0, 2.0),
                         n=80, key=f"{target.label}-D1")


@check(K, "D2_zero_effect_at_rest", "zero effect at rest (no relative motion: no damping force)")
def d2_rest(target):
    cls = target.cls
    for p in target.param_examples():
        c = _c(target, p)
        for fn in (0.0, 1.0, 250.0):
            if cls.scope == "contact":
                got = cls.dashpot(fn, 0.0, 0.0, 1e6, 1e6, 1e-2, c)
            else:
                got = (cls.damp(fn, 0.0, c),)
            if any(g != 0.0 for g in got):
                raise LawBroken("zero effect at rest",
                                f"with no relative motion the damping force is {got} (must be 0)",
                                {"force": fn, "velocity": 0.0, "params": p.model_dump(mode="json")})


@check(K, "D3_dissipates_in_a_run", "in collisions run through the engine the damping only "
       "dissipates (its dissipated energy never decreases; no kinetic energy created)",
       engine=True)
def d3_run(target):
    from granflow.testing.scenarios import Collision, build_sim, contact_scenario
    from granflow.testing.targets import Target

    hooke = target.registry.get("contact_model", "hooke")
    ht = Target.from_class(hooke, registry=target.registry)
    ex = ht.contact_examples()[0]
    key = "dashpot" if target.cls.scope == "contact" else "local_damping"
    for p in target.param_examples():
        raw = contact_scenario(ht, ex, Collision(1.0, 0.3, 0.8, 2.0, None, 0.3, 0.5),
                               gravity=(0.0, -9.81))
        raw["damping"] = [p.model_dump(mode="json")]
        sim = build_sim(ht, raw)
        e0 = sim.kinetic_energy()
        prev = 0.0
        for _ in range(150):
            sim.advance(20)
            e = sim.energies()
            d = e[key]
            if d < prev - 1e-6 * e0:
                raise LawBroken("a damping scheme never adds energy",
                                f"the energy dissipated by '{target.name}' fell from {prev:.6g} J "
                                f"to {d:.6g} J at step {sim.step} (it gave energy back)",
                                {"params": p.model_dump(mode="json"), "dt": sim.dt})
            prev = max(prev, d)
        if not np.all(np.isfinite(sim.state.vel)):
            raise LawBroken("a damping scheme never adds energy", "the run became non-finite",
                            {"params": p.model_dump(mode="json")})
