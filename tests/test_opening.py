"""Openings: the record, cavity detection from above, and the declared top-face opening."""

from __future__ import annotations

import json

import numpy as np
import pytest
import trimesh

from graspsim.assets.families import BUILTIN_OBJECTS, generate
from graspsim.assets.opening import Opening, detect_cavity_opening, top_face_opening
from graspsim.errors import InputError

SPECS = {spec.name: spec for spec in BUILTIN_OBJECTS}


def _assert_recovers(name: str, *, offset=(0.0, 0.0, 0.0)) -> None:
    obj = generate(SPECS[name])
    obj.mesh.apply_translation(offset)
    truth = obj.opening.translated(offset)
    found = detect_cavity_opening(obj.mesh)
    assert found is not None, name
    assert np.linalg.norm(np.subtract(found.center_m, truth.center_m)) < 0.003
    assert found.inner_radius_m == pytest.approx(truth.inner_radius_m, rel=0.15)
    assert found.outer_radius_m == pytest.approx(truth.outer_radius_m, rel=0.15)
    assert found.inner_radius_m < found.outer_radius_m
    assert found.normal == (0.0, 0.0, 1.0)


@pytest.mark.parametrize(
    "name",
    ["cup_small", "mug_classic", "mug_wide", "bottle_wine", "bottle_beer", "bowl_cereal"],
)
def test_detects_the_generator_opening(name: str) -> None:
    _assert_recovers(name)


@pytest.mark.parametrize("name", ["glass_highball", "jug_water", "pot_stock", "pan_frying"])
def test_detects_the_opening_of_other_containers(name: str) -> None:
    _assert_recovers(name)


def test_detects_the_off_centre_mouth_of_a_can() -> None:
    truth = generate(SPECS["coke_can"])
    found = detect_cavity_opening(truth.mesh)
    assert found is not None
    assert np.allclose(found.center_m, truth.opening.center_m, atol=0.003)
    assert found.inner_radius_m == pytest.approx(truth.opening.inner_radius_m, rel=0.15)


def test_detection_follows_the_mesh_when_moved() -> None:
    _assert_recovers("mug_tall", offset=(0.4, -0.25, 0.8))


def test_no_opening_on_solids_and_the_plate() -> None:
    solids = [
        trimesh.creation.cylinder(radius=0.04, height=0.1, sections=64),
        trimesh.creation.cylinder(radius=0.033, height=0.122, sections=64),  # a solid can
        trimesh.creation.box([0.12, 0.08, 0.05]),
        trimesh.creation.torus(0.05, 0.01),  # a hole right through is no cavity
        generate(SPECS["plate_dinner"]).mesh,
    ]
    for mesh in solids:
        assert detect_cavity_opening(mesh) is None


def test_min_depth_decides_what_counts_as_a_cavity() -> None:
    plate = generate(SPECS["plate_dinner"]).mesh  # an 8 mm deep well
    found = detect_cavity_opening(plate, min_depth_m=0.005)
    assert found is not None
    assert found.center_m == pytest.approx((0.0, 0.0, 0.013), abs=1e-3)
    assert detect_cavity_opening(generate(SPECS["cup_small"]).mesh, min_depth_m=0.2) is None


def test_square_cavity_in_a_box() -> None:
    block = trimesh.creation.box([0.10, 0.08, 0.06])
    hole = trimesh.creation.box([0.08, 0.06, 0.06])
    hole.apply_translation([0.0, 0.0, 0.01])
    tray = trimesh.boolean.difference([block, hole], engine="manifold")
    found = detect_cavity_opening(tray)
    assert found.center_m == pytest.approx((0.0, 0.0, 0.03), abs=1e-3)
    assert found.inner_radius_m == pytest.approx(np.sqrt(0.08 * 0.06 / np.pi), rel=0.05)
    assert 0.04 < found.outer_radius_m < 0.064


def test_top_face_opening_of_a_cylinder_and_a_box() -> None:
    cylinder = trimesh.creation.cylinder(radius=0.03, height=0.1, sections=64)
    cylinder.apply_translation([0.1, 0.2, 0.05])
    opening = top_face_opening(cylinder)
    assert opening.center_m == pytest.approx((0.1, 0.2, 0.1), abs=1e-6)
    assert opening.outer_radius_m == pytest.approx(0.03, abs=1e-4)
    assert opening.inner_radius_m == pytest.approx(0.03, rel=0.01)
    assert opening.inner_radius_m <= opening.outer_radius_m
    box = top_face_opening(trimesh.creation.box([0.1, 0.06, 0.04]))
    assert box.center_m == pytest.approx((0.0, 0.0, 0.02), abs=1e-6)
    assert box.outer_radius_m == pytest.approx(0.03)
    assert box.normal == (0.0, 0.0, 1.0)


def test_top_face_opening_of_a_pointed_top_is_a_point() -> None:
    opening = top_face_opening(trimesh.creation.cone(radius=0.04, height=0.1))
    assert opening.center_m == pytest.approx((0.0, 0.0, 0.1))
    assert opening.inner_radius_m == opening.outer_radius_m == 0.0


def test_dict_round_trip_is_plain_and_rounded() -> None:
    opening = Opening((0.012345678, -0.0, 0.1), (0.0, 0.0, 2.0), 0.0212349, 0.0333351)
    data = opening.to_dict()
    assert data == {
        "center_m": [0.0123, 0.0, 0.1],
        "normal": [0.0, 0.0, 1.0],
        "inner_radius_m": 0.0212,
        "outer_radius_m": 0.0333,
    }
    assert json.loads(json.dumps(data)) == data
    assert all(type(v) is float for v in [*data["center_m"], *data["normal"]])
    again = Opening.from_dict(data)
    assert again.to_dict() == data
    assert again.normal == (0.0, 0.0, 1.0)


def test_translated_moves_only_the_centre() -> None:
    opening = Opening((0.0, 0.0, 0.1), (0.0, 0.0, 1.0), 0.02, 0.03)
    moved = opening.translated([0.1, -0.2, 0.3])
    assert moved.center_m == pytest.approx((0.1, -0.2, 0.4))
    assert (moved.normal, moved.inner_radius_m, moved.outer_radius_m) == (
        (0.0, 0.0, 1.0),
        0.02,
        0.03,
    )


@pytest.mark.parametrize(
    "data",
    [
        {"center_m": [0, 0, 0], "normal": [0, 0, 1], "inner_radius_m": 0.01},
        {"center_m": [0, 0], "normal": [0, 0, 1], "inner_radius_m": 0.01, "outer_radius_m": 0.02},
        {
            "center_m": [0, 0, 0],
            "normal": [0, 0, 0],
            "inner_radius_m": 0.01,
            "outer_radius_m": 0.02,
        },
        {
            "center_m": [0, 0, 0],
            "normal": [0, 0, 1],
            "inner_radius_m": 0.03,
            "outer_radius_m": 0.02,
        },
        {"center_m": [0, 0, 0], "normal": [0, 0, 1], "inner_radius_m": -1, "outer_radius_m": 0.02},
        {"center_m": [0, 0, "a"], "normal": [0, 0, 1], "inner_radius_m": 0, "outer_radius_m": 0},
        {
            "center_m": [0, 0, 0],
            "normal": [0, 0, 1],
            "inner_radius_m": 0,
            "outer_radius_m": 0,
            "x": 1,
        },
        [0, 0, 0],
    ],
)
def test_bad_opening_dicts_raise_input_error(data) -> None:
    with pytest.raises(InputError):
        Opening.from_dict(data)
