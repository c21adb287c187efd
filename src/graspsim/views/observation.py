"""One depth view of an object, checked once at the boundary: what ``label --observation`` reads.

An observation is the depth image, which of its pixels are the object, the camera and the
table's height: the keys of a ``graspsim observe`` npz, or of any npz a user writes with

=====================  ==============================================================
``depth``              (H, W) metres along the optical axis; 0 or NaN where nothing is seen
``mask``               (H, W) bool, the object's pixels; or else
``segmentation``       (H, W) ints with ``segmentation_ids`` (JSON ``{"object": id, ...}``;
                       graspsim's ids when absent)
``intrinsics``         (3, 3) pinhole ``K`` (OpenCV: pixel centres at integers)
``T_world_camera``     (4, 4) the camera in the world, OpenCV axes (+z forward, +y down)
``table_height_m``     the table top's height in the world (+z up)
=====================  ==============================================================

and optionally ``T_world_object`` and ``meta`` (JSON, ``observe``'s: its ``object``). Nothing of
the object's model is read: its points are the back-projected masked pixels
(:mod:`graspsim.views.cloud`), thinned to one point per ``voxel_m`` cube so that a near and a far
camera give the same density, with normals from their neighbours.
"""

from __future__ import annotations

import json
import zipfile
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path
from typing import Any

import numpy as np
from scipy.ndimage import minimum_filter

from graspsim.errors import InputError
from graspsim.views.cameras import project
from graspsim.views.cloud import back_project, estimate_normals, voxel_downsample
from graspsim.views.render import SEGMENT_IDS

REQUIRED = ("depth", "intrinsics", "T_world_camera", "table_height_m")
VOXEL_M = 0.003  # the cloud's spacing: finer than any pad, coarser than the noise's grain
OBSTACLE_VOXEL_M = 0.005
OBSTACLE_RADIUS_M = 0.5  # what else is seen this close to the object can block a hand
ABOVE_TABLE_M = 0.01  # seen points this far above the table plane are not the table
MIN_POINTS = 30  # fewer object points than this is no view of an object
# A mask's rim pixels may carry the background's depth (a sensor's edges are shifted or mixed
# against the mask): a pixel further than EDGE_DEPTH_M behind the nearest object depth within
# EDGE_WINDOW pixels is dropped, and then any point with few neighbours (a flying pixel).
# Not an erosion of the mask: that would drop the silhouette, where a slim can's only
# opposing contacts are.
EDGE_WINDOW = 5
EDGE_DEPTH_M = 0.02
NEIGHBOUR_RADIUS_M = 0.01
MIN_NEIGHBOURS = 6
# The lowest visible point of an object at rest lies this close above the table at most (a
# bowl's foot seen from above); higher, the object floats or the table height is wrong.
MAX_BASE_GAP_M = 0.05
BELOW_TABLE_M = 0.01  # points this far below the table plane are not on it
MAX_BELOW_SHARE = 0.05


@dataclass(frozen=True)
class Observation:
    """A checked view: the object's points and outward normals in the world (N, 3), thinned to
    ``VOXEL_M``; the camera; the table height; and what the file names (``object``, may be
    None; ``T_world_object`` when it has one)."""

    points_world: np.ndarray
    normals_world: np.ndarray
    T_world_camera: np.ndarray
    intrinsics: np.ndarray
    image_size: tuple[int, int]  # (W, H)
    table_height_m: float
    object_name: str | None = None
    T_world_object: np.ndarray | None = None
    others_world: np.ndarray | None = None  # what else is seen above the table, near it
    depth_m: np.ndarray | None = None  # (H, W) the depth image, 0 where nothing was seen
    mask: np.ndarray | None = None  # (H, W) the object's pixels with a depth

    @cached_property
    def horizontal_extents(self) -> tuple[np.ndarray, np.ndarray]:
        """``(spans, centre_xy)``: the visible points' horizontal spans along their principal
        axes (the first of the larger variance) and the centre of those spans."""
        xy = self.points_world[:, :2]
        mean = xy.mean(axis=0)
        _, _, axes = np.linalg.svd(xy - mean, full_matrices=False)
        along = (xy - mean) @ axes.T
        low, high = along.min(axis=0), along.max(axis=0)
        return high - low, mean + ((low + high) / 2) @ axes

    @property
    def horizontal_extent_m(self) -> float:
        """The object's visible span along its principal horizontal axis (the hidden side is no
        deeper than a convex object is wide)."""
        return float(self.horizontal_extents[0][0])

    def occluded(self, points_world: np.ndarray) -> np.ndarray:
        """(n,) True where a point hides behind the object's visible surface: it projects onto
        an object pixel and lies 5 mm to :attr:`horizontal_extent_m` behind the depth seen there
        (where a solid could be that the view does not show)."""
        depth_limit_m = self.horizontal_extent_m
        points = np.asarray(points_world, dtype=float).reshape(-1, 3)
        if self.depth_m is None or self.mask is None:  # built without its image: nothing hidden
            return np.zeros(len(points), dtype=bool)
        camera = (points - self.T_world_camera[:3, 3]) @ self.T_world_camera[:3, :3]
        z = camera[:, 2]
        ahead = z > 1e-6
        pixels = np.full((len(points), 2), -1.0)
        pixels[ahead] = np.rint(project(camera[ahead], self.intrinsics))
        u, v = pixels[:, 0], pixels[:, 1]
        width, height = self.image_size
        inside = ahead & (u >= 0) & (u < width) & (v >= 0) & (v < height)
        rows, cols = v[inside].astype(int), u[inside].astype(int)
        result = np.zeros(len(points), dtype=bool)
        seen = self.depth_m[rows, cols]
        behind = z[inside] - seen
        result[inside] = self.mask[rows, cols] & (behind > 0.005) & (behind < depth_limit_m)
        return result

    @cached_property  # read for every candidate a sampler checks
    def obstacle_points_world(self) -> np.ndarray:
        """Every point a hand must not enter: the object's and the others' (M, 3)."""
        if self.others_world is None or len(self.others_world) == 0:
            return self.points_world
        return np.concatenate([self.points_world, self.others_world])

    @property
    def camera_position_world(self) -> np.ndarray:
        return self.T_world_camera[:3, 3]

    @property
    def T_camera_world(self) -> np.ndarray:
        R, t = self.T_world_camera[:3, :3], self.T_world_camera[:3, 3]
        inverse = np.eye(4)
        inverse[:3, :3], inverse[:3, 3] = R.T, -R.T @ t
        return inverse

    @classmethod
    def from_arrays(cls, arrays: dict[str, Any], source: str = "the view") -> Observation:
        """Check ``arrays`` (the npz's keys, module docstring) and build the observation; every
        fault is an :class:`InputError` naming ``source`` and the key."""
        missing = [key for key in REQUIRED if key not in arrays]
        if "mask" not in arrays and "segmentation" not in arrays:
            missing.append("mask (or segmentation)")
        if missing:
            raise InputError(f"{source} lacks {', '.join(missing)}")
        depth = _array(arrays, "depth", source, ndim=2)
        height, width = depth.shape
        K = _array(arrays, "intrinsics", source, shape=(3, 3))
        _check_intrinsics(K, width, height, source)
        T = _array(arrays, "T_world_camera", source, shape=(4, 4))
        _check_rigid(T, f"{source}: T_world_camera")
        table = _array(arrays, "table_height_m", source, shape=())
        table_height = float(table)
        mask = _object_mask(arrays, depth.shape, source)
        seen = np.isfinite(depth) & (depth > 0)
        if not seen.any():
            raise InputError(f"{source}: the depth is zero or NaN everywhere: nothing was seen")
        if not mask.any():
            raise InputError(f"{source}: the object mask is empty")
        clean = np.where(seen, depth, 0.0)
        camera_points, _ = back_project(clean, K, _on_the_object(clean, mask & seen))
        if len(camera_points) < MIN_POINTS:
            raise InputError(
                f"{source}: {len(camera_points)} object pixels have a depth (at least "
                f"{MIN_POINTS} are needed)"
            )
        world = camera_points @ T[:3, :3].T + T[:3, 3]
        _check_table_below(world, table_height, T, source)
        points = _without_strays(voxel_downsample(world, VOXEL_M))
        if len(points) < MIN_POINTS:
            raise InputError(f"{source}: the object's depth is scattered: too few points have "
                             "neighbours within 1 cm")  # fmt: skip
        normals = estimate_normals(points, T[:3, 3])
        others = _other_points(depth, seen & ~mask, K, T, table_height, points.mean(axis=0))
        meta = _meta(arrays)
        T_world_object = None
        if "T_world_object" in arrays:
            T_world_object = _array(arrays, "T_world_object", source, shape=(4, 4))
            _check_rigid(T_world_object, f"{source}: T_world_object")
        name = meta.get("object")
        return cls(
            points, normals, T, K, (width, height), table_height,
            None if name is None else str(name), T_world_object, others,
            np.where(seen, depth, 0.0), mask & seen,
        )  # fmt: skip


def load_observation(path: str | Path) -> Observation:
    """The observation of an npz file (``graspsim observe -o``, or one with the same keys)."""
    path = Path(path)
    if not path.is_file():
        raise InputError(f"no observation file {path}")
    try:
        with np.load(path, allow_pickle=False) as stored:
            arrays = {key: stored[key] for key in stored.files}
    except (OSError, ValueError, zipfile.BadZipFile, EOFError) as exc:
        raise InputError(f"{path} is not a readable npz: {exc}") from None
    return Observation.from_arrays(arrays, str(path))


def _array(
    arrays: dict[str, Any],
    key: str,
    source: str,
    *,
    ndim: int | None = None,
    shape: tuple[int, ...] | None = None,
) -> np.ndarray:
    try:
        value = np.asarray(arrays[key], dtype=np.float64)
    except (TypeError, ValueError):
        raise InputError(f"{source}: {key} is not numeric") from None
    if ndim is not None and value.ndim != ndim:
        raise InputError(f"{source}: {key} must have {ndim} dimensions, got shape {value.shape}")
    if shape is not None and value.shape != shape:
        raise InputError(f"{source}: {key} must have shape {shape}, got {value.shape}")
    if key != "depth" and not np.all(np.isfinite(value)):
        raise InputError(f"{source}: {key} is not finite")
    return value


def _check_intrinsics(K: np.ndarray, width: int, height: int, source: str) -> None:
    """A pinhole matrix whose principal point lies in the ``width`` x ``height`` image."""
    fx, fy, cx, cy = K[0, 0], K[1, 1], K[0, 2], K[1, 2]
    if not (fx > 0 and fy > 0) or not np.allclose(K[2], [0, 0, 1]) or K[1, 0] or K[2, 0]:
        raise InputError(f"{source}: intrinsics are not a pinhole matrix [[fx,0,cx],[0,fy,cy],"
                         f"[0,0,1]] with fx, fy > 0")  # fmt: skip
    if not (0 < cx < width and 0 < cy < height):
        raise InputError(
            f"{source}: the intrinsics do not match the image: principal point ({cx:g}, {cy:g}) "
            f"lies outside the {width}x{height} depth image"
        )


def _check_rigid(T: np.ndarray, what: str) -> None:
    R = T[:3, :3]
    if (
        not np.allclose(T[3], [0, 0, 0, 1])
        or not np.allclose(R.T @ R, np.eye(3), atol=1e-4)
        or (np.linalg.det(R) < 0)
    ):
        raise InputError(f"{what} is not a rigid transform (a rotation and a translation)")


def _object_mask(arrays: dict[str, Any], shape: tuple[int, int], source: str) -> np.ndarray:
    if "mask" in arrays:
        mask = np.asarray(arrays["mask"])
        if mask.shape != shape:
            raise InputError(f"{source}: mask has shape {mask.shape}, the depth {shape}")
        return mask.astype(bool)
    segmentation = np.asarray(arrays["segmentation"])
    if segmentation.shape != shape:
        raise InputError(
            f"{source}: segmentation has shape {segmentation.shape}, the depth {shape}"
        )
    ids = dict(SEGMENT_IDS)
    if "segmentation_ids" in arrays:
        raw = np.asarray(arrays["segmentation_ids"])
        try:
            ids = {
                str(k): int(v)
                for k, v in json.loads(str(raw.item() if raw.ndim == 0 else raw)).items()
            }
        except (ValueError, TypeError, AttributeError):
            raise InputError(f"{source}: segmentation_ids is not JSON of class ids") from None
    if "object" not in ids:
        raise InputError(f"{source}: segmentation_ids has no 'object' class")
    return segmentation == ids["object"]


def _check_table_below(points: np.ndarray, table: float, T: np.ndarray, source: str) -> None:
    """The object stands on the table: the camera is above it, its points are not under it,
    and its lowest visible point is near it."""
    if T[2, 3] <= table:
        raise InputError(f"{source}: the camera (z = {T[2, 3]:.3f} m) is not above the table "
                         f"(table_height_m = {table:.3f})")  # fmt: skip
    below = float(np.mean(points[:, 2] < table - BELOW_TABLE_M))
    if below > MAX_BELOW_SHARE:
        raise InputError(
            f"{source}: {below:.0%} of the object's points lie under the table plane "
            f"(table_height_m = {table:.3f}): no table below the object"
        )
    gap = float(points[:, 2].min() - table)
    if gap > MAX_BASE_GAP_M:
        raise InputError(
            f"{source}: no table below the object: its lowest visible point is {gap * 1000:.0f} mm "
            f"above table_height_m = {table:.3f} (an object at rest stands on the table)"
        )


def _on_the_object(depth: np.ndarray, mask: np.ndarray) -> np.ndarray:
    """The mask's pixels whose depth lies within ``EDGE_DEPTH_M`` of the nearest object depth
    around them (``EDGE_WINDOW`` pixels): the background's depth on the object's rim is not."""
    nearest = minimum_filter(np.where(mask, depth, np.inf), size=EDGE_WINDOW, mode="nearest")
    return mask & (depth <= nearest + EDGE_DEPTH_M)


def _without_strays(points: np.ndarray) -> np.ndarray:
    """``points`` less those with fewer than ``MIN_NEIGHBOURS`` others within
    ``NEIGHBOUR_RADIUS_M``."""
    from scipy.spatial import cKDTree

    counts = cKDTree(points).query_ball_point(points, NEIGHBOUR_RADIUS_M, return_length=True)
    return points[np.asarray(counts) > MIN_NEIGHBOURS]


def _other_points(
    depth: np.ndarray,
    pixels: np.ndarray,
    K: np.ndarray,
    T: np.ndarray,
    table: float,
    centre: np.ndarray,
) -> np.ndarray:
    """The seen points that are not the object, above the table and near the object (a bin, a
    glass), thinned to ``OBSTACLE_VOXEL_M``."""
    camera_points, _ = back_project(np.where(pixels, depth, 0.0), K, pixels)
    world = camera_points @ T[:3, :3].T + T[:3, 3]
    near = (world[:, 2] > table + ABOVE_TABLE_M) & (
        np.linalg.norm(world - centre, axis=1) < OBSTACLE_RADIUS_M
    )
    return voxel_downsample(world[near], OBSTACLE_VOXEL_M)


def _meta(arrays: dict[str, Any]) -> dict[str, Any]:
    if "meta" not in arrays:
        return {}
    raw = np.asarray(arrays["meta"])
    try:
        meta = json.loads(str(raw.item() if raw.ndim == 0 else raw))
    except (ValueError, TypeError):
        return {}
    return meta if isinstance(meta, dict) else {}


__all__ = ["Observation", "load_observation"]
