"""The arm world with any parallel gripper on the TIAGo's wrist flange.

:class:`GripperArmWorld` is :class:`~graspsim.scene.arm_world.ArmWorld` (the kitchen, the object,
the robot at :data:`~graspsim.scene.arm_world.BASE_POSITION`) composed with
``robot.tiago_mjcf(physics, gripper=spec)``: the hand's flange on ``arm_7_link/gripper_mount``,
its grasp site ``tiago/gripper/<grasp_site>``, its geoms (the subtree of its flange body) the
hand whose contacts the action judges read, the torso and arm links the rest of the robot. The
kinematic model IK runs on carries the same hand, so the grasp site lies where physics puts it.
With TIAGo's PAL gripper the compiled models are those of ``ArmWorld.build``.

The ready pose
--------------
The robot starts, and every plan starts, from the arm world's ready pose
(:data:`~graspsim.scene.arm_world.READY_QPOS`: wrist bent 1.39 rad at arm_6, fingers down over
the table's near edge). A hand wider than the PAL gripper's 104 mm may sit in the forearm there:
the Franka hand's 204 mm housing, which its model extends 26 mm behind the flange, cuts 5.8 mm
into arm_5's capsule. Such a hand starts instead from :func:`ready_pose`: arm_6 unbent towards
0 in steps of 0.05 rad until the kinematic model (kitchen + robot) holds no contact, and one
step further (the servos lag by a few hundredths of a radian). A hand clear at the ready pose
(the PAL gripper, the 2F-85) keeps it exactly.
"""

from __future__ import annotations

from dataclasses import replace

import mujoco
import numpy as np
from dm_control import mjcf
from scipy.spatial.transform import Rotation

from graspsim.assets import robot
from graspsim.assets.grippers import DEFAULT_GRIPPER, GripperSpec
from graspsim.assets.objects import ObjectRecord
from graspsim.config import DEFAULT, Config
from graspsim.errors import ModelError
from graspsim.plan.arm import GROUP, READY, ArmGroup
from graspsim.scene.arm_world import BASE_POSITION, BASE_YAW_RAD, HAND, ROBOT, ArmWorld
from graspsim.scene.contents import add_particles, place_contents
from graspsim.scene.kitchen import OBJECT_SPOT, add_object, compile_model, kitchen_arena
from graspsim.scene.world import _id, _is_under

UNBEND_STEP_RAD = 0.05
_UNBENT = "arm_6_joint"


def ready_pose(kinematic_model: mujoco.MjModel) -> np.ndarray:
    """The group's ready configuration (``plan.arm.GROUP`` order) for the hand this kinematic
    model carries (see the module docstring): :data:`READY`, or READY with arm_6 unbent."""
    m = kinematic_model
    d = mujoco.MjData(m)
    group = ArmGroup.of(m)
    index = GROUP.index(_UNBENT)
    q = READY.copy()
    bend = abs(float(READY[index]))

    def touching(q: np.ndarray) -> bool:
        group.put(d, q)
        mujoco.mj_kinematics(m, d)
        mujoco.mj_collision(m, d)
        return d.ncon > 0

    if not touching(q):
        return q
    for step in range(1, int(np.ceil(bend / UNBEND_STEP_RAD)) + 1):
        q[index] = np.sign(READY[index]) * max(bend - step * UNBEND_STEP_RAD, 0.0)
        if not touching(q):
            q[index] = np.sign(READY[index]) * max(bend - (step + 1) * UNBEND_STEP_RAD, 0.0)
            return q
    raise ModelError("the hand touches the robot or the kitchen even with the wrist straight")


def ready_configuration(world: ArmWorld) -> np.ndarray:
    """Where the robot of ``world`` starts and every plan starts (a copy)."""
    return getattr(world, "ready_q", READY).copy()


def _yaw_quat_wxyz(yaw: float) -> list[float]:
    return [float(np.cos(yaw / 2)), 0.0, 0.0, float(np.sin(yaw / 2))]


def attach_robot(root: mjcf.RootElement, config: Config, gripper: GripperSpec) -> None:
    """Attach the TIAGo with ``gripper`` (names ``tiago/...``) at the arm world's base."""
    frame = root.worldbody.attach(robot.tiago_mjcf(config.physics, gripper=gripper))
    frame.pos = BASE_POSITION.tolist()
    frame.quat = _yaw_quat_wxyz(BASE_YAW_RAD)


def kinematic_model(config: Config = DEFAULT, gripper: GripperSpec = DEFAULT_GRIPPER):
    """The kitchen and the robot with ``gripper``, no object (the model IK runs on)."""
    arena = kitchen_arena(config)
    attach_robot(arena, config, gripper)
    return compile_model(arena)


class GripperArmWorld(ArmWorld):
    """An :class:`ArmWorld` whose hand is ``gripper`` (see the module docstring)."""

    def __init__(
        self,
        record: ObjectRecord,
        config: Config,
        model: mujoco.MjModel,
        kinematic_model: mujoco.MjModel,
        *,
        gripper: GripperSpec = DEFAULT_GRIPPER,
        object_yaw_rad: float = 0.0,
        particle_radius_m: float = 0.0,
    ) -> None:
        # ArmWorld.__init__ binds the PAL gripper by name; this is it for any spec.
        self.record, self.config = record, config
        self.kinematic_model = kinematic_model
        self.object_yaw_rad, self.particle_radius_m = object_yaw_rad, particle_radius_m
        self.ready_q = ready_pose(kinematic_model)
        self._bind(model, record, gripper, HAND)
        m, body = model, mujoco.mjtObj.mjOBJ_BODY
        self.hand_body = _id(m, body, HAND + robot.hand_root_body(gripper))
        joints = [_id(m, mujoco.mjtObj.mjOBJ_JOINT, HAND + n) for n in gripper.finger_joints]
        self._finger_dof = m.jnt_dofadr[joints].copy()
        self._active = self._scene(m, self.hand_body)
        robot_root = _id(m, body, ROBOT + "base_link")
        collides = (m.geom_contype > 0) | (m.geom_conaffinity > 0)
        robot_bodies = [b for b in range(m.nbody) if _is_under(m, b, robot_root)]
        self.is_robot_geom = np.isin(m.geom_bodyid, robot_bodies) & collides
        self.is_arm_geom = self.is_robot_geom & ~self.is_gripper_geom
        self._settle_start()

    @classmethod
    def build(  # type: ignore[override]
        cls,
        record: ObjectRecord,
        config: Config = DEFAULT,
        *,
        gripper: GripperSpec = DEFAULT_GRIPPER,
        object_yaw_rad: float = 0.0,
        contents: bool = True,
    ) -> GripperArmWorld:
        """Compile the kitchen with ``record`` (turned by ``object_yaw_rad``), its particles
        (a container, with ``contents``) and the robot with ``gripper``; settle the object,
        the robot ready, the fingers open."""
        arena = kitchen_arena(config)
        add_object(arena, record, config)
        arena.find("attachment_frame", record.name).quat = _yaw_quat_wxyz(object_yaw_rad)
        attach_robot(arena, config, gripper)
        fill = place_contents(record, config.contents, config.contents.count) if contents else None
        if fill is not None:
            turn = Rotation.from_euler("z", object_yaw_rad)
            add_particles(arena, replace(fill, positions=turn.apply(fill.positions)), OBJECT_SPOT)
        return cls(
            record,
            config,
            compile_model(arena),
            kinematic_model(config, gripper),
            gripper=gripper,
            object_yaw_rad=object_yaw_rad,
            particle_radius_m=fill.radius_m if fill is not None else 0.0,
        )

    def set_robot_ready(self) -> None:
        """The torso and arm at ``ready_q`` (:func:`ready_pose`), at rest, servos holding it;
        the fingers open (joints and finger actuators at the hand's ``open_ctrl``)."""
        m, d = self.model, self.data
        for name, value in zip(GROUP, self.ready_q, strict=True):
            joint = _id(m, mujoco.mjtObj.mjOBJ_JOINT, ROBOT + name)
            actuator = _id(m, mujoco.mjtObj.mjOBJ_ACTUATOR, ROBOT + name)
            d.qpos[m.jnt_qposadr[joint]] = value
            d.qvel[m.jnt_dofadr[joint]] = 0.0
            d.ctrl[actuator] = value
        open_ = self.gripper.open_ctrl
        d.qpos[self.finger_qpos] = open_
        d.qvel[self._finger_dof] = 0.0
        d.ctrl[self.finger_actuators] = open_


__all__ = [
    "GripperArmWorld",
    "attach_robot",
    "kinematic_model",
    "ready_configuration",
    "ready_pose",
]
