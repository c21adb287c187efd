"""RRTConnect paths are collision-free when re-checked densely; timing keeps the velocity limits."""

from __future__ import annotations

import numpy as np
import pytest

from graspsim.assets.objects import get_object
from graspsim.plan.arm import READY, VELOCITY_LIMITS, ArmGroup
from graspsim.plan.collision import CollisionChecker
from graspsim.plan.errors import NoPath
from graspsim.plan.retime import stretch
from graspsim.plan.rrt import RRTSettings, densely_free, plan_path
from graspsim.plan.trajectory import PEAK_OVER_MEAN, time_parameterize
from graspsim.scene.arm_world import ArmWorld
from graspsim.sim.actions.base import ActionPlan
from graspsim.sim.schedule import Schedule


@pytest.fixture(scope="module")
def checker() -> CollisionChecker:
    return CollisionChecker(ArmWorld.build(get_object("coke_can"), contents=False))


@pytest.fixture(scope="module")
def touching(checker) -> CollisionChecker:
    """The same scene, counting penetration deeper than 1 mm only (no clearance for the arm)."""
    return CollisionChecker(
        checker.world, tolerance_m=0.001, arm_clearance_m=0.0, object_clearance_m=0.0
    )


def _free_goals(checker: CollisionChecker, count: int, seed: int) -> list[np.ndarray]:
    """Free configurations with the hand low over the table, behind obstacles from READY."""
    rng = np.random.default_rng(seed)
    goals = []
    while len(goals) < count:
        q = checker.group.sample(rng)
        if checker.is_free(q) and not checker.segment_is_free(READY, q, 0.02):
            goals.append(q)  # the straight line collides: RRTConnect has work to do
    return goals


def test_paths_are_free_when_rechecked_densely(checker, touching):
    for goal in _free_goals(checker, 3, seed=0):
        path = plan_path(checker, READY, goal, seed=1)
        np.testing.assert_allclose(path.waypoints[0], READY)
        np.testing.assert_allclose(path.waypoints[-1], goal)
        # Five times finer than the planner's dense check: nothing sinks in by over 1 mm.
        assert densely_free(touching, path.waypoints, step_rad=0.001)
        assert path.length_rad > 0 and path.planning_time_s > 0
        again = plan_path(checker, READY, goal, seed=1)  # a plan depends on its seed alone
        np.testing.assert_allclose(again.waypoints, path.waypoints)


def test_no_path_to_a_goal_in_collision(checker):
    rng = np.random.default_rng(3)
    blocked = next(q for q in (checker.group.sample(rng) for _ in range(500))
                   if not checker.is_free(q))  # fmt: skip
    with pytest.raises(NoPath):
        plan_path(checker, READY, blocked, RRTSettings(max_checks=200, attempts=1))


def test_time_parameterisation_keeps_every_joint_within_its_limit():
    group_limits = np.array(list(VELOCITY_LIMITS.values()))
    rng = np.random.default_rng(4)
    waypoints = np.cumsum(rng.uniform(-0.8, 0.8, (5, 8)), axis=0)
    trajectory = time_parameterize(waypoints, group_limits, tick_s=0.01)
    speeds = np.abs(trajectory.velocities())
    assert np.all(speeds <= group_limits * (1 + 1e-9))
    # Each segment is as short as the limits allow: its slowest joint peaks near its limit.
    assert speeds.max(axis=0).max() / group_limits[speeds.max(axis=0).argmax()] > 0.95
    np.testing.assert_allclose(trajectory.positions[0], waypoints[0])
    np.testing.assert_allclose(trajectory.positions[-1], waypoints[-1])
    durations = [
        PEAK_OVER_MEAN * np.max(np.abs(b - a) / group_limits)
        for a, b in zip(waypoints[:-1], waypoints[1:], strict=True)
    ]
    np.testing.assert_allclose(trajectory.durations_s, durations, atol=0.01 + 1e-9)


def test_the_group_is_the_torso_and_the_seven_arm_joints(checker):
    from graspsim.assets.robot import ARM_JOINTS, TORSO_JOINT

    assert list(VELOCITY_LIMITS) == [TORSO_JOINT, *ARM_JOINTS]
    group = ArmGroup.of(checker.model)
    assert group.names == tuple("tiago/" + n for n in VELOCITY_LIMITS)
    assert np.all(group.lower <= READY) and np.all(group.upper >= READY)


def test_stretching_keeps_the_path_and_the_judges_ticks():
    schedule = Schedule(tick_s=0.01)
    schedule.mount.append(np.zeros(6))
    schedule.fingers.append(0.0)
    plan = ActionPlan(schedule)
    schedule.move(np.array([0.1, 0, 0, 0, 0, 0]), 0.05)
    plan.mark("release")
    schedule.hold(0.03, fingers=0.045)
    slow = stretch(plan, 3)
    assert len(slow.schedule) == 3 * (len(schedule) - 1) + 1
    for i in range(len(schedule)):  # every original row is kept, at 3 i
        np.testing.assert_allclose(slow.schedule.mount[3 * i], schedule.mount[i])
    release = plan.marks["release"]
    np.testing.assert_allclose(
        slow.schedule.mount[slow.marks["release"] - 1], schedule.mount[release - 1]
    )
    assert slow.schedule.fingers[slow.marks["release"] - 1] == 0.0
    assert slow.schedule.fingers[slow.marks["release"]] == 0.045
    steps = np.diff(np.asarray(slow.schedule.mount)[:, 0])
    assert steps.max() <= np.diff(np.asarray(schedule.mount)[:, 0]).max() / 3 + 1e-12
    assert stretch(plan, 1) is plan and slow.info["slowed"] == 3
