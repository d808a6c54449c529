"""The thesis hopper: wall points, fill area (the FISH formula of 0load.DAT), half and shifted
variants, and validation messages."""
from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from pydantic import ValidationError

from granflow.geometry import polygon
from granflow.studies.hopper import HopperGeometry

D, C, B, A = (-0.525, 1.25), (-0.525, 0.85), (-0.15, 0.10), (-0.15, 0.0)
E, F, G, H = (0.15, 0.0), (0.15, 0.10), (0.525, 0.85), (0.525, 1.25)
N, P, O = (-0.17, 0.47), (0.0, 0.60), (0.17, 0.47)
M, Q = (0.0, 0.03), (0.0, 0.47)


def fish_tot_area(bot_height=0.10, h_height=0.75, upp_height=0.40, upp_width=1.05, bot_width=0.30,
                  br_width=0.34, br_upp_height=0.13):
    """tot_area of the thesis script 0load.DAT."""
    return (upp_height * upp_width + 0.5 * (upp_width - bot_width) * h_height
            + bot_width * (h_height + bot_height) - 0.5 * br_width * br_upp_height)


def by_id(walls):
    return {w["id"]: w for w in walls}


def close(points, expected):
    assert len(points) == len(expected)
    for p, e in zip(points, expected, strict=True):
        assert p == pytest.approx(e, abs=1e-15)


def test_default_walls_are_the_thesis_points():
    w = by_id(HopperGeometry().walls())
    assert list(w) == ["left", "right", "lid", "bottom", "insert", "baffle"]
    close(w["left"]["points"], [D, C, B, A])
    close(w["right"]["points"], [E, F, G, H])
    close(w["lid"]["points"], [H, D])
    close(w["bottom"]["points"], [A, E])
    close(w["insert"]["points"], [N, P, O, N])
    close(w["baffle"]["points"], [M, Q])
    assert w["left"]["groups"] == ["vessel"] and w["right"]["groups"] == ["vessel"]
    assert w["lid"]["groups"] == ["lid"] and w["bottom"]["groups"] == ["bottom"]
    assert w["insert"]["groups"] == ["insert"] and w["baffle"]["groups"] == ["insert", "baffle"]
    assert {x["material"] for x in w.values()} == {"wall"}


def test_fill_area_is_the_fish_formula():
    h = HopperGeometry()
    assert fish_tot_area() == pytest.approx(0.93415, abs=1e-12)
    assert h.fill_area() == pytest.approx(fish_tot_area(), rel=1e-12)
    reg = h.regions()
    assert set(reg) == {"vessel", "insert", "baffle"}
    assert polygon.area(reg["vessel"]) - polygon.area(reg["insert"]) == pytest.approx(
        fish_tot_area(), rel=1e-12)
    assert polygon.area(reg["insert"]) == pytest.approx(0.5 * 0.34 * 0.13)
    close([tuple(p) for p in reg["vessel"]], [A, B, C, D, H, G, F, E])


def test_fill_area_other_dimensions():
    h = HopperGeometry(bottom_width=0.2, bottom_height=0.05, hopper_height=0.5, upper_width=0.8,
                       upper_height=0.3, insert_width=0.2, insert_bottom=0.3, insert_height=0.1)
    assert h.fill_area() == pytest.approx(fish_tot_area(0.05, 0.5, 0.3, 0.8, 0.2, 0.2, 0.1))
    bare = HopperGeometry(insert=False, baffle=False)
    assert bare.fill_area() == pytest.approx(fish_tot_area(br_width=0.0))
    assert set(bare.regions()) == {"vessel"}
    assert {w["id"] for w in bare.walls()} == {"left", "right", "lid", "bottom"}


def test_switched_off_walls_are_omitted():
    ids = {w["id"] for w in HopperGeometry(lid=False, bottom=False, baffle=False).walls()}
    assert ids == {"left", "right", "insert"}


def test_half_hopper():
    full, half = HopperGeometry(), HopperGeometry(half=True, symmetry_material="mirror")
    assert half.fill_area() == pytest.approx(0.5 * full.fill_area(), rel=1e-12)
    w = by_id(half.walls())
    assert set(w) == {"right", "lid", "bottom", "symmetry", "insert"}
    close(w["right"]["points"], [E, F, G, H])
    close(w["lid"]["points"], [H, (0.0, 1.25)])
    close(w["bottom"]["points"], [(0.0, 0.0), E])
    close(w["symmetry"]["points"], [(0.0, 0.0), (0.0, 1.25)])
    close(w["insert"]["points"], [P, O, Q])
    assert w["symmetry"]["material"] == "mirror" and w["symmetry"]["groups"] == ["symmetry"]
    assert w["right"]["material"] == "wall"
    assert by_id(HopperGeometry(half=True).walls())["symmetry"]["material"] == "wall"
    reg = half.regions()
    assert set(reg) == {"vessel", "insert"}
    assert polygon.area(reg["insert"]) == pytest.approx(0.25 * 0.34 * 0.13)
    assert half.outlet() == (0.0, 0.15, 0.0)
    assert full.outlet() == (-0.15, 0.15, 0.0)


def test_origin_shifts_everything():
    dx, dy = 1.5, -0.25
    a, b = HopperGeometry(), HopperGeometry(origin=(dx, dy))
    for wa, wb in zip(a.walls(), b.walls(), strict=True):
        assert wa["id"] == wb["id"]
        close(wb["points"], [(x + dx, y + dy) for x, y in wa["points"]])
    for name, pa in a.regions().items():
        np.testing.assert_allclose(b.regions()[name], pa + [dx, dy], atol=1e-15)
    assert b.fill_area() == pytest.approx(a.fill_area(), rel=1e-12)
    assert b.outlet() == pytest.approx((-0.15 + dx, 0.15 + dx, dy))
    hb = HopperGeometry(half=True, origin=(dx, dy))
    assert by_id(hb.walls())["symmetry"]["points"][0] == pytest.approx((dx, dy))


@pytest.mark.parametrize("kwargs, field", [
    ({"bottom_width": 1.2}, "bottom_width"),
    ({"insert_width": 0.7}, "insert_width"),
    ({"insert_bottom": 1.2}, "insert_bottom"),
    ({"baffle_bottom": 0.5}, "baffle_bottom"),
    ({"insert": False}, "baffle"),
    ({"upper_height": -1.0}, "upper_height"),
    ({"hopper_height": 0.0}, "hopper_height"),
    ({"origin": (math.inf, 0.0)}, "origin"),
    ({"wall_material": ""}, "wall_material"),
    ({"kind": "silo"}, "kind"),
    ({"wdith": 1.0}, "wdith"),
])
def test_errors_name_their_field(kwargs, field):
    with pytest.raises(ValidationError) as err:
        HopperGeometry(**kwargs)
    assert field in str(err.value)
    value = next(iter(kwargs.values()))
    if isinstance(value, float):
        assert f"{value}" in str(err.value)


def test_insert_gap_message_gives_the_width():
    with pytest.raises(ValidationError, match=r"insert_width \(0.67 m\).*0.67 m"):
        HopperGeometry(insert_width=0.67)
    HopperGeometry(insert_width=0.66)        # 0.67 m is the vessel's width at 0.47 m


def test_frozen():
    with pytest.raises(ValidationError):
        HopperGeometry().bottom_width = 0.5


# invalid values (nan, inf, <= 0) and valid ones of sensible magnitude (metres)
length = st.one_of(st.sampled_from([math.nan, math.inf, -math.inf, 0.0, -1.0]),
                   st.floats(-0.1, 2.0, allow_nan=False), st.floats(1e-4, 1e3))


@settings(max_examples=200, deadline=None)
@given(st.fixed_dictionaries({}, optional={
    "bottom_width": length, "bottom_height": length, "hopper_height": length,
    "upper_width": length, "upper_height": length, "insert_width": length,
    "insert_bottom": length, "insert_height": length, "baffle_bottom": length,
    "insert": st.booleans(), "baffle": st.booleans(), "half": st.booleans()}))
def test_any_parameters_validate_or_give_a_consistent_geometry(kw):
    try:
        h = HopperGeometry(**kw)
    except ValidationError:
        return
    assert 0 < h.fill_area() <= polygon.area(h.regions()["vessel"])
    for w in h.walls():
        pts = np.array(w["points"])
        assert np.all(np.hypot(*np.diff(pts, axis=0).T) > 0), w
    if h.insert:
        ins, ves = h.regions()["insert"], h.regions()["vessel"]
        assert polygon.intersection_area(ves, ins) == pytest.approx(polygon.area(ins), rel=1e-9)
