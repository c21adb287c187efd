"""The arm's pour: its variants from each side of the glass, and the one it carried out."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from graspsim.assets.objects import get_object
from graspsim.plan.arm import READY
from graspsim.plan.execute import execute
from graspsim.plan.glass_side import QUARTERS, turn_name, turned_about_glass
from graspsim.plan.goals import grasp_world
from graspsim.plan.planner import ArmPlanner, action_planners, arm_lift_schedule
from graspsim.sampling.antipodal import frame_from_axes
from graspsim.scene import TARGET_GLASS_CENTER
from graspsim.scene.arm_world import ArmWorld
from graspsim.sim.actions.pour import VARIANTS, plan_pour
from graspsim.sim.schedule import target_pose_world


def _side_grasp() -> np.ndarray:
    """The can held from the robot's side, halfway up, fingers across it (pose7)."""
    rotation = frame_from_axes(np.array([0.0, 1.0, 0.0]), np.array([1.0, 0.0, 0.0]))
    return np.concatenate([[0.0, 0.0, 0.06], Rotation.from_matrix(rotation).as_quat()])


@pytest.fixture(scope="module")
def lifted():
    """The arm world with the can as the lift should leave it (kinematics only)."""
    world = ArmWorld.build(get_object("coke_can"), contents=False)
    planner = ArmPlanner(world, np.random.default_rng(0))
    pose = _side_grasp()
    grasp = grasp_world(world.start_object_pose_world(), pose)
    schedule = arm_lift_schedule(grasp, world)
    lifted = grasp.copy()
    lifted[:3, 3] += schedule.mount[-1][:3]
    q = planner.ik.solve(lifted, READY, np.random.default_rng(0)).q
    lift = planner._predicted_lift(grasp, pose, schedule, q)
    return world, lift


def test_the_arm_tries_every_variant_from_every_side():
    named = action_planners("pour")
    names = [name for name, _ in named]
    assert len(set(names)) == len(VARIANTS) * len(QUARTERS) == 16
    assert names[: len(VARIANTS)] == list(VARIANTS)  # as the floating gripper plans them first
    assert "turned_mirrored@-90" in names and "planned@180" in names
    assert [name for name, _ in action_planners("clean")] == [None]
    assert action_planners("lift") == []


@pytest.mark.parametrize("quarter", [1, 2, 3])
def test_a_pour_turned_about_the_glass_is_the_same_pour_there(lifted, quarter):
    """Every row of the tilt and the pause, turned: the hand's pose turned about the glass's
    axis, exactly; the lip's spot turned with it; the way there continuous."""
    world, lift = lifted
    settings = world.config.actions
    turn = Rotation.from_euler("z", quarter * np.pi / 2).as_matrix()
    centre = TARGET_GLASS_CENTER
    for variant in range(len(VARIANTS)):
        plan = plan_pour(world, lift, variant)
        turned = turned_about_glass(
            plan, lift, quarter, settings.move_speed_m_s, settings.min_move_s
        )
        assert turned.info["turn_deg"] == {1: 90, 2: 180, 3: -90}[quarter]
        np.testing.assert_allclose(
            turned.info["lip_xy"], (centre + turn @ np.r_[plan.info["lip_xy"] - centre[:2], 0])[:2]
        )
        tilt, rows = plan.marks["tilt"], len(plan.schedule) - plan.marks["tilt"]
        assert len(turned.schedule) - turned.marks["tilt"] == rows
        assert turned.marks["pause"] - turned.marks["tilt"] == plan.marks["pause"] - tilt
        for offset in range(-1, rows):  # from the tilt's start (upright) to the pause's end
            before = target_pose_world(lift.grasp_world, plan.schedule.mount[tilt + offset])
            after = target_pose_world(
                lift.grasp_world, turned.schedule.mount[turned.marks["tilt"] + offset]
            )
            np.testing.assert_allclose(after[:3, 3], centre + turn @ (before[:3, 3] - centre),
                                       atol=1e-9)  # fmt: skip
            np.testing.assert_allclose(after[:3, :3], turn @ before[:3, :3], atol=1e-9)
        mount = np.asarray(turned.schedule.mount)
        np.testing.assert_allclose(mount[0], plan.schedule.mount[0])  # from the lifted pose
        steps = np.abs(np.diff(mount, axis=0)).max(axis=0)
        assert steps[:3].max() < 0.01 and steps[3:].max() < 0.1  # per tick: no jump anywhere
    assert turned_about_glass(plan, lift, 4, 0.1, 0.5) is plan  # a full turn changes nothing


def test_every_name_says_its_variant_and_its_side(lifted):
    world, lift = lifted
    for name, planner in action_planners("pour"):
        plan = planner(world, lift)
        assert plan.info["variant"] == name.split("@")[0]
        assert name == plan.info["variant"] + turn_name(plan.info.get("turn_deg", 0) // 90)


@pytest.mark.slow
def test_the_arm_pours_the_can_as_it_stands_and_records_the_variant():
    """The paper's scenario with the can as placed by default: a grasp is planned (not
    ``unreachable``), the floating gripper confirms the very variant the arm carries out, and
    the report names it."""
    report = execute(get_object("coke_can"), "pour", seed=0)
    result = report.to_dict()
    assert result["reason"] != "unreachable" and report.executed is not None, result["reason"]
    executed = result["attempt_log"][-1]
    assert executed["floating"]["valid"] and executed["variants"]
    assert result["action_variants"] == executed["variants"]
    metrics = result["execution"]["action"]["metrics"]
    assert result["pour_variant"] == metrics["arm_variant"] == metrics["arm_variants_tried"][-1]
    assert metrics["arm_variants_tried"][0] == executed["variants"][0]  # the confirmed one first
    assert result["pour_variant"].split("@")[0] == metrics["variant"]  # the judge's own record
