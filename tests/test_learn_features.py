"""Features of F: the object's shape description, the geometric columns, the schemas."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from graspsim.assets.grippers import PANDA, ROBOTIQ_2F85, TIAGO
from graspsim.assets.grippers.measure import measure_gripper
from graspsim.assets.objects import get_object
from graspsim.learn.features import (
    GEOMETRIC_COLUMNS,
    HAND_COLUMNS,
    POSE_COLUMNS,
    SCHEMAS,
    HandFigures,
    closing_widths,
    get_schema,
    grasp_columns,
)
from graspsim.learn.shape import ObjectShape
from graspsim.learn.synthetic import make_dataset, primitive_object
from graspsim.learn.table import LabelledTable, dataset_hands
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
    assert list(columns.columns) == [*POSE_COLUMNS, *GEOMETRIC_COLUMNS, *HAND_COLUMNS]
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
    # The paper's vector stays the paper's: no hand, and the version its models were saved at.
    assert paper.columns == [*POSE_COLUMNS, "object", "action"] and paper.version == 1
    assert set(HAND_COLUMNS) <= set(geometric.columns) and geometric.version == 2
    assert "gripper" not in geometric.columns  # the hand by its figures, never by its name
    assert paper.encodes_object and not geometric.encodes_object
    # Geometric features name no object or family: they apply to objects never seen.
    assert "object" not in geometric.columns and "family" not in geometric.columns
    assert paper.hash != geometric.hash and len(paper.hash) == 64
    assert get_schema("paper").hash == paper.hash
    from graspsim.errors import InputError

    with pytest.raises(InputError, match="unknown feature set"):
        get_schema("pixels")


# ------------------------------------------------------------------------------------- hands


def test_hand_figures_are_the_spec_and_the_measured_finger_length():
    for spec in (TIAGO, PANDA, ROBOTIQ_2F85):
        hand = HandFigures.of_spec(spec)
        measured = measure_gripper(spec)
        assert hand.max_opening_m == spec.max_opening_m
        assert hand.finger_force_n == spec.finger_force_n
        assert hand.pad_size_m == tuple(spec.pad_size_m)
        assert hand.finger_length_m == pytest.approx(measured["finger_length_m"], abs=1e-9)
        assert HandFigures.from_dict(hand.to_dict()) == hand
    assert not HandFigures.of_spec(TIAGO).same_as(HandFigures.of_spec(PANDA))


def test_each_hand_measures_the_width_against_its_own_stroke():
    """An 85 mm can between the pads: within TIAGo's 90 mm stroke, wider than the panda's 80."""
    wide = ObjectShape.from_dataset_object(
        primitive_object("wide", "can", 0.0425, 0.12, False, True)
    )
    side = _pose([0.0, 0, 0.06], approach=[-1, 0, 0], closing=[0, 1, 0])
    tiago, panda = (grasp_columns(wide, side[None], spec).iloc[0] for spec in (TIAGO, PANDA))
    assert tiago["width_m"] == pytest.approx(0.085, abs=1.5e-3)
    assert tiago["width_frac"] == pytest.approx(tiago["width_m"] / 0.09)
    # The panda's open pads already touch the can: the material fills its whole stroke.
    assert panda["width_m"] == pytest.approx(0.08, abs=1e-3) and panda["width_frac"] > 0.98
    assert tiago["stroke_m"] == 0.09 and panda["stroke_m"] == 0.08
    assert panda["finger_force_n"] == 70.0 and panda["pad_length_m"] == PANDA.pad_size_m[2]
    # The same weight on a stronger hand: less of its squeeze.
    assert panda["weight_per_grip"] == pytest.approx(tiago["weight_per_grip"] * 16 / 70)
    assert panda["torque_per_grip_m"] == pytest.approx(tiago["torque_per_grip_m"] * 16 / 70)
    # Everything about the object and the pose is the hand's business only through the width.
    same = [c for c in (*POSE_COLUMNS, *GEOMETRIC_COLUMNS) if c != "width_m"]
    assert np.allclose(tiago[same].to_numpy(float), panda[same].to_numpy(float))


def test_a_two_hand_table_carries_each_rows_hand():
    ds = make_dataset(grasps_per_object=6, seed=1, grippers=("tiago", "panda"))
    table = LabelledTable.from_dataset(ds)
    rows = table.rows
    assert table.grippers == ["tiago", "panda"]
    per_grasp = rows.drop_duplicates("grasp").set_index("grasp").sort_index()
    expected = np.asarray(ds.gripper_names)[ds.gripper_index]
    assert per_grasp["gripper"].tolist() == expected.tolist()
    for hand, spec in (("tiago", TIAGO), ("panda", PANDA)):
        mine = rows[rows["gripper"] == hand]
        assert (mine["stroke_m"] == spec.max_opening_m).all()
        assert (mine["finger_force_n"] == spec.finger_force_n).all()
        assert (mine["width_m"] <= spec.max_opening_m + 1e-9).all()
    # Each row's features are its own hand's, computed as for that hand alone.
    first = int(np.flatnonzero(ds.gripper_index == 1)[0])
    obj = ds.objects[ds.object_index[first]]
    alone = grasp_columns(ObjectShape.from_dataset_object(obj), ds.poses[first][None], PANDA)
    row = per_grasp.loc[first]
    assert np.allclose(row[alone.columns].to_numpy(float), alone.iloc[0].to_numpy(float))


def test_a_file_made_before_hands_reads_as_tiago():
    from types import SimpleNamespace

    from graspsim.dataset.grippers import StoredGripper

    synthetic = make_dataset(grasps_per_object=3, seed=0)
    hands = ("gripper_names", "gripper_index")  # what a dataset-alike of before hands lacks
    ds = SimpleNamespace(
        **{k: v for k, v in vars(synthetic).items() if k not in hands}, sha256=synthetic.sha256
    )
    table = LabelledTable.from_dataset(ds)
    assert set(table.rows["gripper"]) == {"tiago"} and table.grippers == ["tiago"]
    assert (table.rows["stroke_m"] == TIAGO.max_opening_m).all()

    class OldFile:  # the reader of a file made before hands: TIAGo's, no finger length stored
        grippers = [StoredGripper.default()]

    assert "finger_length_m" not in OldFile.grippers[0].figures
    assert dataset_hands(OldFile()) == [HandFigures.of_spec(TIAGO)]
