"""Goal poses of the gripper: the grasp and the pre-grasp in the world frame.

Frames (4x4 homogeneous transforms; ``T_a_b`` maps coordinates in frame ``b`` to frame ``a``,
so ``T_a_b @ [p_b, 1] = [p_a, 1]`` and ``T_a_c = T_a_b @ T_b_c``):

- ``T_world_object``: the object on the table (the settled start state of the arm world);
- ``T_object_grasp``: the grasp, ``(x, y, z, qx, qy, qz, qw)`` in the object frame (graspsim's
  convention: origin midway between the pads, +z approach, +x closing);
- ``T_world_grasp = T_world_object @ T_object_grasp``: where the grasp site ``gripper/grasp``
  must be.

The paper's Eq. 2, ``T_h^w = T_o^w (T_o^h)^-1``, is the same product: its ``T_o^h`` is the
object in the hand frame, whose inverse is graspsim's ``T_object_grasp``.

The pre-grasp is the grasp backed off along its own approach axis (the grasp frame's +z, world
``a = R_world_grasp[:, 2]``): ``p_pre = p_grasp - d a`` with the same orientation, so the last
``d`` of the reach is a straight move of the open hand along ``a``, as in the lift trial.
"""

from __future__ import annotations

import numpy as np

from graspsim.frames import pose7_to_matrix


def grasp_world(object_world: np.ndarray, grasp_object: np.ndarray) -> np.ndarray:
    """``T_world_grasp = T_world_object @ T_object_grasp`` (``grasp_object`` a pose7)."""
    return np.asarray(object_world, dtype=float) @ pose7_to_matrix(grasp_object)


def pregrasp_world(grasp: np.ndarray, distance_m: float) -> np.ndarray:
    """The grasp pose moved ``distance_m`` back along its approach axis (+z of the grasp)."""
    pre = np.array(grasp, dtype=float)
    pre[:3, 3] -= distance_m * pre[:3, 2]
    return pre
