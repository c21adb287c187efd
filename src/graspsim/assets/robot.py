"""The single-arm TIAGo (fixed base, torso lift, 7-DoF arm) with a parallel gripper on its flange.

Frames
------
World = ``base_link``: origin on the floor under the base centre, +x forward, +z up. The body
poses follow PAL Robotics' published kinematic table of the single-arm TIAGo (``torso_lift_link`` at
``(-0.062, 0, 0.8885)`` with the torso down; every revolute joint turns about its body's z).
The wrist flange is the site ``gripper_mount`` of ``arm_7_link``: 0.076575 m along arm_7's z,
turned by quat (w x y z) ``(0, -1, 1, 0) / sqrt(2)`` (a half turn about ``(-x + y) / sqrt(2)``:
the site's -z is arm_7's +z). Any :class:`~graspsim.assets.grippers.GripperSpec` hand is
attached there by its flange (its root body, site ``mount_site`` at the root's origin), so its
fingers, which hang along the flange's -z, point along arm_7's +z, as the PAL gripper's do, and
its grasp frame is the site ``gripper/<grasp_site>``: ``T_arm7_grasp = T_arm7_mount @
T_flange_grasp``. The default hand is TIAGo's own PAL gripper (see
:mod:`graspsim.assets.grippers.tiago`); PAL also sells the TIAGo with the Robotiq 2F-85.

Mass
----
PAL's table folds the PAL gripper's housing (the 0.6 kg of the PAL MJCF's ``gripper_link``)
into arm_7's inertia, so the hand on the flange carries only the mass beyond it: its housing
(the flange body and the bodies welded to it) is scaled by ``(m_h - 0.6) / m_h``, ``m_h`` its
real housing mass (mass and inertia alike, its centre of mass unmoved), and its moving parts
(fingers, linkages) keep their real masses. The arm then carries the hand's real total: 0.76 kg
for the Franka hand (0.73 + 2 x 0.015), 0.95 kg for the 2F-85. A housing no heavier than the
PAL's gets a token 1e-4 kg (TIAGo's own: its model is unchanged); such a hand's wrist carries
up to 0.6 kg more than the real one, at the PAL housing's centre of mass, 0.12 m out along arm_7.

Control
-------
One position actuator per joint, named as the joint: ``torso_lift_joint`` (kp 30000),
``arm_1_joint`` .. ``arm_7_joint`` (kp 3000 for arm_1 .. arm_4, 500 for the wrist),
force-limited at the table's limits, and the hand's finger actuators, ``gripper/<name>`` (for
the PAL gripper ``gripper/left_finger`` and ``gripper/right_finger``: ctrl 0.045 open, 0
closed). Gravity of the robot is compensated through the actuators (``actuatorgravcomp``),
within the same limits.
"""

from __future__ import annotations

import mujoco
import numpy as np
from dm_control import mjcf

from graspsim import paths
from graspsim.assets.grippers import PREFIX, TIAGO, GripperSpec
from graspsim.assets.grippers.floating import site_pose
from graspsim.assets.mjcf_compile import apply_contact, apply_physics, compile_mjcf
from graspsim.config import PhysicsConfig
from graspsim.errors import ModelError

TORSO_JOINT = "torso_lift_joint"
ARM_JOINTS = tuple(f"arm_{i}_joint" for i in range(1, 8))
FLANGE_SITE = "gripper_mount"  # arm_7's wrist flange, where any hand's mount site goes
# The PAL housing's mass that arm_7's inertia already holds (TIAGo's gripper_link).
PAL_HOUSING_MASS_KG = 0.6
_TOKEN_MASS_KG, _TOKEN_INERTIA = 1e-4, 1e-8

GRIPPER_PREFIX = PREFIX  # any hand's names in the robot model: gripper/<name in its MJCF>

# PAL's tucked "home" pose: forearm folded back beside the torso, gripper in front of the base
# (radians; torso in metres). The fingers, whatever the hand, go open (:func:`set_home`).
HOME_QPOS: dict[str, float] = {
    TORSO_JOINT: 0.15,
    "arm_1_joint": 0.20,
    "arm_2_joint": -1.34,
    "arm_3_joint": -0.20,
    "arm_4_joint": 1.94,
    "arm_5_joint": -1.57,
    "arm_6_joint": 1.37,
    "arm_7_joint": 0.0,
}


def tiago_xml_path() -> str:
    """Path of the shipped ``tiago_arm.xml``."""
    return str(paths.assets_dir() / "tiago" / "tiago_arm.xml")


def arm_joint_names() -> tuple[str, ...]:
    """The seven arm joints, shoulder to wrist (the torso and fingers are not included)."""
    return ARM_JOINTS


def hand_root_body(gripper: GripperSpec) -> str:
    """The name, within the hand's namescope, of the hand's flange body (the body of its mount
    site): the root of the subtree that is the hand in any composed model."""
    site = gripper.mjcf().find("site", gripper.mount_site)
    if site is None:
        raise ModelError(f"gripper {gripper.name!r} has no mount site {gripper.mount_site!r}")
    return site.parent.name


def _housing(hand: mjcf.RootElement) -> list[mjcf.Element]:
    """The flange body and the bodies welded to it (no joint between them and the flange)."""
    bodies, todo = [], list(hand.worldbody.get_children("body"))
    while todo:
        body = todo.pop()
        if body.get_children("joint") or body.get_children("freejoint"):
            continue
        bodies.append(body)
        todo.extend(body.get_children("body"))
    return bodies


def _gripper_for_arm(physics: PhysicsConfig, gripper: GripperSpec) -> mjcf.RootElement:
    """``gripper``'s MJCF with its housing lightened by the PAL housing arm_7 already carries
    (the module docstring's *Mass*)."""
    hand = gripper.mjcf(physics)
    pos, quat = site_pose(hand.find("site", gripper.mount_site))
    if np.linalg.norm(pos) > 1e-9 or abs(abs(quat[0]) - 1.0) > 1e-9:
        raise ModelError(f"gripper {gripper.name!r}: its mount site is not the flange's origin")
    housing = _housing(hand)
    compiled = compile_mjcf(gripper.mjcf(physics))  # the masses MuJoCo gives each body
    masses = {}
    for body in housing:
        index = mujoco.mj_name2id(compiled, mujoco.mjtObj.mjOBJ_BODY, body.name)
        masses[body.name] = (index, float(compiled.body_mass[index]))
    total = sum(mass for _, mass in masses.values())
    scale = (total - PAL_HOUSING_MASS_KG) / total if total > 0 else 0.0
    for body in housing:
        index, mass = masses[body.name]
        inertial = body.inertial
        if scale <= 1e-9:  # no heavier than the PAL's housing: a token mass, as TIAGo's own
            if inertial is None:
                inertial = body.add("inertial", pos=compiled.body_ipos[index].tolist())
            inertial.mass = _TOKEN_MASS_KG
            inertial.diaginertia = [_TOKEN_INERTIA] * 3
            inertial.fullinertia = None
            continue
        if inertial is None:  # inertia from the geoms: write MuJoCo's, scaled
            body.add(
                "inertial",
                pos=compiled.body_ipos[index].tolist(),
                quat=compiled.body_iquat[index].tolist(),
                mass=mass * scale,
                diaginertia=(compiled.body_inertia[index] * scale).tolist(),
            )
            continue
        inertial.mass = mass * scale
        if inertial.fullinertia is not None:
            inertial.fullinertia = (np.asarray(inertial.fullinertia, float) * scale).tolist()
        else:
            inertial.diaginertia = (np.asarray(inertial.diaginertia, float) * scale).tolist()
    return hand


def tiago_mjcf(
    physics: PhysicsConfig | None = None, gripper: GripperSpec = TIAGO
) -> mjcf.RootElement:
    """The robot with ``gripper`` (default TIAGo's PAL gripper) attached at the wrist flange
    ``arm_7_link/gripper_mount``, the hand's names under ``gripper/``.

    ``physics`` (default :class:`PhysicsConfig`) sets the solver options and the contact
    parameters of every collision geom. Masses: the module docstring's *Mass*.
    """
    physics = physics or PhysicsConfig()
    root = mjcf.from_path(tiago_xml_path())
    apply_physics(root, physics)
    apply_contact(root, physics)
    root.find("site", FLANGE_SITE).attach(_gripper_for_arm(physics, gripper))
    return root


def set_home(model: mujoco.MjModel, data: mujoco.MjData, gripper: GripperSpec = TIAGO) -> None:
    """Put every joint of :data:`HOME_QPOS` at its home value, at rest, with ctrl = home, and
    ``gripper``'s fingers open (joints and actuators at ``open_ctrl``).

    Each arm joint's actuator has the joint's name; call ``mj_forward`` afterwards if needed.
    """
    for name, value in HOME_QPOS.items():
        joint = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, name)
        actuator = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_ACTUATOR, name)
        if joint < 0 or actuator < 0:
            raise ModelError(f"model has no joint and actuator named {name!r}")
        data.qpos[model.jnt_qposadr[joint]] = value
        data.qvel[model.jnt_dofadr[joint]] = 0.0
        data.ctrl[actuator] = value
    for name in gripper.finger_joints:
        joint = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, PREFIX + name)
        if joint < 0:
            raise ModelError(f"model has no finger joint {PREFIX + name!r}")
        data.qpos[model.jnt_qposadr[joint]] = gripper.open_ctrl
        data.qvel[model.jnt_dofadr[joint]] = 0.0
    for name in gripper.finger_actuators:
        actuator = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_ACTUATOR, PREFIX + name)
        if actuator < 0:
            raise ModelError(f"model has no finger actuator {PREFIX + name!r}")
        data.ctrl[actuator] = gripper.open_ctrl
