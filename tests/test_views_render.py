"""Rendered views (graspsim.views.render): depth in metres along the optical axis, segmentation
by meaning, and back-projected object pixels on the object's own mesh."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest
import trimesh

from graspsim.assets.objects import get_object
from graspsim.scene.hand_world import TrialWorld
from graspsim.views.cameras import Camera, intrinsics_from_fov, look_at, mujoco_camera_matrix
from graspsim.views.cloud import point_cloud
from graspsim.views.observe import make_camera, object_centre_world
from graspsim.views.render import SEGMENT_IDS, ViewRenderer

SIZE = (160, 120)  # small: a view costs milliseconds, the geometry is the same


@pytest.fixture(scope="module", params=["coke_can", "mug_classic"])
def world(request):
    record = get_object(request.param)
    world = TrialWorld.build(record)
    world.set_state(world.start_state)
    renderer = ViewRenderer(world.model, *SIZE, object_name=record.name)
    yield record, world, renderer
    renderer.close()


@pytest.mark.parametrize("camera_name, seed", [("head", 0), ("shell", 1), ("shell", 4)])
def test_back_projected_object_pixels_lie_on_the_mesh(world, camera_name, seed):
    record, world, renderer = world
    T_world_object = world.start_object_pose_world()
    camera = make_camera(camera_name, record, T_world_object, SIZE, np.random.default_rng(seed))
    view = renderer.render(world.data, camera)
    points = point_cloud(
        view.depth, camera.intrinsics, frame="world", T_world_camera=camera.T_world_camera,
        segmentation=view.segmentation, segment=SEGMENT_IDS["object"],
    )  # fmt: skip
    assert len(points) > 30, f"the object fills {len(points)} pixels"
    mesh = record.mesh.copy()
    mesh.apply_transform(T_world_object)
    _, distance, _ = trimesh.proximity.closest_point(mesh, points)
    assert np.median(distance) < 1e-3
    assert np.percentile(distance, 95) < 2e-3
    # The table's pixels lie on its top (those of its legs do not: only the top's are taken).
    table = point_cloud(
        view.depth, camera.intrinsics, frame="world", T_world_camera=camera.T_world_camera,
        segmentation=view.segmentation, segment=SEGMENT_IDS["table"],
    )  # fmt: skip
    assert np.median(np.abs(table[:, 2] - 0.75)) < 1e-3
    # The object frame: the points sit inside the object's box.
    local = point_cloud(
        view.depth, camera.intrinsics, frame="object", T_world_camera=camera.T_world_camera,
        T_world_object=T_world_object, segmentation=view.segmentation, segment=1,
    )  # fmt: skip
    lower, upper = record.mesh.bounds
    assert np.all(local >= lower - 2e-3) and np.all(local <= upper + 2e-3)


def test_views_are_typed_and_nothing_seen_has_depth_zero(world):
    record, world, renderer = world
    centre = object_centre_world(record, world.start_object_pose_world())
    # Level, looking over the table at the horizon: the sky fills the upper half.
    eye = centre + np.array([-0.8, 0.0, 0.0])
    camera = Camera("level", *SIZE, intrinsics_from_fov(*SIZE), look_at(eye, centre))
    view = renderer.render(world.data, camera)
    assert view.rgb.dtype == np.uint8 and view.rgb.shape == (SIZE[1], SIZE[0], 3)
    assert view.depth.dtype == np.float32 and view.segmentation.dtype == np.int16
    sky = view.segmentation == SEGMENT_IDS["background"]
    assert sky[0].all() and not sky[-1].any()
    assert np.all(view.depth[sky] == 0) and np.all(view.depth[~sky] > 0)
    assert SEGMENT_IDS["gripper"] not in view.segmentation  # the parked hand is never drawn


def test_props_can_be_hidden(world):
    record, world, renderer = world
    camera = make_camera("head", record, world.start_object_pose_world(), SIZE, None)
    with_props = renderer.render(world.data, camera)
    without = renderer.render(world.data, camera, props=False)
    for prop in ("bin", "glass"):
        assert SEGMENT_IDS[prop] in with_props.segmentation
        assert SEGMENT_IDS[prop] not in without.segmentation
    np.testing.assert_array_equal(
        with_props.segmentation == 1, without.segmentation == 1
    )  # the object is seen alike (no prop stands in front of it from the head)
    # Hiding is undone: the model's geom groups are as they were.
    again = renderer.render(world.data, camera)
    np.testing.assert_array_equal(again.segmentation, with_props.segmentation)


PLANE_XML = """
<mujoco>
  <visual><headlight ambient="0.4 0.4 0.4" diffuse="0.5 0.5 0.5"/></visual>
  <worldbody>
    <geom name="ground" type="plane" size="5 5 0.1" rgba="0.6 0.6 0.6 1"/>
    <geom name="box" type="box" pos="0.1 0.05 0.1" size="0.05 0.04 0.1" rgba="0.8 0.2 0.2 1"/>
    <camera name="cam" pos="{pos}" xyaxes="{xyaxes}" fovy="45"/>
  </worldbody>
</mujoco>
"""


def _plane_scene(T_world_camera):
    R = mujoco_camera_matrix(T_world_camera)
    xml = PLANE_XML.format(
        pos=" ".join(map(str, T_world_camera[:3, 3])),
        xyaxes=" ".join(map(str, np.concatenate([R[:, 0], R[:, 1]]))),
    )
    model = mujoco.MjModel.from_xml_string(xml)
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    return model, data


def test_depth_is_metres_along_the_optical_axis():
    """Straight down from 1.3 m onto a plane: every ground pixel reads 1.3 (the ray lengths
    differ; the depth along the axis does not)."""
    T = look_at([0.0, 0.0, 1.3], [0.0, 0.0, 0.0], world_up=(1.0, 0.0, 0.0))
    model, data = _plane_scene(T)
    camera = Camera("down", *SIZE, intrinsics_from_fov(*SIZE), T)
    with ViewRenderer(model, *SIZE) as renderer:
        view = renderer.render(data, camera)
    points = point_cloud(view.depth, camera.intrinsics, frame="world", T_world_camera=T)
    x, y = points[:, 0], points[:, 1]
    # The box (centre (0.1, 0.05), half-sizes 0.05 x 0.04, 0.2 m tall), with 5 mm to spare.
    on_top = (np.abs(x - 0.1) < 0.045) & (np.abs(y - 0.05) < 0.035)
    on_ground = (np.abs(x - 0.1) > 0.055) | (np.abs(y - 0.05) > 0.045)
    depth = view.depth[view.depth > 0]  # back_project's order: row-major
    assert on_ground.mean() > 0.8 and on_top.sum() > 50
    np.testing.assert_allclose(depth[on_ground & (points[:, 2] < 0.1)], 1.3, atol=2e-4)
    np.testing.assert_allclose(depth[on_top & (points[:, 2] > 0.1)], 1.1, atol=2e-4)
    assert np.all(depth > 0)  # the plane fills the view: nothing is "not seen"


def test_pose_renders_as_mujoco_s_own_camera_at_that_pose():
    """The GL-camera override gives the picture a model <camera> at the same pose gives."""
    T = look_at([0.9, -0.6, 0.7], [0.05, 0.0, 0.05])
    model, data = _plane_scene(T)
    camera = Camera("oblique", *SIZE, intrinsics_from_fov(*SIZE), T)
    with ViewRenderer(model, *SIZE) as renderer:
        ours = renderer.render(data, camera)
    with mujoco.Renderer(model, SIZE[1], SIZE[0]) as native:
        native.update_scene(data, camera="cam")
        native.enable_depth_rendering()
        depth = native.render()
    seen = ours.depth > 0
    np.testing.assert_allclose(ours.depth[seen], depth[seen], rtol=1e-5)


def test_randomized_looks_change_the_rgb_alone_and_are_undone(world):
    record, world, renderer = world
    camera = make_camera("head", record, world.start_object_pose_world(), SIZE, None)
    plain = renderer.render(world.data, camera)
    before = (world.model.geom_rgba.copy(), world.model.light_diffuse.copy())
    looks = [
        renderer.render(world.data, camera, randomize=np.random.default_rng(s)) for s in (0, 0, 1)
    ]
    np.testing.assert_array_equal(looks[0].rgb, looks[1].rgb)  # seeded
    assert not np.array_equal(looks[0].rgb, looks[2].rgb)
    assert not np.array_equal(looks[0].rgb, plain.rgb)
    for view in looks:
        np.testing.assert_array_equal(view.depth, plain.depth)
        np.testing.assert_array_equal(view.segmentation, plain.segmentation)
    np.testing.assert_array_equal(world.model.geom_rgba, before[0])
    np.testing.assert_array_equal(world.model.light_diffuse, before[1])
    np.testing.assert_array_equal(renderer.render(world.data, camera).rgb, plain.rgb)
