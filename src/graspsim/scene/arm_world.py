"""The arm world: the kitchen + one object (+ its contents) + the TIAGo standing at the table.

Where the robot stands
----------------------
The base (``base_link``: origin on the floor under the base centre, +x forward) sits at
:data:`BASE_POSITION` = (-0.75, 0, 0) facing +x, on the table's -x side (the side the push
convention of :mod:`graspsim.sim.actions.slide` calls "the robot's"): the table edge is
0.15 m ahead of the base centre. The two bounds that fix it:

- *no closer*: the torso's shoulder box (under arm_1) reaches 0.143 m ahead of the base centre,
  0.63 to 0.70 m up plus the torso lift; ahead of x = -0.743 it overlaps the table top while
  the torso passes 0.01 to 0.12 m. A side grasp of a can at the spot, its pre-grasp 10 cm back,
  already leaves the wrist only 0.30 m from the shoulder (the arm folds no tighter);
- *no farther*: serving carries the object 30 cm beyond the spot; a side grasp there puts the
  wrist about 0.7 m from the shoulder (x = -0.66), against the arm's 0.76 m (shoulder to
  wrist, the summed link offsets).

``y = 0`` is between the target glass (+0.30) and the bin (-0.33); moving towards the glass
made no more pours feasible. The base cylinder (radius 0.265 m, 0.30 m tall) stands 0.115 m
under the table (its underside at 0.71 m, its legs at y = +-0.42). At this distance the
tucked home pose puts the forearm into the table top's edge (from 0.80 m it clears it by
3 mm, in a pocket RRTConnect found no way out of in seconds), so the robot starts in
:data:`READY_QPOS` (torso up, elbow up, the gripper over the table's near edge).
``docs/arm.md`` has the measurements.

The hand
--------
Any parallel gripper (a :class:`~graspsim.assets.grippers.GripperSpec`, default TIAGo's PAL
gripper) rides on the wrist flange: ``robot.tiago_mjcf(physics, gripper=spec)`` puts its flange
on ``arm_7_link/gripper_mount``, its grasp site at ``tiago/gripper/<grasp_site>``. The kinematic
model IK runs on carries the same hand, so the grasp site lies where physics puts it.

Geom ownership (what the action judges read, as in :class:`~graspsim.scene.hand_world.TrialWorld`):
``is_gripper_geom`` marks the hand's geoms only (the subtree of its flange body: the hand that
holds, whose table contacts the actions judge); ``is_arm_geom`` marks the rest of the robot
(torso and arm links), whose contact with anything is an ``arm_collision``.

The ready pose
--------------
The robot starts, and every plan starts, from :data:`READY_QPOS` (wrist bent 1.39 rad at arm_6,
fingers down over the table's near edge). A hand wider than the PAL gripper's 104 mm may sit in
the forearm there: the Franka hand's 204 mm housing, which its model extends 26 mm behind the
flange, cuts 5.8 mm into arm_5's capsule. Such a hand starts instead from :func:`ready_pose`:
arm_6 unbent towards 0 in steps of 0.05 rad until the kinematic model (kitchen + robot) holds
no contact, and one step further (the servos lag by a few hundredths of a radian). A hand clear
at the ready pose (the PAL gripper, the 2F-85) keeps it exactly.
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
from graspsim.frames import pose7_to_matrix
from graspsim.scene.contents import add_particles, place_contents
from graspsim.scene.kitchen import add_object, compile_model, kitchen_arena
from graspsim.scene.staging import spawn_position_world
from graspsim.scene.world import ObjectWorld, _id, _is_under

ROBOT = "tiago/"
HAND = ROBOT + robot.GRIPPER_PREFIX  # the hand's names in the arm scene, whatever the hand
BASE_POSITION = np.array([-0.75, 0.0, 0.0])
BASE_YAW_RAD = 0.0
# The pose the robot arrives at the table in: torso up, upper arm out to the right, elbow up,
# the gripper 25 cm over the table's near edge, fingers down (and open: the hand's open_ctrl).
# (The tucked home pose hangs the forearm below the table top's edge at this distance.)
READY_QPOS: dict[str, float] = {
    robot.TORSO_JOINT: 0.30,
    "arm_1_joint": 0.26,
    "arm_2_joint": 1.07,
    "arm_3_joint": -1.55,
    "arm_4_joint": 1.76,
    "arm_5_joint": 1.06,
    "arm_6_joint": -1.39,
    "arm_7_joint": 0.33,
}
UNBEND_STEP_RAD = 0.05
_UNBENT = "arm_6_joint"


def _yaw_quat_wxyz(yaw: float) -> list[float]:
    return [float(np.cos(yaw / 2)), 0.0, 0.0, float(np.sin(yaw / 2))]


def attach_robot(
    root: mjcf.RootElement, config: Config, gripper: GripperSpec = DEFAULT_GRIPPER
) -> None:
    """Attach the TIAGo with ``gripper`` (names ``tiago/...``) at the base placement of this
    module."""
    frame = root.worldbody.attach(robot.tiago_mjcf(config.physics, gripper=gripper))
    frame.pos = BASE_POSITION.tolist()
    frame.quat = _yaw_quat_wxyz(BASE_YAW_RAD)


def kinematic_model(
    config: Config = DEFAULT, gripper: GripperSpec = DEFAULT_GRIPPER
) -> mujoco.MjModel:
    """The kitchen (table, bin, target glass) and the robot with ``gripper``, without the object
    or particles: the model inverse kinematics runs on (no free bodies), with the arm world's
    frames and names."""
    arena = kitchen_arena(config)
    attach_robot(arena, config, gripper)
    return compile_model(arena)


def ready_pose(kinematic_model: mujoco.MjModel) -> dict[str, float]:
    """The ready pose (joint name -> value, :data:`READY_QPOS`'s keys) for the hand this
    kinematic model carries: :data:`READY_QPOS`, or with arm_6 unbent (the module docstring)."""
    m = kinematic_model
    d = mujoco.MjData(m)
    qpos = {
        name: m.jnt_qposadr[_id(m, mujoco.mjtObj.mjOBJ_JOINT, ROBOT + name)] for name in READY_QPOS
    }
    pose = dict(READY_QPOS)

    def touching() -> bool:
        for name, value in pose.items():
            d.qpos[qpos[name]] = value
        mujoco.mj_kinematics(m, d)
        mujoco.mj_collision(m, d)
        return d.ncon > 0

    if not touching():
        return pose
    bend, sign = abs(READY_QPOS[_UNBENT]), float(np.sign(READY_QPOS[_UNBENT]))
    for step in range(1, int(np.ceil(bend / UNBEND_STEP_RAD)) + 1):
        pose[_UNBENT] = sign * max(bend - step * UNBEND_STEP_RAD, 0.0)
        if not touching():
            pose[_UNBENT] = sign * max(bend - (step + 1) * UNBEND_STEP_RAD, 0.0)
            return pose
    raise ModelError("the hand touches the robot or the kitchen even with the wrist straight")


class ArmWorld(ObjectWorld):
    """A compiled arm scene and the ids the planner, the tracker and the action judges need.

    ``object_yaw_rad`` turns the object about the vertical at its spot (a pan placed with its
    handle towards the robot); grasps stay in the object frame, so
    ``T_world_grasp = T_world_object @ T_object_grasp`` holds whatever the yaw. Its contact and
    particle readings are the floating gripper world's (:class:`ObjectWorld`), with ``gripper``
    as the hand, so both are judged by the same code. ``ready`` is where the robot starts
    (:func:`ready_pose`).
    """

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
        self.record, self.config = record, config
        self.kinematic_model = kinematic_model
        self.object_yaw_rad, self.particle_radius_m = object_yaw_rad, particle_radius_m
        self.ready = ready_pose(kinematic_model)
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
    def build(
        cls,
        record: ObjectRecord,
        config: Config = DEFAULT,
        *,
        gripper: GripperSpec = DEFAULT_GRIPPER,
        object_yaw_rad: float = 0.0,
        contents: bool = True,
    ) -> ArmWorld:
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
            add_particles(
                arena,
                replace(fill, positions=turn.apply(fill.positions)),
                spawn_position_world(record, config.staging),
            )
        return cls(
            record,
            config,
            compile_model(arena),
            kinematic_model(config, gripper),
            gripper=gripper,
            object_yaw_rad=object_yaw_rad,
            particle_radius_m=fill.radius_m if fill is not None else 0.0,
        )

    # ------------------------------------------------------------------ state

    def set_robot_ready(self) -> None:
        """The torso and arm at :attr:`ready`, at rest, servos holding it; the fingers open
        (their joints and actuators at the hand's ``open_ctrl``)."""
        m, d = self.model, self.data
        for name, value in self.ready.items():
            joint = _id(m, mujoco.mjtObj.mjOBJ_JOINT, ROBOT + name)
            actuator = _id(m, mujoco.mjtObj.mjOBJ_ACTUATOR, ROBOT + name)
            d.qpos[m.jnt_qposadr[joint]] = value
            d.qvel[m.jnt_dofadr[joint]] = 0.0
            d.ctrl[actuator] = value
        d.qpos[self.finger_qpos] = self.gripper.open_ctrl
        d.qvel[self._finger_dof] = 0.0
        d.ctrl[self.finger_actuators] = self.gripper.open_ctrl

    def _settled_start_state(self) -> np.ndarray:
        """The object at rest on the table, the robot holding its ready pose, fingers open."""
        m, d = self.model, self.data
        mujoco.mj_resetData(m, d)
        self.set_robot_ready()
        mujoco.mj_forward(m, d)
        mujoco.mj_step(m, d, nstep=int(round(self.config.trial.object_settle_s / m.opt.timestep)))
        d.qvel[:] = 0.0
        d.time = 0.0
        return self.get_state()

    def arm_contacts(self) -> list[tuple[str, str]]:
        """Names of the geom pairs in which a torso or arm link touches anything, now."""
        d = self.data
        n = d.ncon
        if n == 0:
            return []
        g1, g2 = d.contact.geom1[:n], d.contact.geom2[:n]
        hits = np.flatnonzero(self.is_arm_geom[g1] | self.is_arm_geom[g2])
        return [(self.model.geom(g1[i]).name, self.model.geom(g2[i]).name) for i in hits]


def object_to_world(world: ArmWorld, pose7_object: np.ndarray) -> np.ndarray:
    """``T_world_grasp = T_world_object(start) @ T_object_grasp``."""
    return world.start_object_pose_world() @ pose7_to_matrix(pose7_object)


__all__ = [
    "BASE_POSITION",
    "READY_QPOS",
    "ROBOT",
    "ArmWorld",
    "attach_robot",
    "kinematic_model",
    "object_to_world",
    "ready_pose",
]
