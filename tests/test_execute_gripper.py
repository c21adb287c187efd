"""``graspsim execute --gripper``: any parallel gripper on the TIAGo's wrist flange (issue 11)."""

from __future__ import annotations

import json

import mujoco
import numpy as np
import pytest

from graspsim.assets import robot
from graspsim.assets.grippers import PANDA, PREFIX, ROBOTIQ_2F85, TIAGO
from graspsim.assets.grippers.floating import site_pose
from graspsim.assets.mjcf_compile import compile_mjcf, element_id
from graspsim.assets.objects import get_object
from graspsim.cli import main
from graspsim.plan import execute as execute_module
from graspsim.plan.arm import GROUP, READY, ArmGroup, ready_configuration
from graspsim.plan.execute import ArmScene, CandidateSource, ExecuteReport, execute
from graspsim.scene.arm_world import HAND, ArmWorld, kinematic_model, ready_pose
from graspsim.sim.judge import HELD_REASONS

# A side grasp of the coke can (object frame) that the arm carries out with the 2F-85 for
# ``clean`` (sampled, seed 0, and confirmed by the floating 2F-85).
GRASP_2F85 = [-0.001313, 6.4e-05, 0.08371, 0.519315, 0.494429, 0.480631, 0.504823]


MODEL_FIELDS = ("body_mass", "body_inertia", "body_pos", "body_quat", "geom_size", "geom_pos",
                "site_pos", "qpos0", "actuator_gainprm", "actuator_forcerange")  # fmt: skip


def _hand_mass(model: mujoco.MjModel, spec) -> float:
    return float(model.body_subtreemass[element_id(
        model, mujoco.mjtObj.mjOBJ_BODY, PREFIX + robot.hand_root_body(spec)
    )])  # fmt: skip


def test_the_2f85_sits_on_the_wrist_flange_fingers_out():
    model = compile_mjcf(robot.tiago_mjcf(gripper=ROBOTIQ_2F85))
    data = mujoco.MjData(model)
    robot.set_home(model, data, ROBOTIQ_2F85)
    mujoco.mj_forward(model, data)
    site = lambda name: element_id(model, mujoco.mjtObj.mjOBJ_SITE, name)  # noqa: E731
    flange, mount = site(robot.FLANGE_SITE), site(PREFIX + ROBOTIQ_2F85.mount_site)
    grasp = site(PREFIX + ROBOTIQ_2F85.grasp_site)
    np.testing.assert_allclose(data.site_xpos[mount], data.site_xpos[flange], atol=1e-9)
    np.testing.assert_allclose(data.site_xmat[mount], data.site_xmat[flange], atol=1e-9)
    # T_world_grasp = T_world_flange @ T_flange_grasp, the offset read from the hand's MJCF.
    offset, _ = site_pose(ROBOTIQ_2F85.mjcf().find("site", ROBOTIQ_2F85.grasp_site))
    expected = data.site_xpos[flange] + data.site_xmat[flange].reshape(3, 3) @ offset
    np.testing.assert_allclose(data.site_xpos[grasp], expected, atol=1e-6)
    # The grasp site lies along arm_7's +z, flange (0.076575 m) plus the hand's 0.14847 m, and
    # approaches along it: the fingers point where the PAL gripper's do.
    arm_7 = element_id(model, mujoco.mjtObj.mjOBJ_BODY, "arm_7_link")
    axis = data.xmat[arm_7].reshape(3, 3)[:, 2]
    along = data.site_xpos[grasp] - data.xpos[arm_7]
    assert abs(along @ axis - (0.076575 + 0.14847)) < 1e-4
    assert np.linalg.norm(along - (along @ axis) * axis) < 1e-4
    assert data.site_xmat[grasp].reshape(3, 3)[:, 2] @ axis > 1 - 1e-9
    # The arm carries the hand's real mass: its own, less the PAL housing arm_7 already holds.
    alone = compile_mjcf(ROBOTIQ_2F85.mjcf())
    real = float(alone.body_mass.sum())
    assert abs(real - 0.95) < 0.01
    assert _hand_mass(model, ROBOTIQ_2F85) == pytest.approx(real - robot.PAL_HOUSING_MASS_KG)
    # The PAL gripper keeps its model: only its fingers beyond arm_7's inertia.
    pal = compile_mjcf(robot.tiago_mjcf())
    assert _hand_mass(pal, TIAGO) == pytest.approx(2 * 0.107001 + 1e-4, abs=1e-6)


def test_tiago_default_world_keeps_its_ready_pose_and_hand():
    world = ArmWorld.build(get_object("coke_can"), contents=False)
    assert world.gripper is TIAGO
    np.testing.assert_array_equal(ready_configuration(world), READY)
    m = world.model
    hand = element_id(m, mujoco.mjtObj.mjOBJ_BODY, HAND + "gripper_link")
    under = {b for b in range(m.nbody) if _under(m, b, hand)}
    collides = (m.geom_contype > 0) | (m.geom_conaffinity > 0)
    expected = np.isin(m.geom_bodyid, sorted(under)) & collides
    np.testing.assert_array_equal(world.is_gripper_geom & collides, expected)
    assert not (world.is_arm_geom & world.is_gripper_geom).any()
    # The fingers start open at the PAL gripper's open ctrl.
    world.set_state(world.start_state)
    np.testing.assert_allclose(world.data.qpos[world.finger_qpos], TIAGO.open_ctrl, atol=2e-3)


def _under(model: mujoco.MjModel, body: int, root: int) -> bool:
    while body > 0:
        if body == root:
            return True
        body = model.body_parentid[body]
    return False


def test_a_hand_in_the_forearm_at_ready_starts_unbent():
    """The Franka hand's wide housing cuts into arm_5 at the ready pose: arm_6 unbends."""
    model = kinematic_model(gripper=PANDA)
    data = mujoco.MjData(model)
    group = ArmGroup.of(model)

    def contacts(q):
        group.put(data, q)
        mujoco.mj_kinematics(model, data)
        mujoco.mj_collision(model, data)
        return [(model.geom(c.geom1).name, model.geom(c.geom2).name) for c in data.contact]

    assert ("tiago/arm_5_capsule", "tiago/gripper/housing") in contacts(READY)
    q = np.array([ready_pose(model)[name] for name in GROUP])
    assert contacts(q) == []
    moved = np.flatnonzero(q != READY)
    assert [GROUP[i] for i in moved] == ["arm_6_joint"] and abs(q[moved[0]]) < abs(READY[moved[0]])
    robotiq = ready_pose(kinematic_model(gripper=ROBOTIQ_2F85))
    np.testing.assert_array_equal([robotiq[name] for name in GROUP], READY)


def test_the_arm_throws_the_can_in_the_bin_with_the_2f85():
    record = get_object("coke_can")
    scene = ArmScene.build(record, gripper=ROBOTIQ_2F85)
    assert scene.gripper is ROBOTIQ_2F85 and scene.labels.gripper is ROBOTIQ_2F85
    report = execute(
        record, "clean", candidates=CandidateSource(poses=[np.array(GRASP_2F85)]), scene=scene
    )
    result = report.to_dict()
    assert result["gripper"] == "robotiq_2f85"
    assert result["success"], (result["reason"], result.get("execution"))
    lift = result["execution"]["lift"]
    assert lift["reason"] in HELD_REASONS
    # The 2F-85's pads closed on the 66 mm can, both touching it.
    assert 0.060 < lift["metrics"]["closed_width_m"] < 0.068
    assert lift["metrics"]["left_pad_contacts"] > 0 and lift["metrics"]["right_pad_contacts"] > 0
    action = result["execution"]["action"]["metrics"]
    assert action["in_bin"] and action["released"]
    assert result["execution"]["arm_contacts"] == []
    with pytest.raises(Exception, match="holds 'robotiq_2f85'"):
        execute(record, "clean", scene=scene, gripper=PANDA)


def test_the_command_line_takes_the_hand(capfd, monkeypatch):
    seen = {}

    def fake(record, action, **kwargs):
        seen.update(kwargs)
        return ExecuteReport(record.name, action, 0.0, [], kwargs["gripper"].name)

    monkeypatch.setattr(execute_module, "execute", fake)
    argv = ["execute", "--object", "coke_can", "--action", "clean", "--json"]
    assert main([*argv, "--gripper", "robotiq_2f85"]) == 0
    assert seen["gripper"] is ROBOTIQ_2F85
    assert json.loads(capfd.readouterr().out)["gripper"] == "robotiq_2f85"
    assert main(argv) == 0
    assert seen["gripper"] is TIAGO
    assert json.loads(capfd.readouterr().out)["gripper"] == "tiago"
    code = main([*argv, "--gripper", "nosuch"])
    assert code == 2
    err = capfd.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error: ") and "nosuch" in err[0], err
