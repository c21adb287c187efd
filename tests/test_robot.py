"""The single-arm TIAGo model: compiles, holds its home pose, matches the kinematic table."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from graspsim.assets import robot
from graspsim.assets.grippers import PREFIX, TIAGO
from graspsim.assets.mjcf_compile import compile_mjcf

# PAL Robotics' published figures (the MJCF's source): joint -> (range, force limit, damping).
TABLE = {
    "torso_lift_joint": ((0.0, 0.35), 500.0, 2000.0),
    "arm_1_joint": ((0.0, 2.74889), 43.0, 10.0),
    "arm_2_joint": ((-1.5708, 1.09083), 43.0, 10.0),
    "arm_3_joint": ((-3.53429, 1.5708), 26.0, 10.0),
    "arm_4_joint": ((-0.392699, 2.35619), 26.0, 10.0),
    "arm_5_joint": ((-2.0944, 2.0944), 3.0, 1.0),
    "arm_6_joint": ((-1.41372, 1.41372), 6.6, 1.0),
    "arm_7_joint": ((-2.0944, 2.0944), 6.6, 1.0),
}


def _id(model: mujoco.MjModel, kind: mujoco.mjtObj, name: str) -> int:
    index = mujoco.mj_name2id(model, kind, name)
    assert index >= 0, f"missing {name}"
    return index


@pytest.fixture(scope="module")
def model() -> mujoco.MjModel:
    return compile_mjcf(robot.tiago_mjcf())


def _home(model: mujoco.MjModel) -> mujoco.MjData:
    data = mujoco.MjData(model)
    robot.set_home(model, data)
    mujoco.mj_forward(model, data)
    return data


def test_compiles_with_one_actuator_per_joint(model: mujoco.MjModel) -> None:
    assert model.nq == model.nv == model.nu == 10
    for name in (*TABLE, *(PREFIX + n for n in TIAGO.finger_joints)):
        joint = _id(model, mujoco.mjtObj.mjOBJ_JOINT, name)
        actuator = _id(model, mujoco.mjtObj.mjOBJ_ACTUATOR, name)
        assert model.actuator_trnid[actuator, 0] == joint
    assert robot.arm_joint_names() == tuple(f"arm_{i}_joint" for i in range(1, 8))


def test_joint_ranges_limits_and_damping_match_table(model: mujoco.MjModel) -> None:
    for name, (limits, force, damping) in TABLE.items():
        joint = _id(model, mujoco.mjtObj.mjOBJ_JOINT, name)
        actuator = _id(model, mujoco.mjtObj.mjOBJ_ACTUATOR, name)
        np.testing.assert_allclose(model.jnt_range[joint], limits, err_msg=name)
        np.testing.assert_allclose(model.actuator_forcerange[actuator], [-force, force])
        np.testing.assert_allclose(model.dof_damping[model.jnt_dofadr[joint]], damping)
        low, high = limits
        assert low <= robot.HOME_QPOS[name] <= high


def test_gripper_sits_on_arm_7_as_in_table(model: mujoco.MjModel) -> None:
    data = _home(model)
    arm_7 = _id(model, mujoco.mjtObj.mjOBJ_BODY, "arm_7_link")
    gripper_link = _id(model, mujoco.mjtObj.mjOBJ_BODY, "gripper/gripper_link")
    arm_rotation = data.xmat[arm_7].reshape(3, 3)
    offset = arm_rotation.T @ (data.xpos[gripper_link] - data.xpos[arm_7])
    np.testing.assert_allclose(offset, [0, 0, 0.076575], atol=1e-9)
    relative = arm_rotation.T @ data.xmat[gripper_link].reshape(3, 3)
    expected = Rotation.from_quat(np.array([-1.0, 1.0, 0.0, 0.0]) / np.sqrt(2)).as_matrix()
    np.testing.assert_allclose(relative, expected, atol=1e-6)


def test_home_is_collision_free_and_holds_still(model: mujoco.MjModel) -> None:
    data = _home(model)
    assert data.ncon == 0
    home = data.qpos.copy()
    mujoco.mj_step(model, data, nstep=int(round(2.0 / model.opt.timestep)))
    assert np.all(np.isfinite(data.qpos)) and np.all(np.isfinite(data.qvel))
    # 0.01 rad for hinges, 1 mm for slides: the slides are the torso and the fingers.
    slides = model.jnt_type == mujoco.mjtJoint.mjJNT_SLIDE
    error = np.abs(data.qpos - home)
    assert np.all(error[slides] < 1e-3)
    assert np.all(error[~slides] < 0.01)


def test_servos_return_to_home_after_a_push(model: mujoco.MjModel) -> None:
    data = _home(model)
    home = data.qpos.copy()
    arm = [model.jnt_qposadr[_id(model, mujoco.mjtObj.mjOBJ_JOINT, n)] for n in robot.ARM_JOINTS]
    data.qpos[arm] += 0.1 * np.array([1, 1, 1, -1, 1, -1, 1])
    mujoco.mj_step(model, data, nstep=1000)
    assert np.abs(data.qpos - home).max() < 0.01


def test_grasp_site_is_within_reach_of_torso(model: mujoco.MjModel) -> None:
    data = _home(model)
    site = _id(model, mujoco.mjtObj.mjOBJ_SITE, PREFIX + TIAGO.grasp_site)
    torso = _id(model, mujoco.mjtObj.mjOBJ_BODY, "torso_lift_link")
    distance = np.linalg.norm(data.site_xpos[site] - data.xpos[torso])
    assert 0.2 < distance < 1.2
    # With the arm straight the grasp site is a full arm's length away (the table's links).
    data.qpos[
        [model.jnt_qposadr[_id(model, mujoco.mjtObj.mjOBJ_JOINT, n)] for n in robot.ARM_JOINTS]
    ] = 0
    mujoco.mj_kinematics(model, data)
    reach = np.linalg.norm(data.site_xpos[site] - data.xpos[torso])
    assert 0.8 < reach < 1.2
