"""Small runs whose snapshots the output tests read back: the 2D whole-law engine, the slot
engine in 2D and in 3D. Each drops disks (spheres) from rest beside a floor, some of them past
its end into the sink, so that the snapshots hold removed particles, a wall that is removed
half-way and (in the whole-law run) a moving wall."""
from __future__ import annotations

import copy

import pytest

from granflow.experiment import run_experiment
from tests.conftest import build

G = 9.81
DT = 1e-5
R = 0.01
SINK = -0.05
# (x, y) of the dropped disks: the first three land on the floor (top at y = 0), the last two
# fall freely past its end (x > 0.2) through the sink line, at t = 0.078 s and 0.101 s
DROPS = [(0.02, 0.03), (0.06, 0.05), (0.10, 0.04), (0.26, -0.02), (0.30, 0.0)]
FALLING = (3, 4)
SNAPSHOT_EVERY = 2000  # steps: snapshots at 0, 0.02, 0.04, ... s
DURATION = 0.12
LID_REMOVED_AT = 0.05
SLIDER_VX = 0.5  # m/s, the whole-law run's moving wall


def free_fall_removed(y0: float, t: float) -> bool:
    """Whether a disk dropped from rest at height y0 (centre) has crossed the sink by t."""
    return y0 - 0.5 * G * t * t < SINK


def _raw_2d() -> dict:
    mats = {"ball": {"density": 1000.0, "friction": 0.0, "kn": 1e6, "ks": 1e6},
            "heavy": {"density": 3000.0, "friction": 0.0, "kn": 1e6, "ks": 1e6},
            "steel": {"friction": 0.0, "kn": 1e6, "ks": 1e6}}
    parts = [{"x": x, "y": y, "radius": R, "material": "heavy" if k % 2 else "ball"}
             for k, (x, y) in enumerate(DROPS)]
    return {
        "gravity": [0.0, -G],
        "domain": {"sink_y": SINK},
        "materials": mats,
        "particles": parts,
        "walls": [
            {"id": "floor", "points": [[-0.02, -R], [0.2, -R]], "material": "steel"},
            {"id": "lid", "points": [[-0.05, 0.2], [0.1, 0.25], [0.4, 0.2]], "material": "steel",
             "remove_at": LID_REMOVED_AT},
            {"id": "slider", "points": [[-0.05, -0.2], [0.0, -0.2]], "material": "steel",
             "velocity": [SLIDER_VX, 0.0]},
        ],
        "contact_model": {"kind": "hooke"},
        "damping": [{"kind": "viscous", "beta_n": 0.3, "beta_s": 0.0}],
        "integration": {"dt": DT, "duration": DURATION},
        "diagnostics": [{"kind": "snapshots", "every_steps": SNAPSHOT_EVERY}],
    }


def _as_slots(raw: dict) -> dict:
    raw = copy.deepcopy(raw)
    raw.pop("contact_model")
    raw.pop("damping")
    for m in raw["materials"].values():
        m["kt"] = m.pop("ks")
    raw["contact"] = {"normal": {"kind": "hooke"},
                      "damping": {"kind": "viscous", "beta_n": 0.3, "beta_t": 0.0},
                      "tangential": {"kind": "linear_history"}}
    return raw


def _raw_3d() -> dict:
    raw = _as_slots(_raw_2d())
    raw["dimension"] = 3
    raw["gravity"] = [0.0, 0.0, -G]
    raw["domain"] = {"sink_z": SINK}
    for p in raw["particles"]:
        p["z"], p["y"] = p.pop("y"), 0.0
    raw["walls"] = [
        {"id": "floor", "triangle": [[-0.02, -0.1, -R], [0.2, -0.1, -R], [0.2, 0.1, -R]],
         "material": "steel"},
        {"id": "floor2", "triangle": [[-0.02, -0.1, -R], [0.2, 0.1, -R], [-0.02, 0.1, -R]],
         "material": "steel"},
        {"id": "ground", "plane": {"point": [0, 0, -0.5], "normal": [0, 0, 1]},
         "material": "steel"},
        {"id": "tube", "cylinder": {"point": [0.1, 0, 0.1], "axis": [0, 0, 1], "radius": 0.4,
                                    "length": 0.3}, "material": "steel",
         "remove_at": LID_REMOVED_AT},
    ]
    return raw


CASES = {"short_form_2d": _raw_2d, "slots_2d": lambda: _as_slots(_raw_2d()),
         "slots_3d": _raw_3d}


def run_case(name: str, path) -> dict:
    """Run case ``name`` writing ``path`` (HDF5); returns its raw config."""
    raw = CASES[name]()
    run_experiment(build(raw), path, echo=lambda *a: None, progress=False)
    return raw


@pytest.fixture(scope="module", params=sorted(CASES), name="case")
def case_fixture(request, tmp_path_factory):
    """(case name, output path, raw config) of each case, run once per test module (import
    it into the module: ``from tests.output_runs import case_fixture``)."""
    path = tmp_path_factory.mktemp(request.param) / "run.h5"
    raw = run_case(request.param, path)
    return request.param, path, raw
