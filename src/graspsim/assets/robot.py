"""The single-arm TIAGo (fixed base, torso lift, 7-DoF arm) with the PAL gripper attached.

Frames
------
World = ``base_link``: origin on the floor under the base centre, +x forward, +z up. The body
poses follow PAL Robotics' published kinematic table of the single-arm TIAGo (``torso_lift_link`` at
``(-0.062, 0, 0.8885)`` with the torso down; every revolute joint turns about its body's z).
``gripper_link`` sits at site ``gripper_mount`` of ``arm_7_link``: 0.076575 m along arm_7's z,
turned by quat (w x y z) ``(0, -1, 1, 0) / sqrt(2)``, so the fingers point along arm_7's +z.
The grasp frame is the site ``gripper/grasp`` (see :mod:`graspsim.assets.grippers.tiago`).

Control
-------
One position actuator per joint, named as the joint: ``torso_lift_joint`` (kp 30000),
``arm_1_joint`` .. ``arm_4_joint`` (kp 3000), ``arm_5_joint`` .. ``arm_7_joint`` (kp 500),
force-limited at the table's limits, and the finger actuators ``gripper/left_finger`` and
``gripper/right_finger`` (ctrl 0.045 open, 0 closed). Gravity of the robot is compensated
through the actuators (``actuatorgravcomp``), within the same limits.
"""

from __future__ import annotations

import mujoco
from dm_control import mjcf

from graspsim import paths
from graspsim.assets.grippers import PREFIX, TIAGO
from graspsim.assets.mjcf_compile import apply_contact, apply_physics
from graspsim.config import PhysicsConfig
from graspsim.errors import ModelError

TORSO_JOINT = "torso_lift_joint"
ARM_JOINTS = tuple(f"arm_{i}_joint" for i in range(1, 8))
GRIPPER = TIAGO  # the robot's own hand
GRIPPER_PREFIX = PREFIX
GRASP_SITE = GRIPPER_PREFIX + GRIPPER.grasp_site
FINGER_JOINTS = tuple(GRIPPER_PREFIX + n for n in GRIPPER.finger_joints)

# PAL's tucked "home" pose: forearm folded back beside the torso, gripper in front of the base
# (radians; torso in metres; fingers open).
HOME_QPOS: dict[str, float] = {
    TORSO_JOINT: 0.15,
    "arm_1_joint": 0.20,
    "arm_2_joint": -1.34,
    "arm_3_joint": -0.20,
    "arm_4_joint": 1.94,
    "arm_5_joint": -1.57,
    "arm_6_joint": 1.37,
    "arm_7_joint": 0.0,
    FINGER_JOINTS[0]: GRIPPER.open_ctrl,
    FINGER_JOINTS[1]: GRIPPER.open_ctrl,
}


def tiago_xml_path() -> str:
    """Path of the shipped ``tiago_arm.xml``."""
    return str(paths.assets_dir() / "tiago" / "tiago_arm.xml")


def arm_joint_names() -> tuple[str, ...]:
    """The seven arm joints, shoulder to wrist (the torso and fingers are not included)."""
    return ARM_JOINTS


def _gripper_for_arm(physics: PhysicsConfig) -> mjcf.RootElement:
    """The gripper with a negligible housing mass: arm_7's table inertia already includes it."""
    gripper = GRIPPER.mjcf(physics)
    inertial = gripper.find("body", "gripper_link").inertial
    inertial.mass = 1e-4
    inertial.diaginertia = [1e-8, 1e-8, 1e-8]
    return gripper


def tiago_mjcf(physics: PhysicsConfig | None = None) -> mjcf.RootElement:
    """The robot with the gripper attached at ``arm_7_link`` (names of the gripper ``gripper/``).

    ``physics`` (default :class:`PhysicsConfig`) sets the solver options and the contact
    parameters of every collision geom. The fingers' masses are the table's; the housing's is
    folded into ``arm_7_link``.
    """
    physics = physics or PhysicsConfig()
    root = mjcf.from_path(tiago_xml_path())
    apply_physics(root, physics)
    apply_contact(root, physics)
    root.find("site", "gripper_mount").attach(_gripper_for_arm(physics))
    return root


def set_home(model: mujoco.MjModel, data: mujoco.MjData) -> None:
    """Put every joint of :data:`HOME_QPOS` at its home value, at rest, with ctrl = home.

    Each joint's actuator has the joint's name; call ``mj_forward`` afterwards if needed.
    """
    for name, value in HOME_QPOS.items():
        joint = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, name)
        actuator = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_ACTUATOR, name)
        if joint < 0 or actuator < 0:
            raise ModelError(f"model has no joint and actuator named {name!r}")
        data.qpos[model.jnt_qposadr[joint]] = value
        data.qvel[model.jnt_dofadr[joint]] = 0.0
        data.ctrl[actuator] = value
