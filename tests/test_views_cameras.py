"""Camera intrinsics and poses (graspsim.views.cameras): conventions, round trips, placement."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from graspsim.errors import InputError
from graspsim.views import cameras
from graspsim.views.cameras import (
    field_of_view_deg,
    frustum,
    head_camera,
    intrinsics_from_fov,
    intrinsics_from_frustum,
    look_at,
    mujoco_to_opencv,
    opencv_to_mujoco,
    parse_image_size,
    project,
    shell_camera,
)


def test_the_sensor_field_of_view_at_vga():
    K = intrinsics_from_fov(640, 480)
    horizontal, vertical = field_of_view_deg(K, 640, 480)
    assert vertical == pytest.approx(45.0)
    assert horizontal == pytest.approx(57.8, abs=0.1)  # the Xtion's 58 degrees
    # Pixel centres at integers: the optical axis between the two middle pixels.
    assert K[0, 2] == 319.5 and K[1, 2] == 239.5
    assert K[0, 0] == K[1, 1]


@pytest.mark.parametrize("size", [(640, 480), (97, 31), (1, 1)])
def test_frustum_and_intrinsics_round_trip(size):
    width, height = size
    K = intrinsics_from_fov(width, height)
    K[0, 0] *= 1.07  # non-square pixels and an off-centre principal point too
    K[0, 2] += 3.3
    K[1, 2] -= 1.7
    near = 0.0192
    center, half_width, bottom, top = frustum(K, width, height, near)
    back = intrinsics_from_frustum(center, half_width, bottom, top, near, width, height)
    np.testing.assert_allclose(back, K, rtol=1e-12, atol=1e-9)


def test_frustum_edges_lie_half_a_pixel_beyond_the_outer_centres():
    K = intrinsics_from_fov(640, 480)
    center, half_width, bottom, top = frustum(K, 640, 480, near=1.0)
    # At the plane z = 1, the left edge is u = -0.5, the top edge v = -0.5 (up = -y).
    assert center - half_width == pytest.approx((-0.5 - K[0, 2]) / K[0, 0])
    assert top == pytest.approx((K[1, 2] + 0.5) / K[1, 1])
    assert center == pytest.approx(0.0) and bottom == pytest.approx(-top)


def test_opencv_and_mujoco_camera_axes_round_trip():
    rng = np.random.default_rng(0)
    for rotation in Rotation.random(20, random_state=rng):
        T = np.eye(4)
        T[:3, :3] = rotation.as_matrix()
        T[:3, 3] = rng.normal(size=3)
        pos, forward, up = opencv_to_mujoco(T)
        # MuJoCo looks along its -z with +y up: OpenCV's +z forward and -y (image up).
        np.testing.assert_allclose(forward, T[:3, 2])
        np.testing.assert_allclose(up, -T[:3, 1])
        np.testing.assert_allclose(mujoco_to_opencv(pos, forward, up), T, atol=1e-12)
        R_mujoco = cameras.mujoco_camera_matrix(T)
        np.testing.assert_allclose(-R_mujoco[:, 2], forward, atol=1e-12)
        np.testing.assert_allclose(R_mujoco[:, 1], up, atol=1e-12)


def test_look_at_puts_the_target_on_the_optical_axis_upright():
    eye, target = np.array([0.7, -0.4, 1.3]), np.array([0.0, 0.1, 0.8])
    T = look_at(eye, target)
    K = intrinsics_from_fov(640, 480)
    local = np.linalg.inv(T) @ np.append(target, 1.0)
    np.testing.assert_allclose(project(local[None, :3], K)[0], K[:2, 2], atol=1e-9)
    assert -T[2, 1] > 0  # image up (-y) leans to world up
    assert abs(T[2, 0]) < 1e-12  # no roll: the image's x axis is level
    np.testing.assert_allclose(T[:3, :3] @ T[:3, :3].T, np.eye(3), atol=1e-12)
    assert np.linalg.det(T[:3, :3]) == pytest.approx(1.0)


def test_head_camera_looks_at_the_object_from_the_robot_at_the_table():
    target = np.array([0.0, 0.0, 0.81])
    camera = head_camera(target)
    T = camera.T_world_camera
    torso = cameras.torso_pose_world()
    # The torso from the model: base at (-0.75, 0, 0), torso_lift_link 0.8885 m up + 0.30 lift.
    np.testing.assert_allclose(torso[:3, 3], [-0.812, 0.0, 1.1885], atol=1e-9)
    pan, tilt = cameras.head_angles_towards(target, torso)
    assert abs(pan) < 0.05 and math.radians(-60) < tilt < math.radians(-30)
    # The object on the optical axis, the camera about 1.28 m up behind the table's near edge.
    local = np.linalg.inv(T) @ np.append(target, 1.0)
    np.testing.assert_allclose(project(local[None, :3], camera.intrinsics)[0], [319.5, 239.5],
                               atol=1e-3)  # fmt: skip
    assert 0.6 < local[2] < 1.0
    assert 1.2 < T[2, 3] < 1.4 and -0.6 < T[0, 3] < -0.45
    assert -T[2, 1] > 0  # upright


def test_shell_cameras_are_seeded_and_inside_their_ranges():
    centre, extents = np.array([0.0, 0.0, 0.81]), np.array([0.066, 0.066, 0.122])
    for seed in range(30):
        camera = shell_camera(np.random.default_rng(seed), centre, extents)
        again = shell_camera(np.random.default_rng(seed), centre, extents)
        np.testing.assert_array_equal(camera.T_world_camera, again.T_world_camera)
        offset = camera.position - centre
        distance = np.linalg.norm(offset)
        elevation = math.degrees(math.asin(offset[2] / distance))
        assert 0.4 <= distance <= 1.2 and 20.0 <= elevation <= 80.0
        # Looking at the object: its centre projects near the image centre (within the jitter).
        local = np.linalg.inv(camera.T_world_camera) @ np.append(centre, 1.0)
        u, v = project(local[None, :3], camera.intrinsics)[0]
        assert abs(u - 319.5) < 60 and abs(v - 239.5) < 60
    other = shell_camera(np.random.default_rng(1), centre, extents)
    assert not np.allclose(other.T_world_camera, camera.T_world_camera)


@pytest.mark.parametrize("text", ["0x10", "640", "axb", "10x0", "-5x4", "640x480x3", "99999x10"])
def test_bad_image_sizes_are_refused(text):
    with pytest.raises(InputError):
        parse_image_size(text)


def test_image_size_parses():
    assert parse_image_size("640x480") == (640, 480)
    assert parse_image_size("32X24") == (32, 24)
