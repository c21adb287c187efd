"""Grasp candidates for the parallel gripper, filtered by a collision check of the open gripper.

A grasp is ``g = (x, y, z, qx, qy, qz, qw)``: the grasp frame in the object frame (origin
midway between the pads, +z approach, +x closing). Both samplers reject a candidate whose open
gripper collides with the object, the table or a prop at the grasp pose or anywhere along the
last ``approach_distance_m`` of its approach (checked by MuJoCo on the colliders the trial
uses; always the object's full hulls, whatever the fidelity: see
``TrialWorld.collision_world``), so grasps from below the table never appear.

Seeded: the random stream of a call is ``default_rng([seed, crc32(object name)])``, so the same
seed and object give the same grasps.
"""

from __future__ import annotations

import zlib
from dataclasses import dataclass, replace

import numpy as np

from graspsim.assets.grippers import DEFAULT_GRIPPER, GripperSpec
from graspsim.assets.objects import ObjectRecord
from graspsim.config import DEFAULT, Config
from graspsim.errors import InputError
from graspsim.frames import pose7_to_matrix
from graspsim.sampling.antipodal import antipodal_candidates
from graspsim.sampling.uniform import uniform_candidates
from graspsim.scene.hand_world import TrialWorld
from graspsim.scene.kitchen import TABLE_HALF_SIZE, TABLE_TOP_Z

SAMPLERS = {"antipodal": antipodal_candidates, "uniform": uniform_candidates}
MAX_ROUNDS = 30


@dataclass(frozen=True)
class GraspSet:
    """Sampled grasps: ``poses`` (n, 7) in the object frame, ``widths_m`` (n,) (uniform: NaN),
    for the hand ``gripper`` (its name)."""

    object_name: str
    sampler: str
    poses: np.ndarray
    widths_m: np.ndarray
    gripper: str = DEFAULT_GRIPPER.name

    def __len__(self) -> int:
        return len(self.poses)

    def transforms(self) -> np.ndarray:
        """The grasps as (n, 4, 4) transforms ``T_object_grasp``."""
        return np.array([pose7_to_matrix(pose) for pose in self.poses]).reshape(-1, 4, 4)

    def to_json(self) -> dict:
        return {
            "object": self.object_name,
            "sampler": self.sampler,
            "gripper": self.gripper,
            "grasps": np.round(self.poses, 6).tolist(),
            "width_m": [None if np.isnan(w) else round(float(w), 6) for w in self.widths_m],
        }

    def save_npz(self, path) -> None:
        np.savez(path, object=self.object_name, sampler=self.sampler, grasps=self.poses,
                 width_m=self.widths_m, gripper=self.gripper)  # fmt: skip


def rng_for(seed: int, object_name: str, *stream: int) -> np.random.Generator:
    """The random stream of (seed, object, *stream): independent of worker or call order."""
    return np.random.default_rng([seed, zlib.crc32(object_name.encode()), *stream])


def collision_free(
    world: TrialWorld,
    grasp_object: np.ndarray,
    config: Config,
    object_world: np.ndarray | None = None,
) -> bool:
    """True if the open gripper clears everything at the pose and along its last approach.

    ``object_world`` is ``T_world_object`` of the settled start state (computed if omitted).
    """
    settings = config.sampler
    world = world.collision_world()
    if object_world is None:
        object_world = world.start_object_pose_world()
    grasp_world = object_world @ pose7_to_matrix(grasp_object)
    if closes_on_table(grasp_world, world.gripper):
        return False
    approach = grasp_world[:3, 2]
    for back in np.linspace(0.0, settings.approach_distance_m, settings.approach_checks):
        pose = grasp_world.copy()
        pose[:3, 3] -= back * approach
        if world.open_gripper_collides(pose, settings.collision_depth_m):
            return False
    return True


def closes_on_table(grasp_world: np.ndarray, hand: GripperSpec) -> bool:
    """Does the space the pads close through overlap the table top? That space is the box
    ``|x| <= w/2, |y| <= p_w/2, |z| <= p_l/2`` of the grasp frame (``w`` the open gap, ``p_w``
    and ``p_l`` the pads' width and length), shrunk by 1 mm; it meets the top's box where a
    separating-axis test finds no axis apart. At the table's edge an open hand can straddle the
    40 mm top, a finger under it and clear of everything: it would pinch the table, not the
    object. (At the centre the pads would be inside the table first: no grasp there changes.)"""
    inset = 0.001
    half_grasp = (
        np.array([hand.max_opening_m / 2, hand.pad_size_m[1] / 2, hand.pad_size_m[2] / 2]) - inset
    )
    half_table = np.asarray(TABLE_HALF_SIZE, dtype=float)
    offset = np.array([0.0, 0.0, TABLE_TOP_Z - TABLE_HALF_SIZE[2]]) - grasp_world[:3, 3]
    turn = grasp_world[:3, :3]  # the grasp box's axes as columns; the table's are the world's
    axes = [*turn.T, *np.eye(3)]
    axes += [np.cross(a, b) for a in turn.T for b in np.eye(3)]
    for axis in axes:
        norm = float(np.linalg.norm(axis))
        if norm < 1e-9:
            continue  # parallel edges: covered by the face axes
        axis = axis / norm
        reach = half_grasp @ np.abs(turn.T @ axis) + half_table @ np.abs(axis)
        if abs(offset @ axis) > reach:
            return False
    return True


def sample_grasps(
    record: ObjectRecord,
    count: int,
    *,
    seed: int = 0,
    sampler: str = "antipodal",
    config: Config = DEFAULT,
    gripper: GripperSpec = DEFAULT_GRIPPER,
    world: TrialWorld | None = None,
) -> GraspSet:
    """``count`` collision-free grasps of ``record`` by ``gripper`` (fewer only if the object
    allows no more). A ``world`` given is used for the collision checks, and its hand is the
    one the grasps are for."""
    if sampler not in SAMPLERS:
        raise InputError(f"unknown sampler {sampler!r} (choose from {', '.join(SAMPLERS)})")
    if count < 1:
        raise InputError(f"-n must be at least 1, got {count}")
    if world is None:  # collisions only: the full hulls, no contents
        reference = replace(config, fidelity="reference")
        world = TrialWorld.build(record, reference, gripper=gripper, contents=False)
    world = world.collision_world()
    hand = world.gripper
    generate = SAMPLERS[sampler]
    rng = rng_for(seed, record.name)
    mesh = record.mesh
    object_world = world.start_object_pose_world()
    poses, widths = [], []
    for _ in range(MAX_ROUNDS):
        candidates, candidate_widths = generate(mesh, 2 * count, rng, config.sampler, hand)
        for pose, width in zip(candidates, candidate_widths, strict=True):
            if collision_free(world, pose, config, object_world):
                poses.append(pose)
                widths.append(width)
                if len(poses) == count:
                    return GraspSet(
                        record.name, sampler, np.asarray(poses), np.asarray(widths), hand.name
                    )
    return GraspSet(
        record.name, sampler, np.asarray(poses).reshape(-1, 7), np.asarray(widths), hand.name
    )
