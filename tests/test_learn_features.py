"""Features of F: the object's shape description, the geometric columns, the schemas."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from graspsim.assets.grippers import TIAGO
from graspsim.assets.objects import get_object
from graspsim.learn.features import (
    GEOMETRIC_COLUMNS,
    POSE_COLUMNS,
    SCHEMAS,
    closing_widths,
    get_schema,
    grasp_columns,
)
from graspsim.learn.shape import ObjectShape
from graspsim.learn.synthetic import primitive_object
from graspsim.sampling.width import closing_width


@pytest.fixture(scope="module")
def can():
    return ObjectShape.from_dataset_object(primitive_object("can", "can", 0.033, 0.12, False, True))


@pytest.fixture(scope="module")
def mug():
    return ObjectShape.from_dataset_object(primitive_object("mug", "mug", 0.040, 0.095, True, True))


def _pose(position, approach, closing) -> np.ndarray:
    approach = np.asarray(approach, float) / np.linalg.norm(approach)
    closing = np.asarray(closing, float) / np.linalg.norm(closing)
    matrix = np.column_stack([closing, np.cross(approach, closing), approach])
    return np.array([*position, *Rotation.from_matrix(matrix).as_quat()])


def test_shape_finds_the_body_axis_radius_and_handle(can, mug):
    assert np.allclose(can.axis_xy, 0.0, atol=1e-3)
    assert np.allclose(can.band_radius_m, 0.033, atol=2e-3)
    assert not can.has_protrusion
    # The mug's bounding box includes its handle: its body axis is off the box centre, under
    # the mouth, and the handle is found as what sticks out of the body.
    assert np.allclose(mug.axis_xy, mug.opening.center_m[:2], atol=2e-3)
    assert abs(mug.axis_xy[0]) > 0.01
    assert mug.has_protrusion
    assert np.allclose(mug.band_radius_m[2:-2], 0.040, atol=2e-3)


def test_real_objects_shapes():
    pan = ObjectShape.from_record(get_object("pan_small"))
    cup = ObjectShape.from_record(get_object("cup_small"))
    assert pan.has_protrusion and not cup.has_protrusion
    # Above the pan's rim only its rising handle is left: no body there.
    assert pan.band_radius_m[-1] == 0.0
    assert pan.band_radius_m[0] > 0.05


def test_geometric_columns_of_a_top_and_a_side_grasp(can):
    top = _pose([0, 0, 0.12], approach=[0, 0, -1], closing=[1, 0, 0])
    side = _pose([0.01, 0, 0.06], approach=[-1, 0, 0], closing=[0, 1, 0])
    columns = grasp_columns(can, np.stack([top, side]))
    assert list(columns.columns) == [*POSE_COLUMNS, *GEOMETRIC_COLUMNS]
    top_row, side_row = columns.iloc[0], columns.iloc[1]
    assert top_row["approach_down"] == pytest.approx(1.0)
    assert top_row["closing_vertical"] == pytest.approx(0.0, abs=1e-9)
    assert top_row["opening_radial_frac"] == pytest.approx(0.0, abs=1e-6)
    assert top_row["height_frac"] == pytest.approx(1.0)
    assert side_row["approach_down"] == pytest.approx(0.0, abs=1e-9)
    assert side_row["approach_inward"] == pytest.approx(1.0)
    assert side_row["radial_excess_m"] == pytest.approx(0.01 - 0.033, abs=2e-3)
    assert side_row["width_m"] == pytest.approx(2 * np.sqrt(0.033**2 - 0.01**2), abs=1.5e-3)
    assert side_row["opening_height_m"] == pytest.approx(-0.06)
    assert side_row["handle_dist_m"] == 0.25  # no handle: the cap
    # The weight hangs 1 cm beside this side grasp; straight below the top grasp.
    assert side_row["weight_torque_nm"] == pytest.approx(9.81 * 0.01 * can.mass_kg, rel=0.05)
    assert top_row["weight_torque_nm"] == pytest.approx(0.0, abs=1e-6)
    assert not columns.isna().any().any()


def test_handle_distance(mug):
    axis_x = mug.axis_xy[0]
    at_handle = _pose([axis_x + 0.052, 0, 0.05], approach=[-1, 0, 0], closing=[0, 1, 0])
    far_side = _pose([axis_x - 0.04, 0, 0.05], approach=[1, 0, 0], closing=[0, 1, 0])
    columns = grasp_columns(mug, np.stack([at_handle, far_side]))
    assert columns["handle_dist_m"][0] < 0.01
    assert columns["handle_dist_m"][1] > 0.07
    assert columns["radial_excess_m"][0] > 0.005


def test_closing_widths_match_the_samplers_definition():
    record = get_object("mug_classic")
    rng = np.random.default_rng(3)
    low, high = record.mesh.bounds
    poses = np.column_stack(
        [rng.uniform(low, high, (40, 3)), Rotation.random(40, random_state=4).as_quat()]
    )
    opening = TIAGO.max_opening_m
    expected = [closing_width(record.mesh, pose, opening)[0] for pose in poses]
    # Two inside tests (winding number, ray parity) may differ on a point on the surface.
    difference = np.abs(closing_widths(record.mesh, poses, opening) - expected)
    assert difference.max() <= 5e-4 + 1e-9 and np.mean(difference < 1e-9) >= 0.9
    assert np.count_nonzero(expected) > 10


def test_features_of_a_record_equal_those_of_its_dataset_copy():
    from graspsim.dataset.objects import StoredObject

    record = get_object("mug_classic")
    poses = np.array([[0.0, 0.0, 0.05, 0.5, 0.5, 0.5, 0.5], [0.02, 0.01, 0.09, 0, 1, 0, 0]])
    from_library = grasp_columns(ObjectShape.from_record(record), poses)
    from_dataset = grasp_columns(
        ObjectShape.from_dataset_object(StoredObject.from_record(record)), poses
    )
    assert np.allclose(from_library.to_numpy(), from_dataset.to_numpy(), atol=1e-6)


def test_schemas():
    paper, geometric = SCHEMAS["paper"], SCHEMAS["geometric"]
    assert paper.columns == [*POSE_COLUMNS, "object", "action"]
    assert paper.encodes_object and not geometric.encodes_object
    # Geometric features name no object or family: they apply to objects never seen.
    assert "object" not in geometric.columns and "family" not in geometric.columns
    assert paper.hash != geometric.hash and len(paper.hash) == 64
    assert get_schema("paper").hash == paper.hash
    from graspsim.errors import InputError

    with pytest.raises(InputError, match="unknown feature set"):
        get_schema("pixels")
