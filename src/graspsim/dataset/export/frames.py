"""The exported formats' gripper frames, from graspsim's pad-centre grasp frame.

graspsim's grasp frame (README): origin midway between the pads, +z the approach (palm towards the
object), +x the closing axis, y = z x x. ACRONYM's and GraspGen's gripper frames have the same
axes (+z approach, the fingers on +-x) but sit at the hand's base, behind the contact centre, so an
exported transform is the grasp pose times a pure translation back along the approach:

    T_export = T_object_grasp @ T_offset,   T_offset = [[I, -c], [0, 1]]

where ``c`` is the contact centre in the exported frame: ``(0, 0, d)``. Back again:
``T_object_grasp = T_export @ [[I, c], [0, 1]]``, and ``T_export @ [0, 0, d, 1]`` is the pad
centre in the object frame.

- ACRONYM: ``d = ACRONYM_CONTACT_OFFSET_M`` (0.1034 m, the Franka hand's base to its finger pads'
  centre: Franka's flange-to-TCP distance, and ``gripper_depth`` of Contact-GraspNet, which trains
  on ACRONYM) for every hand, so that a learner trained on ACRONYM sees the frame it knows.
- GraspGen: the hand's own base link, as GraspGen's per-gripper configs define it: ``c`` is the
  pad centre seen from the hand's flange (the root body of its MJCF), with the grasp frame's axes
  (:func:`hand_contact_offset`): TIAGo 0.165 m, the Franka hand 0.1029 m, the 2F-85 0.14847 m.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

from graspsim.errors import InputError

# Franka hand: its base (ACRONYM's gripper frame) to the centre between its finger pads, metres.
ACRONYM_CONTACT_OFFSET_M = 0.1034


def pose_matrices(poses: np.ndarray) -> np.ndarray:
    """(N, 7) x y z qx qy qz qw -> (N, 4, 4) homogeneous transforms."""
    poses = np.asarray(poses, dtype=np.float64).reshape(-1, 7)
    transforms = np.tile(np.eye(4), (len(poses), 1, 1))
    if len(poses):
        transforms[:, :3, :3] = Rotation.from_quat(poses[:, 3:]).as_matrix()
        transforms[:, :3, 3] = poses[:, :3]
    return transforms


def offset_transform(contact: np.ndarray) -> np.ndarray:
    """``T_offset``: the exported frame in the grasp frame, for a contact centre ``contact``
    (3,) in the exported frame."""
    offset = np.eye(4)
    offset[:3, 3] = -np.asarray(contact, dtype=np.float64)
    return offset


def export_transforms(poses: np.ndarray, contact: np.ndarray) -> np.ndarray:
    """(N, 4, 4) ``T_export = T_object_grasp @ T_offset`` of graspsim poses (N, 7)."""
    return pose_matrices(poses) @ offset_transform(contact)


def hand_contact_offset(mjcf_path: Path, grasp_site: str, mount_site: str) -> np.ndarray:
    """The pad centre (the grasp site's origin) in a frame at the hand's flange (``mount_site``)
    with the grasp frame's axes: (3,), metres, ``(0, 0, d)`` for a hand whose pads hang on the
    flange's axis."""
    import mujoco

    try:
        model = mujoco.MjModel.from_xml_path(str(mjcf_path))
    except (ValueError, OSError) as exc:
        raise InputError(f"cannot compile the stored hand {mjcf_path}: {exc}") from None
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    ids = []
    for name in (grasp_site, mount_site):
        site = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, name)
        if site < 0:
            raise InputError(f"the stored hand {mjcf_path} has no site {name!r}")
        ids.append(site)
    grasp, mount = ids
    rotation = data.site_xmat[grasp].reshape(3, 3)
    return rotation.T @ (data.site_xpos[grasp] - data.site_xpos[mount])
