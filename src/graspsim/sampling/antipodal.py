"""Antipodal candidates (as in ACRONYM / GraspGen data generation).

1. sample surface points ``p1`` with outward normals ``n1``, area-weighted;
2. cast a ray from ``p1`` along ``-n1`` through the object; every exit ``p2`` (outward
   normal ``n2``) within reach is an opposite contact (through a thin wall, or across the body);
3. keep the pair if ``min_width <= |p2 - p1| <= max_width`` (the hand's opening less
   ``width_clearance_m``) and both normals lie inside the
   friction cone about the contact axis ``a = (p2 - p1) / |p2 - p1|``:
   ``angle(-n1, a) <= atan(mu)`` and ``angle(n2, a) <= atan(mu)``;
4. the grasp x axis is ``+-a``; approach directions ``z`` are spread evenly (random phase) by
   rotating a vector perpendicular to ``a`` about ``a``;
5. the origin is ``(p1 + p2) / 2 - d z`` with ``d`` uniform in ``[0, h - m]``, ``h`` the
   hand's pad half-length and ``m`` the margin short of the tips, ``depth_margin_m`` capped at
   half of ``h`` (:func:`contact_depth_range`): the contacts lie anywhere from the pad centres
   out towards the fingertips, so that low parts (a pan's handle) can be pinched near the tips
   without the long fingers reaching the table. The TIAGo's 110 mm pads take the full 10 mm
   margin (``d`` up to 45 mm); the Franka hand's 17 mm pads 4.25 mm (``d`` up to 4.25 mm).
"""

from __future__ import annotations

import numpy as np
import trimesh
from scipy.spatial.transform import Rotation

from graspsim.assets.grippers import GripperSpec
from graspsim.config import SamplerConfig


def frame_from_axes(closing: np.ndarray, approach: np.ndarray) -> np.ndarray:
    """Rotation matrix with columns x = closing, y = z x x, z = approach (unit, orthogonal)."""
    return np.stack([closing, np.cross(approach, closing), approach], axis=-1)


def surface_samples(
    mesh: trimesh.Trimesh, count: int, rng: np.random.Generator
) -> tuple[np.ndarray, np.ndarray]:
    """``count`` area-weighted random surface points and their outward face normals."""
    areas = mesh.area_faces
    faces = rng.choice(len(areas), size=count, p=areas / areas.sum())
    u, v = rng.random(count), rng.random(count)
    flip = u + v > 1
    u[flip], v[flip] = 1 - u[flip], 1 - v[flip]
    a, b, c = (mesh.triangles[faces][:, k] for k in range(3))
    return a + u[:, None] * (b - a) + v[:, None] * (c - a), mesh.face_normals[faces]


def antipodal_pairs(
    mesh: trimesh.Trimesh,
    count: int,
    rng: np.random.Generator,
    config: SamplerConfig,
    max_width_m: float,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Contact pairs that pass the width and friction tests: ``(centres, axes, widths)``.

    Every exit of the ray within reach is a candidate opposite contact: through a thin wall
    (a finger inside a cup) as well as across the whole body (the far side of a closed can).
    """
    points, normals = surface_samples(mesh, count, rng)
    origins = points - 1e-5 * normals  # start just inside, so the ray does not hit p1 itself
    directions = -normals
    hits, ray, tri = mesh.ray.intersects_location(origins, directions, multiple_hits=True)
    if len(hits) == 0:
        return np.zeros((0, 3)), np.zeros((0, 3)), np.zeros(0)
    width = np.linalg.norm(hits - points[ray], axis=1)
    exit_normal = mesh.face_normals[tri]
    leaving = np.einsum("ij,ij->i", exit_normal, directions[ray]) > 0
    keep = leaving & (width >= config.min_width_m) & (width <= max_width_m)
    hits, ray, width, exit_normal = hits[keep], ray[keep], width[keep], exit_normal[keep]
    axis = (hits - points[ray]) / width[:, None]
    cos_limit = np.cos(np.arctan(config.friction_mu))
    inside_cones = (np.einsum("ij,ij->i", -normals[ray], axis) >= cos_limit) & (
        np.einsum("ij,ij->i", exit_normal, axis) >= cos_limit
    )
    centres = (points[ray] + hits) / 2
    return centres[inside_cones], axis[inside_cones], width[inside_cones]


def spread_approaches(axis: np.ndarray, count: int, rng: np.random.Generator) -> np.ndarray:
    """``count`` unit vectors perpendicular to ``axis``, evenly spaced from a random phase."""
    helper = np.array([0.0, 0.0, 1.0]) if abs(axis[2]) < 0.9 else np.array([1.0, 0.0, 0.0])
    first = np.cross(axis, helper)
    first /= np.linalg.norm(first)
    second = np.cross(axis, first)
    angles = rng.uniform(0, 2 * np.pi) + np.arange(count) * 2 * np.pi / count
    return np.cos(angles)[:, None] * first + np.sin(angles)[:, None] * second


def contact_depth_range(config: SamplerConfig, gripper: GripperSpec) -> float:
    """The furthest the contacts sit from the pad centres towards the tips: the pads'
    half-length less ``depth_margin_m``, the margin capped at half the half-length (a short pad,
    the Franka hand's 8.5 mm, keeps its outer half clear rather than no room at all)."""
    half = gripper.pad_half_length_m
    return half - min(config.depth_margin_m, half / 2)


def antipodal_candidates(
    mesh: trimesh.Trimesh,
    count: int,
    rng: np.random.Generator,
    config: SamplerConfig,
    gripper: GripperSpec,
) -> tuple[np.ndarray, np.ndarray]:
    """About ``count`` pose7 candidates for ``gripper`` (before collision checks), shuffled, and
    their widths."""
    pairs = max(count // config.approaches_per_pair, 1)
    max_width = gripper.max_opening_m - config.width_clearance_m
    max_depth = contact_depth_range(config, gripper)
    centres, axes, widths = antipodal_pairs(mesh, 4 * pairs, rng, config, max_width)
    poses, pose_widths = [], []
    for centre, axis, width in zip(centres, axes, widths, strict=True):
        if rng.random() < 0.5:
            axis = -axis  # the gripper is symmetric: both closing signs are the same contacts
        for approach in spread_approaches(axis, config.approaches_per_pair, rng):
            quat = Rotation.from_matrix(frame_from_axes(axis, approach)).as_quat()
            depth = rng.uniform(0.0, max_depth)
            poses.append(np.concatenate([centre - depth * approach, quat]))
            pose_widths.append(width)
    if not poses:
        return np.zeros((0, 7)), np.zeros(0)
    order = rng.permutation(len(poses))
    return np.asarray(poses)[order], np.asarray(pose_widths)[order]
