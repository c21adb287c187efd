"""Grasp candidates for a parallel gripper: antipodal and uniform samplers.

A grasp is ``g = (x, y, z, qx, qy, qz, qw)``: the grasp frame in the object frame (origin midway
between the pads, +z approach, +x closing direction). Both samplers reject candidates whose open
gripper, at the grasp pose or along the last approach segment, collides with the object or the
table (checked by MuJoCo on the same colliders the trial uses), so bottom grasps never appear.

Antipodal sampling (as in ACRONYM / GraspGen data generation):

1. sample surface points ``p1`` with outward normals ``n1``, area-weighted;
2. cast a ray from ``p1`` along ``-n1`` through the object; the first exit ``p2`` (normal ``n2``)
   is the opposite contact;
3. keep the pair if ``|p2 - p1|`` fits between the pads and both normals lie inside the friction
   cone about the contact axis ``a = (p2 - p1) / |p2 - p1|``:
   ``angle(-n1, a) <= atan(mu)`` and ``angle(n2, a) <= atan(mu)``;
4. the grasp x axis is ``a``, the origin ``(p1 + p2) / 2``; approach directions ``z`` are spread
   by rotating a vector perpendicular to ``a`` about ``a``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import trimesh
from scipy.spatial.transform import Rotation

from graspsim.errors import InputError

SAMPLERS = ("antipodal", "uniform")


@dataclass(frozen=True)
class SamplerConfig:
    """Parameters of both samplers."""

    friction_mu: float = 0.5
    max_width_m: float = 0.085  # below the 90 mm opening, leaving the pads room to close onto
    min_width_m: float = 0.002
    approaches_per_pair: int = 8
    approach_distance_m: float = 0.10  # the last approach segment checked for collisions
    approach_checks: int = 6
    uniform_margin_m: float = 0.03


@dataclass(frozen=True)
class GraspSet:
    """Sampled grasps. ``poses`` is (n, 7); ``widths_m`` the contact distance (uniform: NaN)."""

    object_name: str
    sampler: str
    poses: np.ndarray
    widths_m: np.ndarray

    def __len__(self) -> int:
        return len(self.poses)

    def transforms(self) -> np.ndarray:
        """The grasps as (n, 4, 4) transforms ``T_object_grasp``."""
        out = np.tile(np.eye(4), (len(self.poses), 1, 1))
        out[:, :3, :3] = Rotation.from_quat(self.poses[:, 3:]).as_matrix() if len(self) else out[:, :3, :3]
        out[:, :3, 3] = self.poses[:, :3]
        return out


def frame_from_axes(closing: np.ndarray, approach: np.ndarray) -> np.ndarray:
    """Rotation matrix with columns x = closing, y = z x x, z = approach (both unit, orthogonal)."""
    y = np.cross(approach, closing)
    return np.stack([closing, y, approach], axis=-1)


def surface_samples(
    mesh: trimesh.Trimesh, count: int, rng: np.random.Generator
) -> tuple[np.ndarray, np.ndarray]:
    """Area-weighted random points on the surface and their face normals."""
    areas = mesh.area_faces
    faces = rng.choice(len(areas), size=count, p=areas / areas.sum())
    u, v = rng.random(count), rng.random(count)
    flip = u + v > 1
    u[flip], v[flip] = 1 - u[flip], 1 - v[flip]
    triangles = mesh.triangles[faces]
    points = triangles[:, 0] + u[:, None] * (triangles[:, 1] - triangles[:, 0]) + v[:, None] * (
        triangles[:, 2] - triangles[:, 0]
    )
    return points, mesh.face_normals[faces]


def antipodal_pairs(
    mesh: trimesh.Trimesh, count: int, rng: np.random.Generator, config: SamplerConfig
) -> tuple[np.ndarray, np.ndarray]:
    """Contact pairs that pass the width and friction-cone tests: (centres (k,3), axes (k,3), widths).

    Returns ``(centres, axes, widths)`` stacked as ``(k, 7)``: centre xyz, axis xyz, width.
    """
    points, normals = surface_samples(mesh, count, rng)
    origins = points - 1e-5 * normals  # start just inside so the ray does not hit p1 itself
    directions = -normals
    locations, ray_index, tri_index = mesh.ray.intersects_location(
        origins, directions, multiple_hits=True
    )
    # First exit along each ray: the nearest hit whose face normal points along the ray.
    exits = np.full(len(points), np.inf)
    exit_point = np.zeros_like(points)
    exit_normal = np.zeros_like(points)
    if len(locations):
        distance = np.einsum("ij,ij->i", locations - origins[ray_index], directions[ray_index])
        facing = np.einsum("ij,ij->i", mesh.face_normals[tri_index], directions[ray_index]) > 0
        for hit in np.flatnonzero(facing & (distance > 1e-6)):
            ray = ray_index[hit]
            if distance[hit] < exits[ray]:
                exits[ray] = distance[hit]
                exit_point[ray] = locations[hit]
                exit_normal[ray] = mesh.face_normals[tri_index[hit]]
    ok = np.isfinite(exits)
    width = np.linalg.norm(exit_point - points, axis=1)
    ok &= (width >= config.min_width_m) & (width <= config.max_width_m)
    axis = np.zeros_like(points)
    axis[ok] = (exit_point[ok] - points[ok]) / width[ok, None]
    cos_limit = np.cos(np.arctan(config.friction_mu))
    ok &= np.einsum("ij,ij->i", -normals, axis) >= cos_limit
    ok &= np.einsum("ij,ij->i", exit_normal, axis) >= cos_limit
    centres = (points[ok] + exit_point[ok]) / 2
    return np.hstack([centres, axis[ok], width[ok, None]])


def spread_approaches(axis: np.ndarray, count: int, rng: np.random.Generator) -> np.ndarray:
    """``count`` unit approach vectors perpendicular to ``axis``, evenly spaced with a random phase."""
    helper = np.array([0.0, 0.0, 1.0]) if abs(axis[2]) < 0.9 else np.array([1.0, 0.0, 0.0])
    first = np.cross(axis, helper)
    first /= np.linalg.norm(first)
    second = np.cross(axis, first)
    angles = rng.uniform(0, 2 * np.pi) + np.arange(count) * 2 * np.pi / count
    return np.cos(angles)[:, None] * first + np.sin(angles)[:, None] * second


def antipodal_candidates(
    mesh: trimesh.Trimesh, count: int, rng: np.random.Generator, config: SamplerConfig
) -> tuple[np.ndarray, np.ndarray]:
    """Up to ``count`` pose7 candidates (before collision checks) and their widths."""
    poses, widths = [], []
    pairs = antipodal_pairs(mesh, max(4 * count // config.approaches_per_pair, 64), rng, config)
    for row in pairs:
        centre, axis, width = row[:3], row[3:6], row[6]
        if rng.random() < 0.5:
            axis = -axis  # the gripper is symmetric; either closing sign is the same grasp
        for approach in spread_approaches(axis, config.approaches_per_pair, rng):
            quat = Rotation.from_matrix(frame_from_axes(axis, approach)).as_quat()
            poses.append(np.concatenate([centre, quat]))
            widths.append(width)
    if not poses:
        return np.zeros((0, 7)), np.zeros(0)
    order = rng.permutation(len(poses))
    return np.asarray(poses)[order], np.asarray(widths)[order]


def uniform_candidates(
    mesh: trimesh.Trimesh, count: int, rng: np.random.Generator, config: SamplerConfig
) -> tuple[np.ndarray, np.ndarray]:
    """Arbitrary poses: positions uniform in the padded AABB, orientations uniform on SO(3)."""
    lower, upper = mesh.bounds
    margin = config.uniform_margin_m
    positions = rng.uniform(lower - margin, upper + margin, size=(count, 3))
    quats = Rotation.random(count, random_state=rng).as_quat()
    return np.hstack([positions, quats]), np.full(count, np.nan)


def check_sampler(name: str) -> str:
    if name not in SAMPLERS:
        raise InputError(f"unknown sampler {name!r} (choose from {', '.join(SAMPLERS)})")
    return name
