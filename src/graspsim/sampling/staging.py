"""The ``auto`` staging resolved: the table's edge for an object its centre gives no grasp.

An object the sampler can take at the centre stays there (every label of the built-ins but the
plates' is made so). One it cannot (a plate: its 12 mm leave no open gripper room above the
table) is staged at the edge (:mod:`graspsim.scene.staging`). The test: ``probe_candidates``
antipodal candidates of the object, drawn from a fixed stream of its name, each checked for the
open hand and its approach at the centre as the sampler checks it, for every hand given; the
centre when one is clear for any hand. The answer depends on the object, the config and the
hands alone, so every process and every retry of a job resolves an object alike.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace

from graspsim.assets.grippers import DEFAULT_GRIPPER, GripperSpec
from graspsim.assets.objects import ObjectRecord
from graspsim.config import DEFAULT, Config
from graspsim.sampling import collision_free, rng_for
from graspsim.sampling.antipodal import antipodal_candidates
from graspsim.scene.hand_world import TrialWorld
from graspsim.scene.staging import spawn_position_world

PROBE_SEED = 0x57A6E  # the probe's own stream, apart from any job's seeds
PROBE_BATCH = 64


def centre_allows_grasps(record: ObjectRecord, config: Config, gripper: GripperSpec) -> bool:
    """Is any of ``config.staging.probe_candidates`` antipodal candidates of ``record``
    collision-free for ``gripper`` at the table's centre?"""
    centre = replace(config, fidelity="reference", staging=replace(config.staging, spot="centre"))
    world = TrialWorld.build(record, centre, gripper=gripper, contents=False)
    object_world = world.start_object_pose_world()
    rng = rng_for(PROBE_SEED, record.name)
    left = config.staging.probe_candidates
    while left > 0:
        candidates, _ = antipodal_candidates(
            record.mesh, min(PROBE_BATCH, left), rng, config.sampler, gripper
        )
        if len(candidates) == 0:
            return False  # the mesh offers no antipodal pair for this hand at all
        if any(collision_free(world, pose, centre, object_world) for pose in candidates):
            return True
        left -= len(candidates)
    return False


def resolve_staging(
    record: ObjectRecord, config: Config, grippers: Sequence[GripperSpec] = (DEFAULT_GRIPPER,)
) -> Config:
    """``config`` with its staging resolved for ``record``: as it is unless ``auto``; then the
    centre if it allows a grasp for any of ``grippers``, else the edge (its overhang checked:
    :class:`~graspsim.errors.InputError` if the object would not stand)."""
    staging = config.staging
    if staging.spot != "auto":
        return config
    if any(centre_allows_grasps(record, config, hand) for hand in grippers):
        return replace(config, staging=replace(staging, spot="centre"))
    edge = replace(config, staging=replace(staging, spot="edge"))
    spawn_position_world(record, edge.staging)
    return edge


def auto_staged(record: ObjectRecord, gripper: GripperSpec, config: Config = DEFAULT) -> Config:
    """``config`` with an ``auto`` staging resolved for ``record`` and ``gripper``: where
    ``graspsim generate``, ``trial`` and ``observe`` stand it by default."""
    automatic = replace(config, staging=replace(config.staging, spot="auto"))
    return resolve_staging(record, automatic, (gripper,))


__all__ = ["PROBE_SEED", "auto_staged", "centre_allows_grasps", "resolve_staging"]
