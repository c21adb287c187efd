"""Candidates on one depth view (graspsim.sampling.observed) and the open hand's boxes they are
checked with (graspsim.assets.grippers.volume): checked against the true object afterwards."""

from __future__ import annotations

import numpy as np
import pytest

from graspsim.assets.grippers import get_gripper
from graspsim.assets.grippers.volume import open_hand_volume
from graspsim.assets.objects import get_object
from graspsim.config import DEFAULT
from graspsim.frames import invert_transform, matrix_to_pose7
from graspsim.sampling import collision_free
from graspsim.sampling.antipodal import contact_depth_range
from graspsim.sampling.observed import MAX_POINTS_IN_HAND, sample_observed_grasps
from graspsim.scene.hand_world import TrialWorld
from graspsim.views.observation import Observation
from graspsim.views.observe import observe


@pytest.fixture(scope="module")
def can_view():
    record = get_object("coke_can")
    arrays = observe(record, camera="head", seed=0, depth_noise="default")
    return record, Observation.from_arrays(arrays, "the can's view")


@pytest.mark.parametrize("hand", ["tiago", "panda", "robotiq_2f85"])
def test_the_swept_boxes_match_the_hand_stepped_along_its_approach(hand):
    volume = open_hand_volume(get_gripper(hand))
    points = np.random.default_rng(0).uniform(-0.2, 0.2, (20000, 3))
    stepped = np.zeros(len(points), dtype=bool)
    for back in np.linspace(0.0, 0.1, 201):
        stepped |= volume.contains(points + [0.0, 0.0, back])
    swept = volume.swept_contains(points, 0.1)
    assert stepped.sum() > 50
    # Steps of 0.5 mm can only miss what the exact sweep finds, never the other way round.
    assert not np.any(stepped & ~swept)
    assert (swept & ~stepped).sum() <= 0.02 * swept.sum()


def test_the_pads_and_the_palm_are_in_the_volume_and_the_closing_region_is_not():
    spec = get_gripper("tiago")
    volume = open_hand_volume(spec)
    half = spec.max_opening_m / 2
    assert not volume.contains(np.array([[0.0, 0.0, 0.0], [half - 0.003, 0.0, 0.0]])).any()
    pad = half + spec.pad_size_m[0] / 2
    assert volume.contains(np.array([[pad, 0.0, 0.0], [-pad, 0.0, 0.0]])).all()
    assert volume.contains(np.array([[0.0, 0.0, -spec.palm_behind_grasp_m]])).all()


def test_candidates_are_clear_of_the_true_object_and_pinch_it(can_view):
    """The view's points stand in for the mesh: MuJoCo's own check of the open hand against the
    can's hulls passes nearly every candidate, and each sits on the can between its pads."""
    record, observation = can_view
    grasps = sample_observed_grasps(observation, 40, seed=0)
    assert len(grasps) == 40
    world = TrialWorld.build(record, DEFAULT, contents=False)
    T_world_object = world.start_object_pose_world()
    T_object_world = invert_transform(T_world_object)
    clear = [
        collision_free(world, matrix_to_pose7(T_object_world @ T), DEFAULT, T_world_object)
        for T in grasps.T_world_grasp
    ]
    assert np.mean(clear) >= 0.9
    # The contacts' midpoint lies up to the contact depth range ahead of the grasp origin.
    reach = contact_depth_range(DEFAULT.sampler, get_gripper("tiago"))
    ahead = np.linspace(0.0, reach, 10)
    mids = (
        grasps.T_world_grasp[:, None, :3, 3]
        + ahead[None, :, None] * grasps.T_world_grasp[:, None, :3, 2]
    )
    off_axis = np.linalg.norm(mids[..., :2] - T_world_object[:2, 3], axis=2).min(axis=1)
    assert np.all(off_axis < record.extents_m[0] / 2 + 0.01)
    height = mids[..., 2] - observation.table_height_m
    assert np.all(((height > 0) & (height < record.extents_m[2] + 0.01)).any(axis=1))
    assert np.all((grasps.widths_m > 0.04) & (grasps.widths_m < 0.085))


def test_no_candidate_holds_visible_points_or_dips_under_the_table(can_view):
    _, observation = can_view
    grasps = sample_observed_grasps(observation, 20, seed=1)
    volume = open_hand_volume(get_gripper("tiago"))
    for T in grasps.T_world_grasp:
        R, origin = T[:3, :3], T[:3, 3]
        local = (observation.obstacle_points_world - origin) @ R
        assert volume.contains(local).sum() < MAX_POINTS_IN_HAND
        assert (volume.corners @ R.T + origin)[:, 2].min() >= observation.table_height_m


def test_candidates_follow_the_seed(can_view):
    _, observation = can_view
    a = sample_observed_grasps(observation, 10, seed=3)
    b = sample_observed_grasps(observation, 10, seed=3)
    c = sample_observed_grasps(observation, 10, seed=4)
    assert np.array_equal(a.T_world_grasp, b.T_world_grasp)
    assert not np.array_equal(a.T_world_grasp, c.T_world_grasp)


def test_each_hand_gets_candidates_within_its_stroke(can_view):
    _, observation = can_view
    for name in ("panda", "robotiq_2f85"):
        spec = get_gripper(name)
        grasps = sample_observed_grasps(observation, 10, seed=0, gripper=spec)
        assert len(grasps) == 10 and grasps.gripper == name
        assert np.all(grasps.widths_m <= spec.max_opening_m - DEFAULT.sampler.width_clearance_m)
