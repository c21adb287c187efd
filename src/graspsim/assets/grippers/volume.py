"""The space an open hand fills, as boxes in its grasp frame: what a point cloud is checked against.

Sampling on a mesh asks MuJoCo whether the open hand overlaps the object
(:func:`graspsim.sampling.collision_free`); a view has no mesh, only points. So the open hand's
colliders are bounded once per hand by oriented boxes: each collider's bounding box (MuJoCo's
``geom_aabb``, in the geom's frame) posed by the hand's kinematics with the finger joints at
``open_ctrl`` (as the trial's collision check poses them), expressed in the grasp frame. A point
``q`` (grasp frame) lies in box ``b`` (centre ``c_b``, axes ``R_b``, half sizes ``h_b``) when
``|R_b^T (q - c_b)| <= h_b + margin`` in every axis. A box bounds its collider, so a point clear
of every box is clear of the hand; the pads are boxes already.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property, lru_cache

import mujoco
import numpy as np

from graspsim.assets.grippers.spec import GripperSpec
from graspsim.assets.mjcf_compile import compile_mjcf, element_id

FINGER_GRID = 4  # points per axis in each finger box


@dataclass(frozen=True, eq=False)  # hashed by identity: one per hand (open_hand_volume's cache)
class HandVolume:
    """Oriented boxes bounding the open hand's colliders, in its grasp frame: ``centres`` (k, 3),
    ``rotations`` (k, 3, 3) (columns: the box axes), ``half_sizes`` (k, 3)."""

    name: str
    centres: np.ndarray
    rotations: np.ndarray
    half_sizes: np.ndarray

    def contains(self, points_grasp: np.ndarray, margin_m: float = 0.0) -> np.ndarray:
        """(n,) True where a point (grasp frame, (n, 3)) lies in a box grown by ``margin_m``."""
        points = np.asarray(points_grasp, dtype=float).reshape(-1, 3)
        local = (points[None] - self.centres[:, None]) @ self.rotations  # R^T q per box
        inside = np.all(np.abs(local) <= self.half_sizes[:, None] + margin_m, axis=2)
        return inside.any(axis=0)

    def swept_contains(
        self, points_grasp: np.ndarray, sweep_m: float, margin_m: float = 0.0
    ) -> np.ndarray:
        """(n,) True where a point (grasp frame) lies in a box anywhere along the approach: the
        hand at ``-b`` along its +z for some ``b`` in ``[0, sweep_m]``.

        Seen from the hand backed off by ``b``, a point ``q`` is at ``q + b e_z``; in box
        ``k``'s axes that is ``l0 + b r`` (``l0 = R_k^T (q - c_k)``, ``r = R_k^T e_z``), inside
        while ``|l0_i + b r_i| <= h_i`` on every axis ``i``: an interval of ``b`` per axis (the
        slab test), and a hit when their intersection meets ``[0, sweep_m]``. Exact for the
        boxes, with no steps along the approach to miss a thin wall between.
        """
        points = np.asarray(points_grasp, dtype=float).reshape(-1, 3)
        half = self.half_sizes[:, None] + margin_m  # (k, 1, 3)
        local = (points[None] - self.centres[:, None]) @ self.rotations  # R^T q per box
        rate = self.rotations[:, 2, :][:, None, :]  # R^T e_z: the third row of R, (k, 1, 3)
        moving = np.abs(rate) > 1e-12
        with np.errstate(divide="ignore", invalid="ignore"):
            a, b = (-half - local) / rate, (half - local) / rate
        still = np.where(np.abs(local) <= half, -np.inf, np.inf)  # an axis the sweep keeps
        low = np.where(moving, np.minimum(a, b), still)
        high = np.where(moving, np.maximum(a, b), -still)
        enter = np.maximum(low.max(axis=2), 0.0)
        leave = np.minimum(high.min(axis=2), sweep_m)
        return (enter <= leave).any(axis=0)

    def swept_bounds(self, sweep_m: float) -> tuple[np.ndarray, np.ndarray]:
        """The grasp-frame axis-aligned box around the boxes swept back ``sweep_m`` along -z."""
        corners = self.corners
        low, high = corners.min(axis=0), corners.max(axis=0)
        return low - np.array([0.0, 0.0, sweep_m]), high

    @cached_property
    def finger_points(self) -> np.ndarray:
        """Points on a ``FINGER_GRID``-cubed grid in each box beside the closing region (a finger's:
        its centre further out along x than a quarter of the hand's span), grasp frame (m, 3).
        These are what pass beside an object, into space a view may not show."""
        span = np.abs(self.corners[:, 0]).max()
        fingers = np.abs(self.centres[:, 0]) > span / 4
        grid = np.linspace(-1.0, 1.0, FINGER_GRID)
        unit = np.stack(np.meshgrid(grid, grid, grid, indexing="ij"), axis=-1).reshape(-1, 3)
        samples = np.einsum(
            "kij,kmj->kmi", self.rotations[fingers], unit[None] * self.half_sizes[fingers][:, None]
        )
        return (self.centres[fingers][:, None] + samples).reshape(-1, 3)

    @cached_property
    def corners(self) -> np.ndarray:
        """The boxes' corners in the grasp frame (8 k, 3): the hand's lowest point at a pose is
        the lowest of these."""
        signs = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
        offsets = np.einsum("kij,kmj->kmi", self.rotations, signs[None] * self.half_sizes[:, None])
        return (self.centres[:, None] + offsets).reshape(-1, 3)


@lru_cache(maxsize=16)
def open_hand_volume(spec: GripperSpec) -> HandVolume:
    """The :class:`HandVolume` of ``spec`` open (module docstring); compiled once per hand."""
    model = compile_mjcf(spec.mjcf())
    data = mujoco.MjData(model)
    for name in spec.finger_joints:
        joint = element_id(model, mujoco.mjtObj.mjOBJ_JOINT, name)
        data.qpos[model.jnt_qposadr[joint]] = spec.open_ctrl
    mujoco.mj_kinematics(model, data)
    site = element_id(model, mujoco.mjtObj.mjOBJ_SITE, spec.grasp_site)
    R_site, p_site = data.site_xmat[site].reshape(3, 3), data.site_xpos[site]
    colliders = [
        g for g in range(model.ngeom) if model.geom_contype[g] or model.geom_conaffinity[g]
    ]
    centres, rotations, halves = [], [], []
    for g in colliders:
        R_geom = data.geom_xmat[g].reshape(3, 3)
        centre_world = data.geom_xpos[g] + R_geom @ model.geom_aabb[g][:3]
        centres.append(R_site.T @ (centre_world - p_site))
        rotations.append(R_site.T @ R_geom)
        halves.append(model.geom_aabb[g][3:].copy())
    return HandVolume(spec.name, np.array(centres), np.array(rotations), np.array(halves))


__all__ = ["HandVolume", "open_hand_volume"]
