"""Poses and frame conventions.

A pose7 is ``(x, y, z, qx, qy, qz, qw)``: a position in metres and a unit quaternion,
scalar-last (as in the paper and in :mod:`scipy.spatial.transform`). MuJoCo stores quaternions
scalar-first; the helpers here convert at the boundary so that the rest of the code never does.

Grasp frame: origin midway between the finger pads, +z the approach direction (palm towards the
object), +x the closing direction (finger to finger), y = z x x.
Object frame: origin at the centre of the bottom face of the object's axis-aligned bounding box
in its resting pose, +z up.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from graspsim.errors import InputError


def normalize_pose7(pose: np.ndarray) -> np.ndarray:
    """Check a pose7 (finite, non-zero quaternion); return it with the quaternion normalised."""
    pose = np.asarray(pose, dtype=float).reshape(-1)
    if pose.shape != (7,):
        raise InputError(f"a pose needs 7 values (x y z qx qy qz qw), got {pose.size}")
    if not np.all(np.isfinite(pose)):
        raise InputError("pose contains NaN or inf")
    norm = np.linalg.norm(pose[3:])
    if norm < 1e-9:
        raise InputError("pose quaternion is zero")
    return np.concatenate([pose[:3], pose[3:] / norm])


def pose7_to_matrix(pose: np.ndarray) -> np.ndarray:
    """4x4 homogeneous transform ``T`` with ``T @ [p_frame, 1] = [p_parent, 1]``."""
    pose = np.asarray(pose, dtype=float)
    transform = np.eye(4)
    transform[:3, :3] = Rotation.from_quat(pose[3:7]).as_matrix()
    transform[:3, 3] = pose[:3]
    return transform


def matrix_to_pose7(transform: np.ndarray) -> np.ndarray:
    """Inverse of :func:`pose7_to_matrix`; the quaternion has qw >= 0."""
    quat = Rotation.from_matrix(transform[:3, :3]).as_quat()
    if quat[3] < 0:
        quat = -quat
    return np.concatenate([transform[:3, 3], quat])


def invert_transform(transform: np.ndarray) -> np.ndarray:
    """``T^-1`` of a rigid transform: ``[R^T, -R^T t]``."""
    inverse = np.eye(4)
    inverse[:3, :3] = transform[:3, :3].T
    inverse[:3, 3] = -transform[:3, :3].T @ transform[:3, 3]
    return inverse


def quat_xyzw_to_wxyz(quat: np.ndarray) -> np.ndarray:
    """scipy / paper order (scalar-last) to MuJoCo order (scalar-first)."""
    quat = np.asarray(quat, dtype=float)
    return np.concatenate([quat[..., 3:4], quat[..., :3]], axis=-1)


def quat_wxyz_to_xyzw(quat: np.ndarray) -> np.ndarray:
    """MuJoCo order (scalar-first) to scipy / paper order (scalar-last)."""
    quat = np.asarray(quat, dtype=float)
    return np.concatenate([quat[..., 1:4], quat[..., 0:1]], axis=-1)
