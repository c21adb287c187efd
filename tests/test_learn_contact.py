"""``graspsim.learn.contact``: what the pads meet, read off meshes whose answer is known (a box,
a cylinder, a thin-walled can, a mug), and the ``contact`` features trained end to end."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh
from scipy.spatial.transform import Rotation

from graspsim.assets.grippers import DEFAULT_GRIPPER
from graspsim.assets.objects import get_object
from graspsim.learn.contact import CONTACT_COLUMNS, contact_columns
from graspsim.learn.features import SCHEMAS, HandFigures
from graspsim.learn.shape import ObjectShape
from graspsim.learn.synthetic import make_dataset
from graspsim.learn.table import LabelledTable
from graspsim.learn.train import train

HAND = HandFigures.of_spec(DEFAULT_GRIPPER, finger_length_m=0.06)
HALF_PAD = DEFAULT_GRIPPER.pad_size_m[2] / 2


def shape_of(mesh: trimesh.Trimesh, opening=None) -> ObjectShape:
    mesh.apply_translation([0, 0, -mesh.bounds[0, 2]])  # standing on z = 0
    return ObjectShape.from_mesh(
        "thing", "other", 0.1, mesh.extents, opening, mesh.vertices, mesh.faces
    )


def pose(position, approach, closing) -> np.ndarray:
    """A grasp pose7 from its approach (+z) and closing (+x) axes."""
    z, x = np.asarray(approach, float), np.asarray(closing, float)
    frame = np.column_stack([x, np.cross(z, x), z])
    return np.array([*position, *Rotation.from_matrix(frame).as_quat()])


def test_a_box_held_across_its_faces():
    box = shape_of(trimesh.creation.box((0.06, 0.04, 0.1)))
    top_down = pose([0, 0, 0.08], [0, 0, -1], [1, 0, 0])
    columns = contact_columns(box, top_down[None], HAND)
    assert set(columns) == set(CONTACT_COLUMNS)
    assert columns["contact_normal_min"][0] == pytest.approx(1.0, abs=1e-6)
    # Solid: each pad squeezes the whole 60 mm, flat faces.
    assert columns["contact_thickness_min_m"][0] == pytest.approx(0.06, abs=1e-4)
    assert columns["contact_curvature_max"][0] == pytest.approx(0.0, abs=1e-6)
    # Pointing down: the tips hang l/2 below the grasp point.
    assert columns["fingertip_height_m"][0] == pytest.approx(0.08 - HALF_PAD, abs=1e-6)
    assert columns["palm_mouth_m"][0] == -1.0  # no mouth


def test_a_grazing_pad_and_a_pad_that_meets_nothing():
    slab = shape_of(trimesh.creation.box((0.02, 0.04, 0.2)))
    tilted = np.array([np.cos(np.radians(60)), 0, np.sin(np.radians(60))])
    side = pose([0, 0, 0.1], [0, 1, 0], tilted)  # closing at 60 deg to the x faces' normals
    columns = contact_columns(slab, side[None], HAND)
    assert columns["contact_normal_min"][0] == pytest.approx(0.5, abs=0.02)
    beside = pose([0.3, 0, 0.05], [0, 1, 0], [1, 0, 0])  # 30 cm off: nothing between the pads
    columns = contact_columns(slab, beside[None], HAND)
    assert columns["contact_normal_max"][0] == 0.0
    assert columns["contact_thickness_max_m"][0] == 0.0


def test_the_curvature_of_a_cylinder_and_a_sphere():
    radius = 0.033
    cylinder = shape_of(trimesh.creation.cylinder(radius=radius, height=0.12, sections=128))
    side = pose([0, 0, 0.06], [0, 1, 0], [1, 0, 0])
    columns = contact_columns(cylinder, side[None], HAND)
    expected = (0.005 / radius) ** 2 / 8  # 1 - |mean n| over a 5 mm disc of the side
    assert columns["contact_curvature_min"][0] == pytest.approx(expected, rel=0.35)
    assert columns["contact_thickness_min_m"][0] == pytest.approx(2 * radius, abs=1e-3)
    # A sphere curves both ways: about twice a cylinder of its radius.
    sphere = shape_of(trimesh.creation.icosphere(subdivisions=5, radius=radius))
    columns = contact_columns(sphere, pose([0, 0, radius], [0, 1, 0], [1, 0, 0])[None], HAND)
    assert columns["contact_curvature_min"][0] == pytest.approx(2 * expected, rel=0.35)


def test_a_thin_wall_and_a_palm_over_the_mouth():
    can = get_object("coke_can")
    shape = ObjectShape.from_record(can)
    height = float(can.extents_m[2])
    side = pose([0, 0, height / 2], [0, 1, 0], [1, 0, 0])
    columns = contact_columns(shape, side[None], HAND)
    assert columns["contact_thickness_max_m"][0] < 0.006  # the can's wall, not its 66 mm
    assert columns["contact_normal_min"][0] > 0.95
    mug = get_object("mug_classic")
    shape = ObjectShape.from_record(mug)
    rim = mug.require_opening()
    above = pose([rim.center_m[0], rim.center_m[1], rim.center_m[2] + 0.02], [0, 0, -1], [1, 0, 0])
    below = pose([0.0, 0.0, 0.02], [0, 1, 0], [1, 0, 0])
    columns = contact_columns(shape, np.stack([above, below]), HAND)
    palm = columns["palm_mouth_m"]
    assert palm[0] == pytest.approx(0.02 - HALF_PAD + HAND.finger_length_m, abs=1e-6)
    assert palm[1] < 0  # a low side grasp: the palm below the rim


def test_the_contact_features_train_and_are_the_geometric_ones_and_more():
    schema = SCHEMAS["contact"]
    assert set(SCHEMAS["geometric"].numeric) < set(schema.numeric)
    assert set(CONTACT_COLUMNS) <= set(schema.numeric)
    table = LabelledTable.from_dataset(make_dataset(grasps_per_object=30, seed=0), contact=True)
    model, report = train(table, features="contact", split="object", seed=0)
    assert model.schema.id == "contact"
    assert report["vote"]["balanced_accuracy"] > 0.6  # the rules are learnt from these too
