"""Hysteretic (hysdamp): e_n from the stiffness ratio, tension switch, loop area, ITASCA params."""
from __future__ import annotations

import numpy as np
import pytest
from granflow_plugins.contact import hysteretic as hy

from granflow.analysis.analytic import hysteretic_collision, hysteretic_loop_area, reduced_mass
from granflow.config.loader import ConfigError
from granflow.experiment import build_simulation
from tests.models.builders import build, pair, record

KL = 1e8


def _collide(ratio, tension, dt=5e-7):
    mat = {"kn_load": KL, "kn_unload": KL / ratio, "ks": 1e8}
    sim = build_simulation(build(pair("hysteretic", material=mat, options={"notension": not tension},
                                dt=dt)))
    ke0 = sim.kinetic_energy()
    sim.run()
    m = reduced_mass(*sim.state.mass)
    ana = hysteretic_collision(KL / 2, KL / ratio / 2, m, tension, 100.0)
    return sim, record(sim), ana, ke0


@pytest.mark.parametrize("ratio", [0.25, 0.5, 0.8])
def test_restitution_without_tension(ratio):
    _, rec, ana, _ = _collide(ratio, tension=False)
    assert rec["e_n"] == pytest.approx(ratio**0.5, rel=0.01)
    assert rec["t_force"] == pytest.approx(ana["t_force"], rel=0.01)
    assert rec["t_c"] == pytest.approx(ana["t_c"], rel=0.01)


@pytest.mark.parametrize("ratio", [2 / 3, 0.8])
def test_restitution_with_tension(ratio):
    _, rec, ana, _ = _collide(ratio, tension=True)
    assert ana["e_n"] == pytest.approx((2 - 1 / ratio) ** 0.5)
    assert rec["e_n"] == pytest.approx(ana["e_n"], rel=0.01)
    assert rec["t_c"] == pytest.approx(ana["t_c"], rel=0.01)


@pytest.mark.parametrize("tension", [False, True])
def test_dissipation_equals_loop_area_and_balance_closes(tension):
    sim, rec, ana, ke0 = _collide(0.7, tension)
    lost = ke0 - sim.kinetic_energy()
    area = hysteretic_loop_area(KL / 2, KL / 0.7 / 2, ana["delta_max"], tension)
    assert lost == pytest.approx(area, rel=0.01)
    # the slot engine books a normal law's loss as its own term (the whole law: under slip)
    assert sim.energies()["normal_loss"] == pytest.approx(area, rel=0.01)
    err, scale = sim.diagnostics[1].balance_error()
    # second order on smooth branches; with tension the force jumps from -ku delta_0 to 0 at
    # separation, which the step-wise integration resolves only to first order in dt
    assert err / scale < (3e-3 if tension else 2e-4)


def test_loop_area_of_the_force_law_itself():
    """Driving one contact 0 -> delta_max -> separation: the booked dissipation is the area."""
    for notension in (True, False):
        c = hy.Hysteretic.pack(hy.HystereticParams(notension=notension),
                               hy.HystereticMaterial(kn_load=1e6, kn_unload=3e6, ks=1e6),
                               hy.HystereticMaterial(kn_load=1e6, kn_unload=3e6, ks=1e6), False)
        h = np.zeros(len(hy.Hysteretic.history))
        path = np.concatenate([np.linspace(1e-7, 1e-4, 2000), np.linspace(1e-4, 1e-7, 2000)])
        booked = 0.0
        for d in path:
            f, kn, ks, ff, u = hy.normal_force(d, 0.0, 0.005, 1.0, c, h)
            booked += hy.tangential_force(0.0, 1.0, ks, 0.0, ff, 0.0, 0.0, c, h)[3]
        booked += u  # what is left in the spring at separation is lost when it breaks
        area = hysteretic_loop_area(5e5, 1.5e6, 1e-4, tension=not notension)
        assert booked == pytest.approx(area, rel=2e-3)


def test_branches_of_the_force_law():
    c = np.array([1e6, 4e6, 0.0, 1.0, 0.0, 0.0])  # contact values: kl, ku, ks, notension
    h = np.zeros(6)
    assert hy.normal_force(1e-4, 0, 1, 1, c, h)[0] == pytest.approx(100.0)  # loading
    d0 = 1e-4 * (1 - 0.25)
    assert hy.normal_force(0.9e-4, 0, 1, 1, c, h)[0] == pytest.approx(4e6 * (0.9e-4 - d0))
    assert hy.normal_force(0.5e-4, 0, 1, 1, c, h)[0] == 0.0  # below delta_0, no tension
    assert hy.normal_force(1.2e-4, 0, 1, 1, c, h)[0] == pytest.approx(120.0)  # back on loading
    c[3] = 0.0
    h[:] = 0.0
    hy.normal_force(1e-4, 0, 1, 1, c, h)
    assert hy.normal_force(0.5e-4, 0, 1, 1, c, h)[0] == pytest.approx(4e6 * (0.5e-4 - d0))  # pulls


def test_itasca_parameterisation_and_validation():
    kl, ku = hy.itasca_to_direct(1.5e6, 0.5)
    assert (kl, ku) == pytest.approx((1e6, 2e6))
    assert hy.direct_to_itasca(1e6, 2e6) == pytest.approx((1.5e6, 0.5))
    m = hy.HystereticMaterial(hys_knm=1.5e6, hys_dampn=0.5, ks=0.0)
    assert m.stiffnesses() == pytest.approx((1e6, 2e6))
    raw = pair("hysteretic", material={"kn_load": 1e6, "hys_dampn": 0.5, "ks": 0.0})
    with pytest.raises(ConfigError, match="either kn_load"):
        build(raw)
    with pytest.raises(ConfigError, match="must be >="):
        build(pair("hysteretic", material={"kn_load": 2e6, "kn_unload": 1e6, "ks": 0.0}))
