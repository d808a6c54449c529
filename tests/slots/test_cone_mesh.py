"""Cones and triangle meshes as 3D walls: the cone's distance and normal against geometry by
hand, a sphere settling in a conical funnel at the height the geometry dictates, and a
sphere resting on a floor read from an STL file."""
from __future__ import annotations

import math

import numpy as np
import pytest

from granflow.config import ConfigError, load_config, validate
from granflow.engine import constants as K
from granflow.engine.slot_simulation import SlotSimulation, wall_rows
from granflow.engine.walls import wall_normal

R = 0.005


def _cone_row(**cone):
    cfg = validate({"dimension": 3, "gravity": [0, 0, 0], "materials": {"m": {
        "density": 1.0, "friction": 0.0, "kn": 1.0, "kt": 1.0}},
        "contact": {"normal": {"kind": "hooke"}, "tangential": {"kind": "linear_history"}},
        "particles": [{"x": 5.0, "y": 5.0, "z": 5.0, "radius": 0.1, "material": "m"}],
        "walls": [{"id": "c", "cone": cone, "material": "m"}],
        "integration": {"dt": 1e-5, "steps": 1}})
    [(kind, g)] = wall_rows(cfg.walls[0])
    assert kind == K.WALL_CONE
    return g[None, :]


def test_cone_distance_and_normal_match_hand_geometry():
    """A 45-degree funnel, apex at the origin opening upwards (r = s): the point (x = 1,
    z = 0.5) lies 0.5/sqrt 2 from the surface along (1, 0, -1)/sqrt 2; a point beyond the
    rim is nearest to the rim circle."""
    geo = _cone_row(point=[0, 0, 0], axis=[0, 0, 1], length=2.0, radius_start=0.0,
                    radius_end=2.0)
    nx, ny, nz, d = wall_normal(K.WALL_CONE, geo, 0, 1.0, 0.0, 0.5)
    h = math.sqrt(0.5)
    assert (nx, ny, nz) == pytest.approx((h, 0.0, -h), abs=1e-12)
    assert d == pytest.approx(0.5 * h, rel=1e-12)
    nx, ny, nz, d = wall_normal(K.WALL_CONE, geo, 0, 0.0, 3.0, 3.0)  # past the rim (0, 2, 2)
    assert d == pytest.approx(math.sqrt(2.0), rel=1e-12)
    assert (nx, ny, nz) == pytest.approx((0.0, h, h), abs=1e-12)


def _resting_sphere(wall, z0, kn=2e4, duration=0.08):
    cfg = {
        "dimension": 3, "gravity": [0, 0, -9.81],
        "materials": {"m": {"density": 2500, "friction": 0.8, "kn": 2 * kn, "kt": 2 * kn}},
        "contact": {"normal": {"kind": "hooke"}, "damping": {"kind": "viscous", "beta_n": 0.7},
                    "tangential": {"kind": "linear_history"}},
        "particles": [{"x": 0.0, "y": 0.0, "z": z0, "radius": R, "material": "m",
                       "fix": ["spin"]}],
        "walls": [{"id": "w", **wall, "material": "m"}],
        "integration": {"dt": 2e-6, "duration": duration},
    }
    return cfg


def _settle(cfg):
    sim = SlotSimulation(cfg)
    sim.run()
    P = sim.state.P
    return sim, P.pos[0].copy(), float(np.abs(P.vel[0]).max()), float(P.mass[0])


def test_sphere_rests_inside_a_lying_cone_at_its_static_overlap():
    """A cone lying along x (radius 0.1 + 0.1 x): inside, its bottom line slopes by
    atan(0.1) = 5.7 degrees, less than the friction angle. A sphere that cannot spin (else
    it would roll) dropped on it sticks, its centre R - delta from the surface with
    delta = m g cos(theta) / k_n (to 3 %)."""
    kn = 2e4
    slope = 0.1
    wall = {"cone": {"point": [-0.5, 0, 0], "axis": [1, 0, 0], "length": 1.0,
                     "radius_start": 0.05, "radius_end": 0.15}}
    z_bottom = -(0.05 + slope * 0.5)
    sim, pos, vmax, m = _settle(validate(_resting_sphere(wall, z_bottom + 1.2 * R, kn)))
    geo = sim.state.W.geo
    *_, dist = wall_normal(K.WALL_CONE, geo, 0, *pos)
    theta = math.atan(slope)
    delta = m * 9.81 * math.cos(theta) / kn
    assert vmax < 1e-3
    assert R - dist == pytest.approx(delta, rel=0.03)


def _stl_floor(path, half=100.0):
    """Two triangles of a square floor at z = 0, in mm, as a binary STL."""
    import trimesh

    v = np.array([[-half, -half, 0], [half, -half, 0], [half, half, 0], [-half, half, 0]])
    trimesh.Trimesh(vertices=v, faces=[[0, 1, 2], [0, 2, 3]], process=False).export(path)


def test_sphere_rests_on_a_floor_read_from_an_stl_file(tmp_path):
    """The mesh (in mm, scale 0.001, path relative to the config file) is two triangles; a
    sphere dropped on it rests at z = R - m g / k_n (to 3 %)."""
    pytest.importorskip("trimesh")
    import yaml

    _stl_floor(tmp_path / "floor.stl")
    kn = 2e4
    raw = _resting_sphere({"mesh": {"file": "floor.stl", "scale": 0.001}}, 1.5 * R, kn)
    # away from the diagonal both triangles share: a sphere on a shared edge touches both
    # (two contacts, half the overlap; edge contacts are not merged yet)
    raw["particles"][0].update(x=0.02, y=-0.02)
    (tmp_path / "run.yaml").write_text(yaml.safe_dump(raw))
    cfg = load_config(tmp_path / "run.yaml")
    assert len(wall_rows(cfg.walls[0])) == 2
    _, pos, vmax, m = _settle(cfg)
    assert vmax < 1e-3
    assert R - pos[2] == pytest.approx(m * 9.81 / kn, rel=0.03)


def test_an_unreadable_mesh_is_a_config_error_naming_the_key(tmp_path):
    (tmp_path / "bad.stl").write_text("this is not a mesh")
    raw = _resting_sphere({"mesh": {"file": str(tmp_path / "bad.stl")}}, 1.5 * R)
    with pytest.raises(ConfigError, match=r"walls\.0\.mesh\.file"):
        validate(raw)
    raw = _resting_sphere({"mesh": {"file": str(tmp_path / "missing.stl")}}, 1.5 * R)
    with pytest.raises(ConfigError, match="no such mesh file"):
        validate(raw)
