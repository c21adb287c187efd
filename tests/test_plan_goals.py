"""Goal poses: T_world_grasp = T_world_object @ T_object_grasp, the pre-grasp along -approach."""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from graspsim.frames import pose7_to_matrix
from graspsim.plan.goals import grasp_world, pregrasp_world


def _object_pose(yaw_deg: float, position) -> np.ndarray:
    transform = np.eye(4)
    transform[:3, :3] = Rotation.from_euler("z", yaw_deg, degrees=True).as_matrix()
    transform[:3, 3] = position
    return transform


def test_grasp_in_world_composes_object_pose_and_grasp():
    # A grasp 5 cm along the object's +x, approaching along the object's -x (towards it).
    turn = Rotation.from_euler("y", -90, degrees=True)  # grasp +z -> object -x
    grasp = np.concatenate([[0.05, 0.0, 0.06], turn.as_quat()])
    world = grasp_world(_object_pose(90, [0.1, 0.2, 0.75]), grasp)
    # The object turned 90 deg about z: its +x is world +y.
    np.testing.assert_allclose(world[:3, 3], [0.1, 0.25, 0.81], atol=1e-12)
    np.testing.assert_allclose(world[:3, 2], [0, -1, 0], atol=1e-12)
    np.testing.assert_allclose(world, _object_pose(90, [0.1, 0.2, 0.75]) @ pose7_to_matrix(grasp))
    # Identity object pose: the grasp itself.
    np.testing.assert_allclose(grasp_world(np.eye(4), grasp), pose7_to_matrix(grasp))


def test_pregrasp_backs_off_along_the_approach_and_keeps_orientation():
    grasp = grasp_world(
        _object_pose(30, [0, 0, 0.75]), np.array([0.0, 0.0, 0.06, 0.5, 0.5, 0.5, 0.5])
    )
    pre = pregrasp_world(grasp, 0.1)
    np.testing.assert_allclose(pre[:3, :3], grasp[:3, :3])
    np.testing.assert_allclose(grasp[:3, 3] - pre[:3, 3], 0.1 * grasp[:3, 2], atol=1e-12)
    np.testing.assert_allclose(pregrasp_world(grasp, 0.0), grasp)
