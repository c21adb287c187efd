"""The planning group: the torso lift and the seven arm joints, addressed in any model.

A configuration ``q`` of the group is an (8,) array ordered ``torso_lift_joint, arm_1_joint ..
arm_7_joint`` (metres for the torso, radians for the rest). The same group is addressed in the
robot-alone model that inverse kinematics runs on and in the arm world that physics runs on
(both name the joints ``tiago/...``), so a ``q`` moves between them by name, never by index.

Velocity limits
---------------
Paths are timed and tracked within :data:`VELOCITY_LIMITS`, graspsim's own choice for the
model (not figures from PAL): 0.07 m/s for the torso, 1.5 rad/s for the shoulder and elbow
joints, 2.0 rad/s for the wrist. At these speeds the position servos of the model lag their
targets by about ``(kv + damping) v / kp``: 0.03 rad at the shoulder, 0.024 rad at the wrist.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from graspsim.assets import robot
from graspsim.errors import ModelError
from graspsim.scene.arm_world import READY_QPOS, ROBOT, ArmWorld

GROUP = (robot.TORSO_JOINT, *robot.ARM_JOINTS)
VELOCITY_LIMITS: dict[str, float] = {
    robot.TORSO_JOINT: 0.07,
    **{name: 1.5 for name in robot.ARM_JOINTS[:4]},
    **{name: 2.0 for name in robot.ARM_JOINTS[4:]},
}
HOME = np.array([robot.HOME_QPOS[name] for name in GROUP])
# Where every plan starts with the PAL gripper (another hand: scene.arm_world.ready_pose).
READY = np.array([READY_QPOS[name] for name in GROUP])


def ready_configuration(world: ArmWorld) -> np.ndarray:
    """Where the robot of ``world`` starts and every plan starts, as a group configuration."""
    return np.array([world.ready[name] for name in GROUP])


@dataclass(frozen=True)
class ArmGroup:
    """Where the group's joints live in one model: qpos and dof addresses, actuators, limits."""

    names: tuple[str, ...]
    qpos: np.ndarray
    dof: np.ndarray
    actuators: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    velocity: np.ndarray

    @classmethod
    def of(cls, model: mujoco.MjModel, prefix: str = ROBOT) -> ArmGroup:
        """The group in ``model``, whose joints and actuators are named ``prefix + joint``."""
        names = tuple(prefix + name for name in GROUP)
        joints = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, n) for n in names]
        actuators = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_ACTUATOR, n) for n in names]
        missing = [n for n, j, a in zip(names, joints, actuators, strict=True) if j < 0 or a < 0]
        if missing:
            raise ModelError(f"model has no joint or actuator {missing[0]!r}")
        return cls(
            names=names,
            qpos=model.jnt_qposadr[joints].copy(),
            dof=model.jnt_dofadr[joints].copy(),
            actuators=np.array(actuators),
            lower=model.jnt_range[joints, 0].copy(),
            upper=model.jnt_range[joints, 1].copy(),
            velocity=np.array([VELOCITY_LIMITS[name] for name in GROUP]),
        )

    def __len__(self) -> int:
        return len(self.names)

    def get(self, data: mujoco.MjData) -> np.ndarray:
        return data.qpos[self.qpos].copy()

    def put(self, data: mujoco.MjData, q: np.ndarray) -> None:
        data.qpos[self.qpos] = q

    def clip(self, q: np.ndarray) -> np.ndarray:
        return np.clip(q, self.lower, self.upper)

    def sample(self, rng: np.random.Generator) -> np.ndarray:
        """A configuration drawn uniformly within the joint limits."""
        return rng.uniform(self.lower, self.upper)
