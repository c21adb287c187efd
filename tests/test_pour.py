"""The pour's geometry: what covers the mouth, which way it tips, and what it records."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from graspsim.assets.objects import get_object
from graspsim.config import DEFAULT
from graspsim.sampling.antipodal import frame_from_axes
from graspsim.scene import TABLE_TOP_Z, TARGET_GLASS_CENTER
from graspsim.scene.hand_world import TrialWorld, object_to_world
from graspsim.sim.actions import pour
from graspsim.sim.actions.base import restore_lifted
from graspsim.sim.schedule import target_pose_world
from graspsim.sim.trial import run_lift


def _pose(position, closing, approach) -> np.ndarray:
    rotation = frame_from_axes(np.asarray(closing, float), np.asarray(approach, float))
    return np.concatenate([position, Rotation.from_matrix(rotation).as_quat()])


def _blocked_at_rest(world: TrialWorld, pose: np.ndarray) -> bool:
    """The mouth test with the open gripper placed at the grasp, the object at rest."""
    world.place_gripper(object_to_world(world, pose))
    world.set_state(world.start_state)
    world.data.qpos[world.mount_qpos] = 0.0
    mujoco.mj_kinematics(world.model, world.data)
    settings = world.config.actions
    return pour.blocks_opening(world, settings.mouth_inset_m, settings.clearance_height_m)


@pytest.fixture(scope="module")
def cup():
    return TrialWorld.build(get_object("cup_small"), DEFAULT, contents=False)


@pytest.mark.parametrize("above_rim_m", [0.004, 0.03, 0.08])
def test_pads_beside_the_wall_do_not_block_at_any_height(cup, above_rim_m):
    rim = cup.record.opening.center_m[2]
    # Side grasp: the pads' top edges (25 mm above the grasp) stand this far above the rim.
    pose = _pose([0, 0, rim - 0.025 + above_rim_m], [0, 1, 0], [1, 0, 0])
    assert not _blocked_at_rest(cup, pose)


def test_a_palm_over_the_mouth_blocks(cup):
    rim = cup.record.opening.center_m[2]
    pose = _pose([0, 0, rim + 0.02], [1, 0, 0], [0, 0, -1])  # from above, across the rim
    assert _blocked_at_rest(cup, pose)


def test_a_finger_in_the_mouth_blocks():
    world = TrialWorld.build(get_object("mug_classic"), DEFAULT, contents=False)
    pose = _pose([-0.0168, 0.039, 0.075], [0, 1, 0], [0, 0, -1])  # rim pinch, a finger inside
    assert _blocked_at_rest(world, pose)


@pytest.mark.slow
def test_the_mirrored_pour_tips_the_other_way_and_says_so():
    world = TrialWorld.build(get_object("coke_can"), DEFAULT)
    lift = run_lift(world, _pose([0, 0, 0.06], [0, 1, 0], [-1, 0, 0]))
    tilts = {}
    for variant, mirrored in ((0, False), (1, True)):
        restore_lifted(world, lift)
        plan = pour.plan_pour(world, lift, variant)
        assert plan.info["mirrored"] is mirrored
        assert plan.info["variant"] == pour.VARIANTS[variant]
        tilts[mirrored] = plan.schedule.mount[-1][3]  # the final tilt about world x
    assert tilts[False] == pytest.approx(-tilts[True])
    assert abs(tilts[False]) == pytest.approx(np.radians(DEFAULT.actions.pour_tilt_deg))


def test_the_tilt_profile_starts_and_ends_at_rest_and_pours_at_a_steady_rate():
    tick_s = DEFAULT.trial.control_period_steps * DEFAULT.physics.timestep
    tilts = pour.tilt_profile(DEFAULT.actions, tick_s)
    rates = np.diff(tilts) / tick_s
    assert tilts[0] < 1.0 and tilts[-1] == pytest.approx(180.0)
    assert (rates >= -1e-9).all()
    assert rates[0] < 10 and rates[-1] < 10  # from rest, to rest (deg/s)
    middle = rates[int(1.0 / tick_s) : int(1.8 / tick_s)]  # 40 to 142 deg: the contents leave
    assert middle == pytest.approx(60.0, rel=0.02)


@pytest.mark.slow
@pytest.mark.parametrize("variant", range(len(pour.VARIANTS)))
def test_the_lip_stays_over_the_glass_while_the_object_tips(variant):
    """From the plan's own targets: the lip, carried rigidly by the hand, keeps its place over
    the glass (a few mm: the hand sags under the load) and stays above the rim; the shake at
    full tilt moves it along the stream's direction by ``pour_shake_m`` each way, still over
    the glass."""
    world = TrialWorld.build(get_object("coke_can"), DEFAULT)
    lift = run_lift(world, _pose([0, 0, 0.06], [0, 1, 0], [1, 0, 0]))
    restore_lifted(world, lift)
    opening, normal = pour.opening_world(world)
    plan = pour.plan_pour(world, lift, variant)
    axis = pour.tilt_axis(world, opening)
    if pour.VARIANTS[variant].startswith("turned"):
        axis = np.cross([0.0, 0.0, 1.0], axis)
    yaw = -float(np.arctan2(axis[1], axis[0]))
    sense = np.sign(plan.schedule.mount[-1][3])
    lip = pour.lip_point(world, opening, normal, pour._turn(yaw, sense * np.pi / 2))
    held = target_pose_world(lift.grasp_world, lift.lifted_mount_target)
    lip_in_hand = np.linalg.solve(held, np.append(lip, 1.0))
    inner_radius, rim_height = pour.target_glass()
    start, shake, end = plan.marks["tilt"], plan.marks["shake"], plan.marks["pause"]
    assert shake - start > 100  # the tipping takes seconds, not a jump
    reach = DEFAULT.actions.pour_shake_m
    shaken = []
    for tick, row in enumerate(plan.schedule.mount[start:end], start):
        lip_now = (target_pose_world(lift.grasp_world, row) @ lip_in_hand)[:3]
        offset = np.linalg.norm(lip_now[:2] - plan.info["lip_xy"])
        if tick < shake:
            assert offset < 0.005
            assert np.linalg.norm(lip_now[:2] - TARGET_GLASS_CENTER[:2]) < inner_radius - 0.01
        else:
            shaken.append(offset)
            assert np.linalg.norm(lip_now[:2] - TARGET_GLASS_CENTER[:2]) < inner_radius
        assert (
            lip_now[2] - TABLE_TOP_Z > rim_height + DEFAULT.actions.pour_height_above_rim_m - 0.005
        )
    assert reach - 0.005 < max(shaken) < reach + 0.005  # it does shake, as far as configured


@pytest.mark.slow
def test_the_planned_sense_keeps_the_palm_above_the_mouth():
    """Mouth towards the wrist or away from it, the planned tilt leaves the palm above."""
    world = TrialWorld.build(get_object("coke_can"), DEFAULT)
    for approach in ([1, 0, 0], [-1, 0, 0]):
        lift = run_lift(world, _pose([0, 0, 0.06], [0, 1, 0], approach))
        restore_lifted(world, lift)
        opening, _ = pour.opening_world(world)
        axis = pour.tilt_axis(world, opening)
        yaw = -float(np.arctan2(axis[1], axis[0]))
        sense = pour.tilt_sense(world, yaw, opening, DEFAULT.actions.aim_check_deg)
        turn = pour._turn(yaw, sense * np.radians(DEFAULT.actions.aim_check_deg))
        grasp = world.data.site_xpos[world.grasp_site]
        approach_world = world.data.site_xmat[world.grasp_site].reshape(3, 3)[:, 2]
        palm = turn.apply(-world.gripper.palm_behind_grasp_m * approach_world)
        mouth = turn.apply(opening - grasp)
        assert palm[2] > mouth[2]


@pytest.mark.slow
def test_a_dropped_pour_records_the_tilt_it_left_the_hand_at():
    rise = np.radians(25)
    along, across_up = (np.array([np.cos(rise), 0, np.sin(rise)]),
                        np.array([-np.sin(rise), 0, np.cos(rise)]))  # fmt: skip
    # pan_small (340 g) clamped 0.19 m out along its handle: TIAGo's 16 N lets it turn in the
    # lift and lose it as it tips (6 of 6 perturbed clamps drop it, at 38 to 56 degrees).
    world = TrialWorld.build(get_object("pan_small"), DEFAULT)
    lift = run_lift(world, _pose([0.19, 0, 0.10], across_up, -along))
    result = pour.run_pour(world, lift)
    assert result.verdict.reason == "dropped"
    assert 0 < result.metrics.drop_tilt_deg < result.metrics.tilt_deg + 1e-6
