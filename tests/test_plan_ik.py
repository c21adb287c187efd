"""The arm world, its collision check and mink IK: reachable goals converge, others are refused."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from graspsim.assets.objects import get_object
from graspsim.plan.arm import READY, ArmGroup
from graspsim.plan.collision import CollisionChecker
from graspsim.plan.errors import ArmCollision, Unreachable
from graspsim.plan.goals import grasp_world
from graspsim.plan.ik import ArmIK, pose_error
from graspsim.sampling.antipodal import frame_from_axes
from graspsim.scene.arm_world import BASE_POSITION, ArmWorld


def _pose7(position, closing, approach) -> np.ndarray:
    from scipy.spatial.transform import Rotation

    rotation = frame_from_axes(np.asarray(closing, float), np.asarray(approach, float))
    return np.concatenate([position, Rotation.from_matrix(rotation).as_quat()])


@pytest.fixture(scope="module")
def world() -> ArmWorld:
    return ArmWorld.build(get_object("coke_can"))


@pytest.fixture(scope="module")
def checker(world) -> CollisionChecker:
    return CollisionChecker(world)


@pytest.fixture(scope="module")
def ik(world) -> ArmIK:
    return ArmIK(world.kinematic_model)


def test_world_starts_ready_with_the_object_at_rest(world):
    data = mujoco.MjData(world.model)
    mujoco.mj_setState(world.model, data, world.start_state, mujoco.mjtState.mjSTATE_INTEGRATION)
    group = ArmGroup.of(world.model)
    np.testing.assert_allclose(group.get(data), READY, atol=1e-3)
    np.testing.assert_allclose(world.start_object_pose_world()[:3, 3], [0, 0, 0.75], atol=2e-3)
    assert not np.any(world.is_gripper_geom & world.is_arm_geom)
    assert world.is_gripper_geom[world.left_pad] and world.is_arm_geom.sum() >= 8
    mujoco.mj_forward(world.model, data)
    torso = world.model.body("tiago/torso_lift_link").id
    assert data.xpos[torso][0] == pytest.approx(BASE_POSITION[0] - 0.062)


def test_a_turned_object_keeps_grasps_in_its_frame():
    turned = ArmWorld.build(get_object("coke_can"), object_yaw_rad=np.pi / 2, contents=False)
    pose = turned.start_object_pose_world()
    np.testing.assert_allclose(pose[:3, 0], [0, 1, 0], atol=1e-3)  # object +x is world +y
    grasp = grasp_world(pose, _pose7([0.02, 0, 0.06], [0, 1, 0], [-1, 0, 0]))
    np.testing.assert_allclose(grasp[:3, 3], [0, 0.02, 0.81], atol=3e-3)
    np.testing.assert_allclose(grasp[:3, 2], [0, -1, 0], atol=1e-3)


def test_collision_check_sees_the_table_and_lets_the_pads_touch_the_object(world, checker, ik):
    assert checker.is_free(READY)
    rng = np.random.default_rng(0)
    into_table = next(
        q for q in (checker.group.sample(rng) for _ in range(500))
        if any("table" in (c.geom1, c.geom2) for c in checker.contacts(q))
    )  # fmt: skip
    assert not checker.is_free(into_table)
    # A side grasp of the can shifted 15 mm along the closing axis: one pad 3 mm into it.
    pose = _pose7([0, 0.015, 0.06], [0, 1, 0], [1, 0, 0])
    solution = ik.solve(
        grasp_world(world.start_object_pose_world(), pose),
        READY,
        rng,
        accept=lambda q: checker.is_free(q, allow_pads=True),
    )
    touching = checker.contacts(solution.q)
    assert touching and all("pad" in c.geom1 + c.geom2 for c in touching)
    assert all("coke_can" in c.geom1 + c.geom2 for c in touching)
    assert checker.is_free(solution.q, allow_pads=True)


def test_ik_converges_on_reachable_goals(checker, ik):
    """Goals made by forward kinematics of free configurations over the table: all reached."""
    rng = np.random.default_rng(1)
    goals = []
    while len(goals) < 8:
        q = ik.group.sample(rng)
        pose = ik.pose(q)
        over_table = -0.45 < pose[0, 3] < 0.3 and abs(pose[1, 3]) < 0.4 and pose[2, 3] > 0.85
        if over_table and checker.is_free(q):
            goals.append(pose)
    for goal in goals:
        solution = ik.solve(goal, READY, rng, accept=checker.is_free)
        position, angle = pose_error(ik.pose(solution.q), goal)
        assert position <= 1e-3 and angle <= 1.0
        assert np.all(solution.q >= ik.group.lower - 1e-9)
        assert np.all(solution.q <= ik.group.upper + 1e-9)
        assert checker.is_free(solution.q)


def test_ik_reports_unreachable_goals_and_collisions(ik):
    rng = np.random.default_rng(2)
    far = np.eye(4)
    far[:3, 3] = [0.6, 0.0, 0.9]  # the table's far edge: 1.3 m from the shoulder
    assert not ik.within_reach(far)
    with pytest.raises(Unreachable):
        ik.solve(far, READY, rng)
    reachable = ik.pose(READY)
    assert ik.solve(reachable, READY, rng).starts == 1
    with pytest.raises(ArmCollision):
        ik.solve(reachable, READY, rng, accept=lambda q: False)


def test_a_start_the_qp_cannot_step_from_is_a_failed_start(ik, monkeypatch):
    """daqp finding the limits infeasible ends that start, not the search (issue 9)."""
    import mink

    goal = ik.pose(READY)
    goal[:3, 3] += [0.05, 0.0, -0.05]

    def infeasible(dt):
        raise mink.NoSolutionFound("daqp")

    monkeypatch.setattr(ik, "_step", infeasible)
    q, position, _, iterations = ik.converge(goal, READY)
    assert iterations == 0 and position > 0.05 and np.allclose(q, READY)
    with pytest.raises(Unreachable):
        ik.solve(goal, READY, np.random.default_rng(0))
