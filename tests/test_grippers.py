"""Gripper specs: each built-in hand compiles, measures as its spec says, and floats in grasp
trials; the 2F-85's four-bar fingers keep their pads parallel along an arc."""

from __future__ import annotations

import json

import mujoco
import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from graspsim.assets.grippers import (
    GRIPPERS,
    PANDA,
    PREFIX,
    ROBOTIQ_2F85,
    TIAGO,
    GripperSpec,
    floating,
    get_gripper,
)
from graspsim.assets.grippers.measure import (
    finger_length,
    measure_gripper,
    pad_centres_in_grasp_frame,
    pad_gap,
)
from graspsim.assets.mjcf_compile import actuator_ids, compile_mjcf
from graspsim.assets.objects import get_object
from graspsim.cli import main
from graspsim.config import PhysicsConfig
from graspsim.errors import InputError
from graspsim.scene.hand_world import TrialWorld
from graspsim.sim.trial import run_lift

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


def _cylinder_scene(physics: PhysicsConfig, spec: GripperSpec = TIAGO) -> mujoco.MjModel:
    """Floating gripper, a floor, and a free 66 mm cylinder standing at the origin."""
    root = floating.floating_gripper_mjcf(spec, physics)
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


def _close_and_lift(
    model: mujoco.MjModel, pose7: np.ndarray, spec: GripperSpec = TIAGO
) -> tuple[float, float, float]:
    """Grasp trial: open at ``pose7``, close 0.6 s, lift 10 cm in 0.5 s, hold 0.5 s.

    Returns (slip of the cylinder in the grasp frame, cylinder rise, grasp site rise), metres.
    """
    data = mujoco.MjData(model)
    floating.set_floating_gripper_pose(model, pose7)
    mujoco.mj_resetData(model, data)
    fingers = actuator_ids(model, spec.finger_actuators, PREFIX)
    for name in spec.finger_joints:
        joint = _id(model, mujoco.mjtObj.mjOBJ_JOINT, PREFIX + name)
        data.qpos[model.jnt_qposadr[joint]] = spec.open_ctrl
    data.ctrl[fingers] = spec.open_ctrl
    mujoco.mj_step(model, data, nstep=100)
    data.ctrl[fingers] = spec.closed_ctrl
    mujoco.mj_step(model, data, nstep=300)

    site = _id(model, mujoco.mjtObj.mjOBJ_SITE, PREFIX + spec.grasp_site)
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


# --------------------------------------------------------------------------- every built-in hand

HANDS = [TIAGO, PANDA, ROBOTIQ_2F85]
HAND_IDS = [spec.name for spec in HANDS]
# The pad tips' reach beyond the palm, hand open (each module's docstring and header).
FINGER_LENGTH_M = {"tiago": 0.122, "panda": 0.0454, "robotiq_2f85": 0.0594}


@pytest.fixture(scope="module", params=HANDS, ids=HAND_IDS)
def hand_measured(request) -> tuple[GripperSpec, dict]:
    return request.param, measure_gripper(request.param)


def test_every_built_in_hand_is_registered() -> None:
    assert list(GRIPPERS) == ["tiago", "panda", "robotiq_2f85"]
    for spec in HANDS:
        assert get_gripper(spec.name) is spec


def test_each_hand_measures_as_its_spec_says(hand_measured: tuple[GripperSpec, dict]) -> None:
    """Tolerances: the opening within 1 mm (the pads' soft joint limits and equality
    constraints leave < 0.1 mm); the squeeze within 3 % (the TIAGo's chatters 0.3 % about its
    limit on a rigid block, the 2F-85's linkage turns its torque limit into 43.6 N); the pads
    exactly; the finger length within 1 mm."""
    spec, measured = hand_measured
    assert measured["name"] == spec.name
    assert measured["max_opening_m"] == pytest.approx(spec.max_opening_m, abs=1e-3)
    assert measured["finger_force_n"] == pytest.approx(spec.finger_force_n, rel=0.03)
    np.testing.assert_allclose(measured["pad_size_m"], spec.pad_size_m, atol=1e-9)
    assert measured["finger_length_m"] == pytest.approx(FINGER_LENGTH_M[spec.name], abs=1e-3)
    if spec is ROBOTIQ_2F85:
        assert measured["pad_travel_m"] > 0.01  # closing moves the pads out along the approach
    else:
        assert measured["pad_travel_m"] == pytest.approx(0.0, abs=1e-6)


def test_the_datasheet_figures() -> None:
    """Franka hand: 2 x 40 mm, 70 N continuous; 2F-85: 85 mm, its force in 20..235 N."""
    assert PANDA.max_opening_m == pytest.approx(0.080)
    assert PANDA.finger_force_n == pytest.approx(70.0)
    assert ROBOTIQ_2F85.max_opening_m == pytest.approx(0.085, abs=1e-3)
    assert 20.0 <= ROBOTIQ_2F85.finger_force_n <= 235.0


@pytest.mark.parametrize("spec", HANDS, ids=HAND_IDS)
def test_each_hand_compiles_with_its_named_parts(spec: GripperSpec) -> None:
    model = compile_mjcf(floating.floating_gripper_mjcf(spec))
    for name in spec.pads:
        _id(model, mujoco.mjtObj.mjOBJ_GEOM, PREFIX + name)
    for name in spec.finger_joints:
        _id(model, mujoco.mjtObj.mjOBJ_JOINT, PREFIX + name)
    actuator_ids(model, spec.finger_actuators, PREFIX)
    _id(model, mujoco.mjtObj.mjOBJ_SITE, PREFIX + spec.grasp_site)
    _id(model, mujoco.mjtObj.mjOBJ_SITE, PREFIX + spec.mount_site)
    for geom in range(model.ngeom):
        if model.geom_type[geom] == mujoco.mjtGeom.mjGEOM_MESH:
            assert model.geom_contype[geom] == 0 and model.geom_conaffinity[geom] == 0
    # Every moving body of the hand is gravity-compensated (floating.py relies on it).
    for body in range(model.nbody):
        name = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_BODY, body)
        if name.startswith(PREFIX) and model.body_mass[body] > 0:
            assert model.body_gravcomp[body] == 1.0, name


@pytest.mark.parametrize("spec", HANDS, ids=HAND_IDS)
def test_each_palm_lies_where_the_spec_says(spec: GripperSpec) -> None:
    model = compile_mjcf(spec.mjcf())
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    site = _id(model, mujoco.mjtObj.mjOBJ_SITE, spec.grasp_site)
    palm = _id(model, mujoco.mjtObj.mjOBJ_GEOM, "palm")
    offset = data.geom_xpos[palm] - data.site_xpos[site]
    approach = data.site_xmat[site].reshape(3, 3)[:, 2]
    assert -float(offset @ approach) == pytest.approx(spec.palm_behind_grasp_m, abs=1e-6)
    assert finger_length(model, data, spec) > 0.03


def _drive(model: mujoco.MjModel, data: mujoco.MjData, spec: GripperSpec, ctrl: float) -> None:
    data.ctrl[actuator_ids(model, spec.finger_actuators)] = ctrl
    mujoco.mj_step(model, data, nstep=250)


@pytest.mark.parametrize("spec", [PANDA, ROBOTIQ_2F85], ids=["panda", "robotiq_2f85"])
def test_the_grasp_site_is_midway_between_the_pads(spec: GripperSpec) -> None:
    """Across the closing axis at every opening; along the approach a slide hand's pads stay on
    the site, the 2F-85's ride their arc within 7 mm of it (the site at the arc's middle)."""
    model = compile_mjcf(spec.mjcf())
    data = mujoco.MjData(model)
    for ctrl in np.linspace(spec.open_ctrl, spec.closed_ctrl, 5)[:-1]:
        _drive(model, data, spec, ctrl)
        left, right = pad_centres_in_grasp_frame(model, data, spec)
        np.testing.assert_allclose((left + right)[:2] / 2, 0.0, atol=2e-5)
        assert right[0] > 0 > left[0]  # +x closes from the left pad to the right one
        limit = 0.0071 if spec is ROBOTIQ_2F85 else 1e-6
        assert abs(left[2]) < limit and abs(right[2]) < limit


# ---------------------------------------------------------------- the 2F-85's four-bar linkage

# The linkage in the base's y-z plane (menagerie's pivots, metres): the driver's pivot A, the
# spring link's B, the outer finger's tip C (the pin) and the spring link's tip D at q = 0,
# the pad centre P on the follower. D is given as menagerie's model and the MJCF give it, not
# as C + (B - A): the loop solved here shows the parallelogram, it does not assume it.
_A = np.array([0.0306011, 0.054904])
_B = np.array([0.0132, 0.0609])
_C0 = _B + [0.055, 0.0375]
_D0 = _C0 + [-0.0174011, 0.005996]
_P0 = _C0 + [-0.0215, 0.03227]
_BASE_BELOW_FLANGE = 0.0108


def _turn(vector: np.ndarray, angle: float) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    return np.array([c * vector[0] - s * vector[1], s * vector[0] + c * vector[1]])


def _four_bar_pad(q: float) -> tuple[np.ndarray, float]:
    """The right pad's centre (flange x, z) and its tilt at driver angle ``q``: the loop
    solved by hand (circle about B through D, circle about C of radius |CD|)."""
    c = _A + _turn(_C0 - _A, q)
    r_bd, r_cd = np.linalg.norm(_D0 - _B), np.linalg.norm(_D0 - _C0)
    base = np.linalg.norm(c - _B)
    along = (r_bd**2 - r_cd**2 + base**2) / (2 * base)
    across = np.sqrt(r_bd**2 - along**2)
    unit = (c - _B) / base
    normal = np.array([-unit[1], unit[0]])
    candidates = [_B + along * unit + sign * across * normal for sign in (1, -1)]
    d = min(candidates, key=lambda p: np.linalg.norm(p - _turn(_D0 - _B, q) - _B))
    tilt = np.arctan2(*(c - d)[::-1]) - np.arctan2(*(_C0 - _D0)[::-1])
    pad = c + _turn(_P0 - _C0, tilt)
    return np.array([pad[0], -_BASE_BELOW_FLANGE - pad[1]]), float(tilt)


@pytest.fixture(scope="module")
def robotiq_sweep() -> list[dict]:
    """The 2F-85, fixed, driven to five openings; at each the driver angle and the pads."""
    spec = ROBOTIQ_2F85
    model = compile_mjcf(spec.mjcf())
    data = mujoco.MjData(model)
    pads = [_id(model, mujoco.mjtObj.mjOBJ_GEOM, p) for p in spec.pads]
    site = _id(model, mujoco.mjtObj.mjOBJ_SITE, spec.grasp_site)
    driver = model.jnt_qposadr[_id(model, mujoco.mjtObj.mjOBJ_JOINT, "right_driver")]
    sweep = []
    for ctrl in (0.0, 0.2, 0.4, 0.6, 0.75):
        _drive(model, data, spec, ctrl)
        sweep.append(
            {
                "q": float(data.qpos[driver]),
                "gap": pad_gap(model, data, spec),
                "centres": pad_centres_in_grasp_frame(model, data, spec),
                "right_flange": data.geom_xpos[pads[1]].copy(),
                "x_axes": [data.geom_xmat[p].reshape(3, 3)[:, 0].copy() for p in pads],
                "closing": data.site_xmat[site].reshape(3, 3)[:, 0].copy(),
            }
        )
    return sweep


def _degrees(u: np.ndarray, v: np.ndarray) -> float:
    return float(np.degrees(np.arccos(np.clip(abs(u @ v), -1.0, 1.0))))


def test_robotiq_pads_stay_parallel(robotiq_sweep: list[dict]) -> None:
    """Each pad within 0.2 degrees of the closing axis at every opening, the two within 0.2
    degrees of each other (a parallelogram keeps them exactly parallel; the soft loop
    constraints leave a trace)."""
    for pose in robotiq_sweep:
        left, right = pose["x_axes"]
        assert _degrees(left, right) < 0.2
        assert _degrees(right, pose["closing"]) < 0.2


def test_robotiq_pads_move_along_an_arc(robotiq_sweep: list[dict]) -> None:
    """Closing, the gap shrinks and the pad centres move out along the approach: 13 mm from
    open to nearly closed, most of it in the first half of the stroke (an arc, not a line)."""
    gaps = [pose["gap"] for pose in robotiq_sweep]
    rise = [pose["centres"][:, 2].mean() for pose in robotiq_sweep]
    assert gaps[0] == pytest.approx(ROBOTIQ_2F85.max_opening_m, abs=1e-3)
    assert np.all(np.diff(gaps) < -0.01)
    assert np.all(np.diff(rise) > 0)
    assert rise[-1] - rise[0] == pytest.approx(0.0140, abs=1e-3)
    assert rise[2] - rise[0] > 2 * (rise[-1] - rise[2])  # flattening as the crank turns down
    for pose in robotiq_sweep:  # the two pads rise alike
        assert pose["centres"][0, 2] == pytest.approx(pose["centres"][1, 2], abs=1e-4)


def test_robotiq_pads_are_where_the_four_bar_puts_them(robotiq_sweep: list[dict]) -> None:
    """At each driver angle the simulated pad is where the closed loop, solved by hand, puts
    it (within 0.3 mm: the soft <connect> gives way a little), and the loop keeps the
    follower untilted: the pivots make a parallelogram."""
    for pose in robotiq_sweep:
        expected, tilt = _four_bar_pad(pose["q"])
        np.testing.assert_allclose(pose["right_flange"][[0, 2]], expected, atol=3e-4)
        assert abs(tilt) < 1e-6


def test_robotiq_squeeze_follows_the_lever() -> None:
    """The 2.5 N m driver torque over the outer finger's lever, 57.5 mm x cos(its angle from
    the approach): 43.5 N a pad nearly closed, more as the fingers open (the crank leans
    further from the approach: 50.7 N at 70 mm, and a few newtons of friction from the pads'
    slide along the fixed block)."""
    forces = [
        measure_gripper(ROBOTIQ_2F85, block_width_m=w)["finger_force_n"] for w in (0.01, 0.07)
    ]
    assert forces[0] == pytest.approx(2.5 / 0.0575, rel=0.01)
    assert 50.0 < forces[1] < 57.0


# ------------------------------------------------------------------------- holding, per hand


@pytest.mark.parametrize("spec", [PANDA, ROBOTIQ_2F85], ids=["panda", "robotiq_2f85"])
@pytest.mark.parametrize(
    ("approach", "closing", "height"),
    [
        ((0, 0, -1), (np.cos(0.5), np.sin(0.5), 0), 0.10),  # from above, the palm clear of the top
        ((1, 0, 0), (0, 1, 0), 0.06),  # from the side
    ],
    ids=["above", "side"],
)
def test_each_hand_holds_the_cylinder(
    spec: GripperSpec, approach: tuple, closing: tuple, height: float
) -> None:
    model = _cylinder_scene(PhysicsConfig(), spec)
    pose = _grasp_pose(np.array(approach, float), np.array(closing, float), [0, 0, height])
    slip, body_rise, site_rise = _close_and_lift(model, pose, spec)
    assert site_rise > 0.095
    assert body_rise > 0.09
    assert slip < 0.01


SIDE_GRASP = np.array([0.0, 0.0, 0.06, 0.5, 0.5, 0.5, 0.5])  # tests/test_trial.py's


@pytest.mark.parametrize("spec", [PANDA, ROBOTIQ_2F85], ids=["panda", "robotiq_2f85"])
def test_each_hand_lifts_the_can_in_a_trial(spec: GripperSpec) -> None:
    """The kitchen's trial world takes the hand: the can from the side is held."""
    world = TrialWorld.build(get_object("coke_can"), gripper=spec)
    result = run_lift(world, SIDE_GRASP)
    assert result.verdict.valid, result.to_dict()
    assert result.metrics.final_width_m == pytest.approx(0.066, abs=0.003)
    assert result.metrics.left_pad_contacts > 0 and result.metrics.right_pad_contacts > 0


# ------------------------------------------------------------------------------------- the CLI


@pytest.mark.parametrize("spec", [PANDA, ROBOTIQ_2F85], ids=["panda", "robotiq_2f85"])
def test_cli_measures_the_named_hand(spec: GripperSpec, capsys) -> None:
    assert main(["gripper", "--gripper", spec.name, "--json"]) == 0
    figures = json.loads(capsys.readouterr().out)
    assert figures["name"] == spec.name
    assert figures["max_opening_m"] == pytest.approx(spec.max_opening_m, abs=1e-3)
    assert figures["finger_force_n"] == pytest.approx(spec.finger_force_n, rel=0.03)
    assert figures["pad_size_m"] == pytest.approx(list(spec.pad_size_m))
    assert figures["finger_length_m"] == pytest.approx(FINGER_LENGTH_M[spec.name], abs=1e-3)


def test_cli_lists_the_hands(capsys) -> None:
    assert main(["gripper", "--list", "--json"]) == 0
    hands = json.loads(capsys.readouterr().out)
    assert [hand["name"] for hand in hands] == ["tiago", "panda", "robotiq_2f85"]
    assert [hand["default"] for hand in hands] == [True, False, False]
    assert hands[1]["finger_force_n"] == 70.0
    assert main(["gripper", "--list"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert len(lines) == 3 and lines[0].startswith("tiago (default): opens 90.0 mm")


def test_cli_refuses_an_unknown_hand(capsys) -> None:
    assert main(["gripper", "--gripper", "robotiq_3f", "--json"]) == 2
    captured = capsys.readouterr()
    assert captured.out == ""
    assert captured.err.strip().splitlines() == [
        "error: unknown gripper 'robotiq_3f' (choose from tiago, panda, robotiq_2f85)"
    ]
