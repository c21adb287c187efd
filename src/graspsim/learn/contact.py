"""What the mesh shows near the hand: features any object has, wherever it is grasped.

The geometric features (:mod:`graspsim.learn.features`) place a grasp on the object as a whole
(its height, its distance from the body's axis, the mouth). These read the surface where the
pads meet it, so that a model can carry what it learnt to objects of other shapes. For a grasp
at ``p`` with closing axis ``c``, approach ``a`` and ``b = a x c`` (object frame), a hand of open
gap ``w = 2h``, pads of width ``p_w`` and length ``l``, and finger length ``f``:

- each open pad's face, at ``p +- h c``, is a grid of points ``u a + v b`` (``u`` in 5 steps over
  ``[-l/2, l/2]``, ``v`` in ``{-p_w/2, 0, p_w/2}``); rays from them along the closing direction
  (``-+c``) meet the mesh (trimesh). The pad stops where its face meets material first: the
  smallest distance ``t`` over its grid, within the stroke, is its contact ``q``;
- ``contact_normal_{min,max}``: ``|n . c|`` at the two contacts (``n`` the normal of the face the
  ray met): 1 where the pad meets the surface square on, 0 where it grazes it. The hand is the
  same turned half a turn, so the pair is sorted, not signed;
- ``contact_thickness_{min,max}_m``: from each contact along its ray, the distance to where the
  ray leaves the material: what a pad squeezes (a cup's 3 mm wall, a handle's 20 mm bar);
- ``contact_curvature_{min,max}``: ``1 - |mean n|`` over the normals of
  :data:`SURFACE_SAMPLES` points spread uniformly over the surface (seeded) that lie within
  :data:`CURVATURE_RADIUS_M` of the contact on its own sheet (normals within 90 degrees of
  the contact's: a thin wall's other face is excluded): 0 on a plane, growing with the
  curvature (about ``(r k)^2 / 8`` on a cylinder of curvature ``k``: 0.003 on a can's body);
- ``fingertip_height_m``: the lower of the two pads' tips, each pad closed on its contact
  (its face's centre moved ``t`` along the closing direction, plus ``(l/2) a``), above the
  table (``z = 0`` in the object frame at rest);
- ``palm_mouth_m``: the palm's face, ``p + (l/2 - f) a``, above the mouth's plane
  (``(x - o) . n``; -1 without a mouth, as ``opening_height_m``).

A pad that meets nothing within the stroke reads 0 for its normal, thickness and curvature, and
its tip stays at the open pad.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import trimesh
from scipy.spatial import cKDTree
from scipy.spatial.transform import Rotation

if TYPE_CHECKING:
    from graspsim.learn.features import HandFigures
    from graspsim.learn.shape import ObjectShape

CONTACT_COLUMNS = (
    "contact_normal_min",
    "contact_normal_max",
    "contact_thickness_min_m",
    "contact_thickness_max_m",
    "contact_curvature_min",
    "contact_curvature_max",
    "fingertip_height_m",
    "palm_mouth_m",
)
CURVATURE_RADIUS_M = 0.005
SURFACE_SAMPLES = 30_000  # about 50 within the radius on a can, 15 on a frying pan


def contact_columns(
    shape: ObjectShape, poses: np.ndarray, hand: HandFigures
) -> dict[str, np.ndarray]:
    """The :data:`CONTACT_COLUMNS` of grasps ``poses`` (n, 7) of ``shape`` by ``hand``."""
    poses = np.asarray(poses, dtype=float).reshape(-1, 7)
    n = len(poses)
    p = poses[:, :3]
    rotation = Rotation.from_quat(poses[:, 3:]).as_matrix()
    closing, across, approach = rotation[:, :, 0], rotation[:, :, 1], rotation[:, :, 2]
    half = hand.max_opening_m / 2
    length, width = hand.pad_size_m[2], hand.pad_size_m[1]
    grid_u = np.repeat(np.linspace(-length / 2, length / 2, 5), 3)
    grid_v = np.tile([-width / 2, 0.0, width / 2], 5)
    mesh = shape.mesh
    surface = _SurfaceSample.of(mesh)  # once per call: a call holds one object's grasps
    tip = length / 2
    sides, tips = [], []
    for sign in (1.0, -1.0):
        face = p + sign * half * closing  # the open pad's face centre
        origins = (
            face[:, None, :]
            + grid_u[None, :, None] * approach[:, None, :]
            + grid_v[None, :, None] * across[:, None, :]
        ).reshape(-1, 3)
        directions = np.repeat(-sign * closing, len(grid_u), axis=0)
        travel, *features = _pad_contact(mesh, surface, origins, directions, len(grid_u), 2 * half)
        sides.append(features)
        # The pad closed on its contact (open where it met nothing), its tip l/2 ahead.
        moved = np.where(np.isfinite(travel), travel, 0.0)
        tips.append(face - sign * moved[:, None] * closing + tip * approach)
    (dot_a, thick_a, bend_a), (dot_b, thick_b, bend_b) = sides
    palm = p + (tip - hand.finger_length_m) * approach
    if shape.opening is not None:
        palm_mouth = (palm - shape.opening.center_m) @ shape.opening.normal
    else:
        palm_mouth = np.full(n, -1.0)
    dots, thick, bend = (
        np.stack([dot_a, dot_b]),
        np.stack([thick_a, thick_b]),
        np.stack([bend_a, bend_b]),
    )
    return {
        "contact_normal_min": dots.min(axis=0),
        "contact_normal_max": dots.max(axis=0),
        "contact_thickness_min_m": thick.min(axis=0),
        "contact_thickness_max_m": thick.max(axis=0),
        "contact_curvature_min": bend.min(axis=0),
        "contact_curvature_max": bend.max(axis=0),
        "fingertip_height_m": np.minimum(tips[0][:, 2], tips[1][:, 2]),
        "palm_mouth_m": palm_mouth,
    }


def _pad_contact(
    mesh,
    surface: _SurfaceSample,
    origins: np.ndarray,
    directions: np.ndarray,
    per_pad: int,
    reach: float,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """For each pad (``per_pad`` consecutive rays): the distance its face travels to the first
    material (inf: none within ``reach``), ``|n . d|`` there, the material's thickness along
    that ray, and the normal spread about the contact."""
    locations, ray, triangle = mesh.ray.intersects_location(origins, directions, multiple_hits=True)
    count = len(origins)
    locations = np.asarray(locations, dtype=float).reshape(-1, 3)  # (0,) when nothing is met
    ray, triangle = np.asarray(ray, dtype=int), np.asarray(triangle, dtype=int)
    t = np.einsum("kj,kj->k", locations - origins[ray], directions[ray])
    keep = (t >= 0.0) & (t <= reach)
    ray, triangle, t = ray[keep], triangle[keep], t[keep]
    order = np.lexsort((t, ray))
    ray, triangle, t = ray[order], triangle[order], t[order]
    # A ray through an edge meets both faces at one distance: keep one.
    repeat = np.zeros(ray.size, dtype=bool)
    repeat[1:] = (ray[1:] == ray[:-1]) & (np.diff(t) < 1e-7)
    ray, triangle, t = ray[~repeat], triangle[~repeat], t[~repeat]
    first = np.full(count, np.inf)
    first_triangle = np.zeros(count, dtype=int)
    exit_t = np.full(count, np.nan)
    starts = np.flatnonzero(np.r_[True, ray[1:] != ray[:-1]]) if ray.size else np.zeros(0, int)
    first[ray[starts]], first_triangle[ray[starts]] = t[starts], triangle[starts]
    second = np.minimum(starts + 1, max(ray.size - 1, 0))
    leaves = (starts + 1 < ray.size) & (ray[second] == ray[starts])
    exit_t[ray[starts[leaves]]] = t[second[leaves]]
    pads = count // per_pad
    by_pad = first.reshape(pads, per_pad)
    best = by_pad.argmin(axis=1)
    rows = np.arange(pads) * per_pad + best
    travel = by_pad[np.arange(pads), best]
    met = np.isfinite(travel)
    normals = np.asarray(mesh.face_normals, dtype=float)
    faces = normals[first_triangle[rows]]
    dot = np.where(met, np.abs(np.einsum("kj,kj->k", faces, directions[rows])), 0.0)
    thickness = np.where(met & np.isfinite(exit_t[rows]), exit_t[rows] - travel, 0.0)
    contacts = origins[rows] + np.where(met, travel, 0.0)[:, None] * directions[rows]
    bend = np.where(met, surface.normal_spread(contacts, faces), 0.0)
    return travel, dot, thickness, bend


@dataclass(frozen=True)
class _SurfaceSample:
    """Points spread uniformly over the surface (seeded), with their faces' normals."""

    tree: cKDTree
    normals: np.ndarray

    @classmethod
    def of(cls, mesh) -> _SurfaceSample:
        points, faces = trimesh.sample.sample_surface(mesh, SURFACE_SAMPLES, seed=0)
        normals = np.asarray(mesh.face_normals, dtype=float)[faces]
        return cls(cKDTree(points), normals)

    def normal_spread(self, points: np.ndarray, normals: np.ndarray) -> np.ndarray:
        """``1 - |mean n|`` over the samples within the radius of each point whose normals lie
        within 90 degrees of the point's own (the sheet it is on: a thin wall's other face is
        millimetres away, facing the other way); 0 where fewer than 3 lie there."""
        spread = np.zeros(len(points))
        for k, near in enumerate(self.tree.query_ball_point(points, CURVATURE_RADIUS_M)):
            same = self.normals[near]
            same = same[same @ normals[k] > 0.0]
            if len(same) >= 3:
                spread[k] = 1.0 - float(np.linalg.norm(same.mean(axis=0)))
        return spread


__all__ = ["CONTACT_COLUMNS", "CURVATURE_RADIUS_M", "contact_columns"]
