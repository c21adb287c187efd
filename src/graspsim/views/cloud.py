"""Back-projection of a view into a point cloud (pure numpy: the dataset reader calls it).

A pixel ``(u, v)`` (column, row; centres at integers) with depth ``z`` (metres along the optical
axis) is the camera-frame point ``x = (u - cx) z / fx``, ``y = (v - cy) z / fy``, ``z`` (OpenCV
axes, :mod:`graspsim.views.cameras`); ``p_world = T_world_camera @ p_camera`` and
``p_object = T_world_object^-1 @ p_world``. Pixels of depth 0 (nothing seen, or dropped by the
noise model) give no point.
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from typing import Any

import numpy as np

FRAMES = ("camera", "world", "object")


def back_project(
    depth: np.ndarray, intrinsics: np.ndarray, mask: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """Camera-frame points (N, 3) of the pixels with depth > 0 (and ``mask``), and their pixel
    indices (N, 2) as ``(row, column)``."""
    depth = np.asarray(depth, dtype=np.float64)
    if depth.ndim != 2:
        raise ValueError(f"depth must be (H, W), got shape {depth.shape}")
    K = np.asarray(intrinsics, dtype=np.float64)
    keep = np.isfinite(depth) & (depth > 0)
    if mask is not None:
        keep &= np.asarray(mask, dtype=bool)
    rows, cols = np.nonzero(keep)
    z = depth[rows, cols]
    x = (cols - K[0, 2]) * z / K[0, 0]
    y = (rows - K[1, 2]) * z / K[1, 1]
    return np.column_stack([x, y, z]), np.column_stack([rows, cols])


def _transform(points: np.ndarray, transform: np.ndarray) -> np.ndarray:
    transform = np.asarray(transform, dtype=np.float64)
    return points @ transform[:3, :3].T + transform[:3, 3]


def point_cloud(
    depth: np.ndarray,
    intrinsics: np.ndarray,
    *,
    frame: str = "camera",
    T_world_camera: np.ndarray | None = None,
    T_world_object: np.ndarray | None = None,
    segmentation: np.ndarray | None = None,
    segment: int | None = None,
) -> np.ndarray:
    """The view's points (N, 3) in ``frame`` ("camera", "world" or "object"; the last two need
    ``T_world_camera``, "object" also ``T_world_object``), only the pixels whose
    ``segmentation`` equals ``segment`` when it is given."""
    if frame not in FRAMES:
        raise ValueError(f"frame must be one of {', '.join(FRAMES)}, got {frame!r}")
    mask = None
    if segment is not None:
        if segmentation is None:
            raise ValueError("segment given without a segmentation")
        mask = np.asarray(segmentation) == segment
    points, _ = back_project(depth, intrinsics, mask)
    if frame == "camera":
        return points
    if T_world_camera is None:
        raise ValueError(f"frame {frame!r} needs T_world_camera")
    points = _transform(points, T_world_camera)
    if frame == "world":
        return points
    if T_world_object is None:
        raise ValueError("frame 'object' needs T_world_object")
    return _transform(points, np.linalg.inv(np.asarray(T_world_object, dtype=np.float64)))


def grasps_in_camera(
    poses7: np.ndarray, T_world_object: np.ndarray, T_world_camera: np.ndarray
) -> np.ndarray:
    """Grasp frames (N, 4, 4) in a view's camera frame (OpenCV axes) from grasp poses (N, 7) in
    the object frame: ``T_camera_grasp = T_world_camera^-1 @ T_world_object @ T_object_grasp``."""
    from scipy.spatial.transform import Rotation

    poses7 = np.asarray(poses7, dtype=np.float64).reshape(-1, 7)
    T_object_grasp = np.tile(np.eye(4), (len(poses7), 1, 1))
    if len(poses7):
        T_object_grasp[:, :3, :3] = Rotation.from_quat(poses7[:, 3:]).as_matrix()
    T_object_grasp[:, :3, 3] = poses7[:, :3]
    T_camera_object = np.linalg.inv(np.asarray(T_world_camera, dtype=np.float64)) @ np.asarray(
        T_world_object, dtype=np.float64
    )
    return T_camera_object @ T_object_grasp


def voxel_downsample(points: np.ndarray, voxel_m: float) -> np.ndarray:
    """One point per occupied ``voxel_m`` cube: the mean of the points in it (M, 3), in the
    order of the cubes' first points. A near camera's dense pixels and a far one's sparse ones
    then give the same density, and the noise is averaged within a cube."""
    points = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    if len(points) == 0:
        return points
    keys = np.floor(points / voxel_m).astype(np.int64)
    _, first, inverse = np.unique(keys, axis=0, return_index=True, return_inverse=True)
    inverse = inverse.reshape(-1)
    sums = np.zeros((len(first), 3))
    np.add.at(sums, inverse, points)
    means = sums / np.bincount(inverse, minlength=len(first))[:, None]
    return means[np.argsort(first, kind="stable")]


def estimate_normals(points: np.ndarray, viewpoint: np.ndarray, k: int = 16) -> np.ndarray:
    """Unit normals (N, 3) of a cloud seen from ``viewpoint``: at each point the eigenvector of
    the smallest eigenvalue of its ``k`` nearest neighbours' covariance (the plane they lie
    in), turned to face the viewpoint (a surface the camera sees faces it: outward)."""
    from scipy.spatial import cKDTree

    points = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    if len(points) < 3:
        raise ValueError("a normal needs at least 3 points")
    k = min(k, len(points))
    _, neighbours = cKDTree(points).query(points, k=k)
    local = points[neighbours] - points[neighbours].mean(axis=1, keepdims=True)
    covariance = np.einsum("nki,nkj->nij", local, local)
    _, vectors = np.linalg.eigh(covariance)
    normals = vectors[:, :, 0]
    towards = np.asarray(viewpoint, dtype=np.float64) - points
    flip = np.einsum("ij,ij->i", normals, towards) < 0
    normals[flip] *= -1
    return normals


def segment_ids(view: Mapping[str, Any]) -> dict[str, int]:
    """The class ids of a stored view (its ``segmentation_ids`` JSON)."""
    raw = view["segmentation_ids"]
    raw = raw.item() if isinstance(raw, np.ndarray) else raw
    return {str(k): int(v) for k, v in json.loads(raw).items()}


def view_point_cloud(
    view: Mapping[str, Any], frame: str = "camera", segment: str | None = "object"
) -> np.ndarray:
    """:func:`point_cloud` of a stored view (an ``observe`` npz, or any mapping with its keys);
    ``segment`` is a class name ("object", "table", ...) or None for every pixel."""
    segment_id = None
    if segment is not None:
        ids = segment_ids(view)
        if segment not in ids:
            raise ValueError(f"unknown segment {segment!r}: one of {', '.join(ids)}")
        segment_id = ids[segment]
    return point_cloud(
        np.asarray(view["depth"]), np.asarray(view["intrinsics"]), frame=frame,
        T_world_camera=np.asarray(view["T_world_camera"]),
        T_world_object=np.asarray(view["T_world_object"]),
        segmentation=np.asarray(view["segmentation"]), segment=segment_id,
    )  # fmt: skip


__all__ = [
    "FRAMES",
    "back_project",
    "estimate_normals",
    "grasps_in_camera",
    "point_cloud",
    "segment_ids",
    "view_point_cloud",
    "voxel_downsample",
]
