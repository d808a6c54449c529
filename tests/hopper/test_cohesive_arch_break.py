"""A vibrated run in which the arch breaks (issue 16), fast: the small cohesive hopper
(configs/hopper/cohesive/small/) filled only below its insert (about 200 disks instead of
1,004), on the slot engine. The same fill, discharged at Bo = 20 without vibration, arches over
an opening at once and stays blocked; with the insert vibrated horizontally from t = 0.15 s
(50 Hz, v_peak 0.2 m/s, Gamma = 6.4) the arch detected before that breaks and the disks above
it flow out (docs/studies/cohesive-hopper.md, "The fast case: the hopper filled below its
insert"; configs/sweeps/cohesive_hopper_lower.yaml runs it for five seeds).

The shipped small configs are run as written, with one thread, apart from keys that do not
change the fused cycle (the fill's region, seed and duration; the driver's v_peak and start;
which diagnostics sample), so the two kernels are the ones the shipped-config test
(tests/test_config_errors.py) compiles."""
from __future__ import annotations

import pytest

from granflow.config.loader import apply_overrides, read_yaml, validate
from granflow.experiment import run_experiment
from granflow.io import checkpoint
from granflow.studies.hopper import HopperGeometry
from tests.conftest import CONFIGS

SMALL = CONFIGS / "hopper" / "cohesive" / "small"
FILL_TOP = 0.45    # m above the outlet: the fill's top, below the insert's base (0.47 m)
VIBRATE_AT = 0.15  # s: the vibration starts after the first window (0.1 s) has judged the outlet


def _lower_vessel(top: float) -> list[list[float]]:
    """The small hopper's vessel (the thesis geometry, the shipped configs' default) cut at
    ``top`` (m): the polygon the fill generates its disks in."""
    g = HopperGeometry()
    b, w = 0.5 * g.bottom_width, g.half_width_at(top)
    return [[-b, 0.0], [b, 0.0], [b, g.bottom_height], [w, top], [-w, top],
            [-b, g.bottom_height]]


def _run(name: str, out, overrides):
    raw = apply_overrides(read_yaml(SMALL / name),
                          [f"output.path={out}", "threads=1", *overrides])
    # drop the frame pictures (no kernel flag); the arching diagnostic keeps its pictures
    raw["diagnostics"] = [d for d in raw["diagnostics"] if d["kind"] != "pictures"]
    cfg = validate(raw)  # the short form translated to slots: the slot engine
    return run_experiment(cfg, out, echo=lambda *_: None, progress=False)


@pytest.fixture(scope="module")
def fill(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("cohesive-arch-break")
    # 0.3 s: the bed rests on the bottom wall, though not to the shipped fill's criterion (the
    # mean unbalanced-force ratio is 0.05-0.34 at 0.3 s for seeds 1-5, not 0.01: a few loose
    # disks on the free surface); that is enough for the outlet to arch
    _run("fill.yaml", tmp / "fill.h5",
         ["generate.seed=3", f"generate.region={_lower_vessel(FILL_TOP)}",
          "integration.duration=0.3"])
    ck = checkpoint.path_for(tmp / "fill.h5")
    n = len(checkpoint.load(ck).ids)
    assert 150 < n < 300, n  # the lower vessel at porosity 0.24: about 210 disks
    return tmp, [f"start_from.checkpoint={ck}", "integration.duration=0.4",
                 "diagnostics.1.rest_speed=0.25"], n


def test_vibration_breaks_the_arch_that_holds_without_it(fill):
    tmp, start, n = fill
    still = _run("discharge_insert_50hz.yaml", tmp / "still.h5",
                 [*start, "wall_drivers.0.v_peak=0.0"]).measured
    # Bo = 20 without vibration: an arch at rest over an opening (0.15 m between a wall and
    # the baffle) is found in the first window, and it holds: the run stops 0.3 s after the
    # last crossing, still blocked, with at most the few disks that were below the arch out
    assert still["arching.arched"] == 1 and still["arching.blocked_at_end"] == 1
    assert still["arching.t_first_arch"] < VIBRATE_AT
    assert still["arching.discharged"] < 0.03 * n
    assert 0.1 < still["arching.span"] < 0.2

    res = _run("discharge_insert_50hz.yaml", tmp / "shaken.h5",
               [*start, "wall_drivers.0.v_peak=0.2", f"wall_drivers.0.start={VIBRATE_AT}",
                "diagnostics.0.stop_when_idle=0.4"])
    shaken = res.measured
    # the same fill and the same arch until the vibration starts (the runs are identical
    # before it) ...
    assert shaken["arching.t_first_arch"] == still["arching.t_first_arch"]
    assert shaken["arching.span"] == pytest.approx(still["arching.span"], rel=1e-12)
    # ... then the insert (with the baffle, the arch's abutment) vibrates and the arch breaks
    # within a few periods (0.02 s each), and the disks above it flow out: several times as
    # many as the still run let out, and at least a layer's worth (an opening holds 5 disks)
    assert VIBRATE_AT < shaken["arching.t_break"] < VIBRATE_AT + 0.2
    assert shaken["arching.discharged"] >= max(10, 5 * still["arching.discharged"])
    # the arching diagnostic drew the arch when it formed and when it broke
    names = {p.rsplit("/", 1)[-1] for p in res.sim.diagnostics[1].pictures_written}
    assert {"arch_0_formed.png", "arch_0_broken.png"} <= names
