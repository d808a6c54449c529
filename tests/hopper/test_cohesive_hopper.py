"""The shipped cohesive small hopper (configs/hopper/cohesive/small/) end to end, on the slot
engine (the short-form config translated to slots, as `granflow run` runs it): one fill, then
the discharge with cohesion (Bo = 20) arches over the outlet, the same fill without cohesion
flows, insert vibration (Gamma = 6.4) lets more disks out before any arch, and an arch formed
without vibration breaks once the insert starts vibrating (docs/studies/cohesive-hopper.md:
the replica sweep's fill of seed 3). Each discharge is cut to 0.6 s; slow (a fill and five
discharges, minutes on two cores)."""
from __future__ import annotations

import pytest

from granflow.config.loader import apply_overrides, read_yaml, validate
from granflow.experiment import run_experiment
from granflow.io import checkpoint
from tests.conftest import CONFIGS

SMALL = CONFIGS / "hopper" / "cohesive" / "small"
pytestmark = pytest.mark.slow


def _run(name: str, tmp, overrides=()):
    out = tmp / f"{name.removesuffix('.yaml')}-{len(list(tmp.iterdir()))}.h5"
    raw = apply_overrides(read_yaml(SMALL / name), [f"output.path={out}", *overrides])
    raw["diagnostics"] = [d for d in raw["diagnostics"] if d["kind"] != "pictures"]
    for d in raw["diagnostics"]:
        d.pop("pictures", None)
    cfg = validate(raw)  # the short form translated to slots: the slot engine
    return run_experiment(cfg, out, echo=lambda *_: None, progress=False).measured


@pytest.fixture(scope="module")
def filled(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("cohesive-hopper")
    m = _run("fill.yaml", tmp, ["generate.seed=3"])  # the replica sweep's third fill
    fills = [p for p in tmp.iterdir() if p.name.endswith(".checkpoint.h5")]
    assert m["unbalanced.met"] == 1.0
    return tmp, [f"start_from.checkpoint={fills[0]}", "integration.duration=0.6"]


def test_cohesive_fill_arches_and_without_cohesion_it_flows(filled):
    tmp, start = filled
    ck = checkpoint.load(start[0].partition("=")[2])
    n = len(ck.ids)
    cohesive = _run("discharge.yaml", tmp, start)
    # Bo = 20: the outlet is blocked by an arch at rest within the first few tenths of a second
    # and stays blocked; only the disks that were below the arch's level left
    assert cohesive["arching.arched"] == 1 and cohesive["arching.blocked_at_end"] == 1
    assert cohesive["arching.t_first_arch"] < 0.4
    assert cohesive["arching.discharged"] < 0.05 * n
    assert 0.05 < cohesive["arching.span"] < 0.35   # one of the two openings, or the outlet
    free = _run("discharge_no_cohesion.yaml", tmp, start)
    # Bo = 0 from the same fill: it discharges (ten times as many disks in the same time)
    assert free["arching.blocked_at_end"] == 0
    assert free["arching.discharged"] > 10 * max(cohesive["arching.discharged"], 1.0)


def test_insert_vibration_delays_the_arch_and_lets_more_out(filled):
    tmp, start = filled
    still = _run("discharge.yaml", tmp, start)
    shaken = _run("discharge_insert_50hz.yaml", tmp,
                  [*start, "wall_drivers.0.v_peak=0.2", "diagnostics.1.rest_speed=0.25"])
    # 50 Hz, v_peak 0.2 m/s (Gamma = 6.4): the arch forms later and many more disks leave
    # before it (coarse sweep: first arch at 0.45 s instead of 0.07 s, 46 disks instead of 3)
    assert shaken["arching.discharged"] > 5 * max(still["arching.discharged"], 1.0)
    assert not shaken["arching.arched"] or (
        shaken["arching.t_first_arch"] > still["arching.t_first_arch"] + 0.1)


def test_insert_vibration_breaks_an_arch(filled):
    tmp, start = filled
    # Bo = 20, no vibration until t = 0.2 s: the outlet arches at once (the sweep's run of this
    # fill: over the left opening, 7 disks, 150 mm, blocked from t = 0); then the insert
    # vibrates at 50 Hz, v_peak 0.2 m/s (Gamma = 6.4) and the arch breaks (at 0.27 s there);
    # the run is kept going 0.5 s after the last crossing, so the vibration has time to act
    m = _run("discharge_insert_50hz.yaml", tmp,
             [*start, "wall_drivers.0.v_peak=0.2", "wall_drivers.0.start=0.2",
              "diagnostics.0.stop_when_idle=0.5", "diagnostics.1.rest_speed=0.25"])
    assert m["arching.arched"] == 1 and m["arching.t_first_arch"] < 0.2
    assert 0.2 < m["arching.t_break"] < 0.6   # broken after the vibration started
    assert m["arching.discharged"] >= 10      # and disks left through the opened outlet
