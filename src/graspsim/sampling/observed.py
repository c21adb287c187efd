"""Antipodal candidates on what one view shows: an object known only by its visible points.

The mesh sampler (:mod:`graspsim.sampling.antipodal`) casts rays through a solid; a view has a
surface seen from one side, with normals estimated from the points' neighbours
(:class:`graspsim.views.observation.Observation`). So, for a seed point ``p1`` with outward
normal ``n1``:

1. an opposite contact is a visible point ``p2`` with ``min_width <= |p2 - p1| <= max_width``
   (the hand's opening less ``width_clearance_m``) and both normals in the friction cone about
   the contact axis ``u = (p2 - p1) / |p2 - p1|`` as the mesh sampler asks (``angle(-n1, u)``
   and ``angle(n2, u) <= atan(mu)``); one at random among those that pass of
   ``PARTNER_DRAWS`` points drawn at random. Not the ray along
   ``-n1``: a view shows a can's near half, and the point opposite a visible one is hidden
   unless both lie on the silhouette; a chord between two visible points close to it is a
   grasp the pads take all the same;
2. the closing axis is ``+-u``; approach directions are spread about it and the contacts set
   back from the pad centres towards the tips as the mesh sampler does (``approaches_per_pair``,
   :func:`~graspsim.sampling.antipodal.contact_depth_range`);
3. a candidate is kept when the open hand (:mod:`graspsim.assets.grippers.volume`), at the pose
   and along the last ``approach_distance_m`` of its approach, holds fewer than
   ``MAX_POINTS_IN_HAND`` of the visible points (the object's, and anything else seen above
   the table: one stray noisy point does not veto a grasp), stays above the table plane, and
   its fingers hold fewer than that of points in the space hidden behind the object's visible
   surface (:meth:`~graspsim.views.observation.Observation.occluded`: a convex object is no
   deeper than it is wide), so a front-to-back pinch of a can, whose far finger would start
   inside it, is not offered.

Seeded: ``default_rng([seed, STREAM])``; the same view and seed give the
same candidates.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

from graspsim.assets.grippers import DEFAULT_GRIPPER, GripperSpec
from graspsim.assets.grippers.volume import HandVolume, open_hand_volume
from graspsim.config import DEFAULT, Config
from graspsim.errors import InputError
from graspsim.sampling.antipodal import contact_depth_range, frame_from_axes, spread_approaches
from graspsim.views.observation import Observation

MAX_POINTS_IN_HAND = 2
PARTNER_DRAWS = 256  # random partners tried per seed point
MIN_SEEDS = 32  # seed points per round, however few candidates are asked for
MAX_ROUNDS = 20
STREAM = 0x0B5E  # the observed sampler's stream, apart from the mesh sampler's


@dataclass(frozen=True)
class ObservedGrasps:
    """Candidates on a view: ``T_world_grasp`` (n, 4, 4) and the contact distance ``widths_m``."""

    T_world_grasp: np.ndarray
    widths_m: np.ndarray
    gripper: str

    def __len__(self) -> int:
        return len(self.T_world_grasp)

    @property
    def poses_world(self) -> np.ndarray:
        """The grasps as pose7 (n, 7) in the world (quaternion scalar-last)."""
        if len(self) == 0:
            return np.zeros((0, 7))
        quats = Rotation.from_matrix(self.T_world_grasp[:, :3, :3]).as_quat()
        return np.column_stack([self.T_world_grasp[:, :3, 3], quats])


def contact_pairs(
    points: np.ndarray,
    normals: np.ndarray,
    seeds: np.ndarray,
    min_width_m: float,
    max_width_m: float,
    friction_mu: float,
    rng: np.random.Generator,
) -> list[tuple[np.ndarray, np.ndarray, float]]:
    """``(centre, axis, width)`` of one contact pair per seed point that has any (module
    docstring, 1): of ``PARTNER_DRAWS`` points drawn at random, one of those that pass."""
    cos_limit = np.cos(np.arctan(friction_mu))
    partners = rng.integers(0, len(points), size=(len(seeds), PARTNER_DRAWS))
    offsets = points[partners] - points[seeds][:, None]  # (s, m, 3)
    width = np.linalg.norm(offsets, axis=2)
    axes = offsets / np.maximum(width, 1e-12)[..., None]
    passes = (
        (width >= min_width_m)
        & (width <= max_width_m)
        & (np.einsum("smi,si->sm", axes, -normals[seeds]) >= cos_limit)
        & (np.einsum("smi,smi->sm", axes, normals[partners]) >= cos_limit)
    )
    # One passing partner per seed, chosen at random: the largest of random keys among passes.
    keys = np.where(passes, rng.random(passes.shape), -1.0)
    best = keys.argmax(axis=1)
    pairs = []
    for s in np.flatnonzero(passes.any(axis=1)):
        j = partners[s, best[s]]
        pairs.append(
            ((points[seeds[s]] + points[j]) / 2, axes[s, best[s]], float(width[s, best[s]]))
        )
    return pairs


def hand_clear(
    volume: HandVolume,
    T_world_grasp: np.ndarray,
    observation: Observation,
    sweep_m: float,
) -> bool:
    """The open hand at ``T_world_grasp`` and along its last ``sweep_m`` of approach holds fewer
    than ``MAX_POINTS_IN_HAND`` seen points, no corner of it dips under the table, and its
    fingers do not reach into the space hidden behind the object's visible surface."""
    R, origin = T_world_grasp[:3, :3], T_world_grasp[:3, 3]
    corners = volume.corners @ R.T + origin
    table = observation.table_height_m
    if corners[:, 2].min() < table or (corners[:, 2] - sweep_m * R[2, 2]).min() < table:
        return False
    fingers = volume.finger_points @ R.T + origin  # cheaper than the sweep: first
    if int(observation.occluded(fingers).sum()) >= MAX_POINTS_IN_HAND:
        return False
    local = (observation.obstacle_points_world - origin) @ R
    low, high = volume.swept_bounds(sweep_m)
    local = local[np.all((local >= low) & (local <= high), axis=1)]  # the few worth a slab test
    return int(volume.swept_contains(local, sweep_m).sum()) < MAX_POINTS_IN_HAND


def sample_observed_grasps(
    observation: Observation,
    count: int,
    *,
    seed: int = 0,
    config: Config = DEFAULT,
    gripper: GripperSpec = DEFAULT_GRIPPER,
) -> ObservedGrasps:
    """Up to ``count`` candidates for ``gripper`` on ``observation`` (module docstring)."""
    if count < 1:
        raise InputError(f"-n must be at least 1, got {count}")
    settings = config.sampler
    rng = np.random.default_rng([seed, STREAM])
    points, normals = observation.points_world, observation.normals_world
    volume = open_hand_volume(gripper)
    max_width = gripper.max_opening_m - settings.width_clearance_m
    max_depth = contact_depth_range(settings, gripper)
    pairs_per_round = max(2 * count // settings.approaches_per_pair, MIN_SEEDS)
    found, widths = [], []
    for _ in range(MAX_ROUNDS):
        seeds = rng.choice(len(points), size=min(pairs_per_round, len(points)), replace=False)
        candidates = []
        for centre, axis, width in contact_pairs(
            points, normals, seeds, settings.min_width_m, max_width, settings.friction_mu, rng
        ):
            if rng.random() < 0.5:
                axis = -axis  # the hand is symmetric: both closing signs are the same contacts
            for approach in spread_approaches(axis, settings.approaches_per_pair, rng):
                T = np.eye(4)
                T[:3, :3] = frame_from_axes(axis, approach)
                T[:3, 3] = centre - rng.uniform(0.0, max_depth) * approach
                candidates.append((T, width))
        for k in rng.permutation(len(candidates)):
            T, width = candidates[k]
            if hand_clear(volume, T, observation, settings.approach_distance_m):
                found.append(T)
                widths.append(width)
                if len(found) == count:
                    return ObservedGrasps(np.array(found), np.array(widths), gripper.name)
    return ObservedGrasps(
        np.array(found).reshape(-1, 4, 4), np.array(widths, dtype=float), gripper.name
    )


__all__ = ["ObservedGrasps", "contact_pairs", "hand_clear", "sample_observed_grasps"]
