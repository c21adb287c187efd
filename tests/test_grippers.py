"""Gripper specs: the TIAGo hand compiles, measures as its spec says, and floats in grasp trials."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from graspsim.assets.grippers import PREFIX, TIAGO, floating, get_gripper
from graspsim.assets.grippers.measure import measure_gripper, pad_gap
from graspsim.assets.mjcf_compile import actuator_ids, compile_mjcf
from graspsim.config import PhysicsConfig
from graspsim.errors import InputError

CYLINDER_RADIUS = 0.033
CYLINDER_HALF_HEIGHT = 0.061
CYLINDER_MASS = 0.2


def _id(model: mujoco.MjModel, kind: mujoco.mjtObj, name: str) -> int:
    index = mujoco.mj_name2id(model, kind, name)
    assert index >= 0, f"missing {name}"
    return index


def _grasp_pose(approach: np.ndarray, closing: np.ndarray, position: np.ndarray) -> np.ndarray:
    """pose7 of a grasp frame with +z along ``approach`` and +x along ``closing``."""
    z = np.asarray(approach, float) / np.linalg.norm(approach)
    x = np.asarray(closing, float) - z * np.dot(closing, z)
    x /= np.linalg.norm(x)
    rotation = np.column_stack([x, np.cross(z, x), z])
    return np.concatenate([position, Rotation.from_matrix(rotation).as_quat()])


def _cylinder_scene(physics: PhysicsConfig) -> mujoco.MjModel:
    """Floating gripper, a floor, and a free 66 mm cylinder standing at the origin."""
    root = floating.floating_gripper_mjcf(TIAGO, physics)
    root.worldbody.add("geom", name="floor", type="plane", size=[1, 1, 0.1])
    body = root.worldbody.add("body", name="cylinder", pos=[0, 0, CYLINDER_HALF_HEIGHT])
    body.add("freejoint")
    body.add(
        "geom",
        type="cylinder",
        size=[CYLINDER_RADIUS, CYLINDER_HALF_HEIGHT],
        mass=CYLINDER_MASS,
        condim=physics.condim,
        friction=list(physics.friction),
        solref=list(physics.solref),
        solimp=list(physics.solimp),
    )
    return compile_mjcf(root)


def _close_and_lift(model: mujoco.MjModel, pose7: np.ndarray) -> tuple[float, float, float]:
    """Grasp trial: open at ``pose7``, close 0.6 s, lift 10 cm in 0.5 s, hold 0.5 s.

    Returns (slip of the cylinder in the grasp frame, cylinder rise, grasp site rise), metres.
    """
    data = mujoco.MjData(model)
    floating.set_floating_gripper_pose(model, pose7)
    mujoco.mj_resetData(model, data)
    fingers = actuator_ids(model, TIAGO.finger_actuators, PREFIX)
    for name in TIAGO.finger_joints:
        joint = _id(model, mujoco.mjtObj.mjOBJ_JOINT, PREFIX + name)
        data.qpos[model.jnt_qposadr[joint]] = TIAGO.open_ctrl
    data.ctrl[fingers] = TIAGO.open_ctrl
    mujoco.mj_step(model, data, nstep=100)
    data.ctrl[fingers] = TIAGO.closed_ctrl
    mujoco.mj_step(model, data, nstep=300)

    site = _id(model, mujoco.mjtObj.mjOBJ_SITE, PREFIX + TIAGO.grasp_site)
    body = _id(model, mujoco.mjtObj.mjOBJ_BODY, "cylinder")

    def in_grasp_frame() -> np.ndarray:
        rotation = data.site_xmat[site].reshape(3, 3)
        return rotation.T @ (data.xpos[body] - data.site_xpos[site])

    held_at, body_z, site_z = in_grasp_frame(), data.xpos[body][2], data.site_xpos[site][2]
    tz = actuator_ids(model, ("tz",))[0]
    steps = 250
    for step in range(steps):
        data.ctrl[tz] = 0.1 * (step + 1) / steps
        mujoco.mj_step(model, data)
    mujoco.mj_step(model, data, nstep=250)
    assert np.all(np.isfinite(data.qpos))
    slip = float(np.linalg.norm(in_grasp_frame() - held_at))
    return slip, data.xpos[body][2] - body_z, data.site_xpos[site][2] - site_z


@pytest.fixture(scope="module")
def measured() -> dict:
    return measure_gripper(TIAGO)


@pytest.fixture(scope="module")
def cylinder_scene() -> mujoco.MjModel:
    return _cylinder_scene(PhysicsConfig())


def test_models_compile_with_named_parts() -> None:
    fixed = compile_mjcf(TIAGO.mjcf())
    assert fixed.nu == 2 and fixed.nq == 2
    for name in ("left_pad", "right_pad"):
        _id(fixed, mujoco.mjtObj.mjOBJ_GEOM, name)
    _id(fixed, mujoco.mjtObj.mjOBJ_SITE, "grasp")
    hand = compile_mjcf(floating.floating_gripper_mjcf(TIAGO))
    names = [mujoco.mj_id2name(hand, mujoco.mjtObj.mjOBJ_ACTUATOR, i) for i in range(8)]
    assert names[:6] == list(floating.MOUNT_JOINTS)
    assert sorted(names[6:]) == ["gripper/left_finger", "gripper/right_finger"]
    assert hand.nq == 8
    # Collision is primitives only; meshes never collide.
    for geom in range(hand.ngeom):
        if hand.geom_type[geom] == mujoco.mjtGeom.mjGEOM_MESH:
            assert hand.geom_contype[geom] == 0 and hand.geom_conaffinity[geom] == 0


def test_the_spec_is_what_simulation_measures(measured: dict) -> None:
    """The figures sampling, features and planning read are the compiled model's."""
    assert measured["max_opening_m"] == pytest.approx(TIAGO.max_opening_m, abs=1e-3)
    assert measured["finger_force_n"] == pytest.approx(TIAGO.finger_force_n, abs=0.5)
    np.testing.assert_allclose(measured["pad_size_m"], TIAGO.pad_size_m, atol=1e-9)


def test_a_gripper_is_named_from_the_built_ins() -> None:
    assert get_gripper("tiago") is TIAGO
    with pytest.raises(InputError, match="tiago"):
        get_gripper("robotiq_3f")


def test_the_palm_lies_where_the_spec_says() -> None:
    """``palm_behind_grasp_m`` (the pour's aim reads it) is the palm collider's distance."""
    model = compile_mjcf(TIAGO.mjcf())
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    site = _id(model, mujoco.mjtObj.mjOBJ_SITE, TIAGO.grasp_site)
    palm = _id(model, mujoco.mjtObj.mjOBJ_GEOM, "palm")
    offset = data.geom_xpos[palm] - data.site_xpos[site]
    approach = data.site_xmat[site].reshape(3, 3)[:, 2]
    assert -float(offset @ approach) == pytest.approx(TIAGO.palm_behind_grasp_m, abs=1e-9)


@pytest.mark.parametrize("width_m", [0.004, 0.04])
def test_fingers_squeeze_at_the_effort_limit_whatever_the_width(width_m: float) -> None:
    """Thin parts (a handle) get the same 16 N as wide ones: the servo saturates."""
    force = measure_gripper(TIAGO, block_width_m=width_m)["finger_force_n"]
    assert force == pytest.approx(16.0, abs=0.5)


def test_pad_size(measured: dict) -> None:
    np.testing.assert_allclose(measured["pad_size_m"], [0.01, 0.05, 0.11], atol=1e-9)


def test_grasp_site_is_midway_between_pads() -> None:
    model = compile_mjcf(TIAGO.mjcf())
    data = mujoco.MjData(model)
    data.qpos[:] = 0.03
    mujoco.mj_forward(model, data)
    left, right = (_id(model, mujoco.mjtObj.mjOBJ_GEOM, p) for p in TIAGO.pads)
    site = _id(model, mujoco.mjtObj.mjOBJ_SITE, "grasp")
    midway = (data.geom_xpos[left] + data.geom_xpos[right]) / 2
    np.testing.assert_allclose(data.site_xpos[site], midway, atol=1e-12)
    axes = data.site_xmat[site].reshape(3, 3)
    closing = data.geom_xpos[right] - data.geom_xpos[left]
    np.testing.assert_allclose(axes[:, 0], closing / np.linalg.norm(closing), atol=1e-12)
    # Approach points from the palm out along the fingers.
    palm = _id(model, mujoco.mjtObj.mjOBJ_GEOM, "palm")
    assert np.dot(axes[:, 2], data.site_xpos[site] - data.geom_xpos[palm]) > 0.1
    assert pad_gap(model, data, TIAGO) == pytest.approx(0.06, abs=1e-9)


@pytest.mark.parametrize(
    ("approach", "closing", "height"),
    [
        ((0, 0, -1), (np.cos(0.5), np.sin(0.5), 0), 0.065),  # from above, turned 0.5 rad
        ((1, 0, 0), (0, 1, 0), 0.06),  # from the side
        ((1, 0, -0.5), (0, 1, 0), 0.07),  # from the side, tilted down
    ],
)
def test_floating_gripper_holds_cylinder(
    cylinder_scene: mujoco.MjModel, approach: tuple, closing: tuple, height: float
) -> None:
    pose = _grasp_pose(np.array(approach, float), np.array(closing, float), [0, 0, height])
    slip, body_rise, site_rise = _close_and_lift(cylinder_scene, pose)
    assert site_rise > 0.095
    assert body_rise > 0.09
    assert slip < 0.01


def test_hold_is_by_friction() -> None:
    # 16 N a pad against 1.96 N of weight: mu 0.03 cannot hold (needs 0.061), mu 0.1 can.
    pose = _grasp_pose(np.array([0.0, 0.0, -1.0]), np.array([1.0, 0.0, 0.0]), [0, 0, 0.065])
    slips = {}
    for mu in (0.03, 0.1):
        physics = PhysicsConfig(friction=(mu, 0.01, 0.0001))
        slips[mu], _, _ = _close_and_lift(_cylinder_scene(physics), pose)
    assert slips[0.03] > 0.03
    assert slips[0.1] < 0.01


def test_physics_config_reaches_the_pads() -> None:
    physics = PhysicsConfig(friction=(0.5, 0.02, 0.0002), solref=(0.01, 1.0))
    model = compile_mjcf(floating.floating_gripper_mjcf(TIAGO, physics))
    pad = _id(model, mujoco.mjtObj.mjOBJ_GEOM, "gripper/left_pad")
    np.testing.assert_allclose(model.geom_friction[pad], physics.friction)
    np.testing.assert_allclose(model.geom_solref[pad], physics.solref)
    assert model.geom_condim[pad] == physics.condim
    assert model.opt.integrator == mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    assert model.opt.cone == mujoco.mjtCone.mjCONE_ELLIPTIC


def test_closing_beside_cylinder_lifts_nothing(cylinder_scene: mujoco.MjModel) -> None:
    closing = np.array([np.cos(0.5), np.sin(0.5), 0.0])
    beside = 0.08 * np.cross([0.0, 0.0, 1.0], closing)
    pose = _grasp_pose(np.array([0.0, 0.0, -1.0]), closing, beside + [0, 0, 0.065])
    _, body_rise, site_rise = _close_and_lift(cylinder_scene, pose)
    assert site_rise > 0.095
    assert abs(body_rise) < 0.002


def test_set_pose_and_joint_offsets_are_in_world_axes() -> None:
    model = compile_mjcf(floating.floating_gripper_mjcf(TIAGO))
    data = mujoco.MjData(model)
    site = _id(model, mujoco.mjtObj.mjOBJ_SITE, "gripper/grasp")
    tx = actuator_ids(model, ("tx",))[0]
    rng = np.random.default_rng(7)
    for quat in Rotation.random(4, random_state=11).as_quat():
        position = rng.uniform(-0.5, 0.5, 3)
        floating.set_floating_gripper_pose(model, np.concatenate([position, quat]))
        mujoco.mj_resetData(model, data)
        mujoco.mj_forward(model, data)
        np.testing.assert_allclose(data.site_xpos[site], position, atol=1e-12)
        rotation = Rotation.from_quat(quat).as_matrix()
        np.testing.assert_allclose(data.site_xmat[site].reshape(3, 3), rotation, atol=1e-12)
        data.ctrl[tx] = 0.05
        mujoco.mj_step(model, data, nstep=250)
        np.testing.assert_allclose(data.site_xpos[site] - position, [0.05, 0, 0], atol=1e-3)
        np.testing.assert_allclose(data.site_xmat[site].reshape(3, 3), rotation, atol=1e-3)


def test_hinges_turn_about_the_grasp_point() -> None:
    model = compile_mjcf(floating.floating_gripper_mjcf(TIAGO))
    data = mujoco.MjData(model)
    quat = Rotation.from_euler("xyz", [0.4, -1.0, 2.0]).as_quat()
    floating.set_floating_gripper_pose(model, np.concatenate([[0.1, 0.2, 0.3], quat]))
    hinges = [
        model.jnt_qposadr[_id(model, mujoco.mjtObj.mjOBJ_JOINT, n)] for n in floating.MOUNT_HINGES
    ]
    data.qpos[hinges] = [0.3, -0.5, 0.7]
    mujoco.mj_kinematics(model, data)
    site = _id(model, mujoco.mjtObj.mjOBJ_SITE, "gripper/grasp")
    np.testing.assert_allclose(data.site_xpos[site], [0.1, 0.2, 0.3], atol=1e-12)
    offset = Rotation.from_euler("XYZ", [0.3, -0.5, 0.7])  # intrinsic = Rx Ry Rz in world
    expected = (offset * Rotation.from_quat(quat)).as_matrix()
    np.testing.assert_allclose(data.site_xmat[site].reshape(3, 3), expected, atol=1e-12)
