"""Open-loop control schedules: scripted motions as actuator targets, computed up front.

A schedule holds one row of mount targets ``(tx, ty, tz, rx, ry, rz)`` and one finger target per
control tick; a tick lasts ``control_period_steps`` physics steps. Because every target is known
before the rollout starts, a trial is a plain loop of ``mj_step(nstep=k)`` calls (or a
``mujoco.rollout``), and checks read the state between ticks.

Profiles: a move from ``a`` to ``b`` follows the minimum-jerk curve
``s(u) = 10 u^3 - 15 u^4 + 6 u^5``, ``u = t / T``. A tug of peak acceleration ``a_max`` over
``T`` seconds is the bump ``d(t) = A (1 - cos(2 pi t / T)) / 2`` with ``A = 2 a_max (T / 2 pi)^2``,
whose acceleration ``A/2 (2 pi / T)^2 cos(2 pi t / T)`` peaks at ``a_max``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.spatial.transform import Rotation

from graspsim.assets.grippers import GripperSpec
from graspsim.config import TrialConfig

_AXIS = {"x": 0, "y": 1, "z": 2}


def minimum_jerk(count: int) -> np.ndarray:
    """``count`` samples of the minimum-jerk profile from 0 (exclusive) to 1 (inclusive)."""
    u = np.arange(1, count + 1) / count
    return 10 * u**3 - 15 * u**4 + 6 * u**5


def tug_amplitude(accel_m_s2: float, duration_s: float) -> float:
    return 2.0 * accel_m_s2 * (duration_s / (2 * np.pi)) ** 2


@dataclass
class Schedule:
    """Targets per tick and the tick at which each named phase starts."""

    tick_s: float
    mount: list[np.ndarray] = field(default_factory=list)  # each (6,)
    fingers: list[float] = field(default_factory=list)
    phases: dict[str, int] = field(default_factory=dict)

    def __len__(self) -> int:
        return len(self.fingers)

    @property
    def last_mount(self) -> np.ndarray:
        return self.mount[-1]

    def ticks(self, seconds: float) -> int:
        return max(1, int(round(seconds / self.tick_s)))

    def begin(self, phase: str) -> None:
        self.phases[phase] = len(self)

    def hold(self, seconds: float, fingers: float | None = None) -> None:
        target = self.fingers[-1] if fingers is None else fingers
        for _ in range(self.ticks(seconds)):
            self.mount.append(self.last_mount.copy())
            self.fingers.append(target)

    def move(self, delta: np.ndarray, seconds: float) -> None:
        """Move the mount targets by ``delta`` (6,) along a minimum-jerk curve."""
        start = self.last_mount.copy()
        for s in minimum_jerk(self.ticks(seconds)):
            self.mount.append(start + s * np.asarray(delta))
            self.fingers.append(self.fingers[-1])

    def follow(self, targets: np.ndarray) -> None:
        """Append one mount target per tick (``targets``: (ticks, 6)), the fingers held."""
        for target in np.asarray(targets, dtype=float):
            self.mount.append(target.copy())
            self.fingers.append(self.fingers[-1])

    def tug(self, direction: np.ndarray, accel: float, seconds: float) -> None:
        """A there-and-back bump of the translation with peak acceleration ``accel``."""
        start = self.last_mount.copy()
        amplitude = tug_amplitude(accel, seconds)
        count = self.ticks(seconds)
        for i in range(1, count + 1):
            offset = np.zeros(6)
            offset[:3] = direction * amplitude * (1 - np.cos(2 * np.pi * i / count)) / 2
            self.mount.append(start + offset)
            self.fingers.append(self.fingers[-1])

    def arrays(self) -> tuple[np.ndarray, np.ndarray]:
        return np.asarray(self.mount), np.asarray(self.fingers)


def target_pose_world(grasp_world: np.ndarray, target: np.ndarray) -> np.ndarray:
    """The grasp frame (4x4, world) that a mount target ``(tx, ty, tz, rx, ry, rz)`` asks for.

    Targets are offsets from the grasp pose ``grasp_world = (p, R)``: the grasp frame sits at
    ``p + t`` turned by ``R_x(rx) R_y(ry) R_z(rz) R`` (world axes, ``rz`` first) about that point,
    as the floating gripper's joints move it (:mod:`graspsim.assets.grippers.floating`). Any
    hand that tracks these poses (the arm) carries out the same schedule.
    """
    pose = np.eye(4)
    turn = Rotation.from_euler("XYZ", target[3:6])  # intrinsic XYZ = R_x R_y R_z
    pose[:3, :3] = turn.as_matrix() @ grasp_world[:3, :3]
    pose[:3, 3] = grasp_world[:3, 3] + target[:3]
    return pose


def axis_vector(name: str) -> np.ndarray:
    """``"+x"`` -> (1, 0, 0), ``"-z"`` -> (0, 0, -1)."""
    vector = np.zeros(3)
    vector[_AXIS[name[1]]] = 1.0 if name[0] == "+" else -1.0
    return vector


def lift_schedule(
    approach_world: np.ndarray, tick_s: float, config: TrialConfig, gripper: GripperSpec
) -> Schedule:
    """Approach along ``approach_world`` (unit, world), close, lift, hold, tug, hold (the
    fingers at ``gripper``'s open and closed targets).

    Mount targets are offsets from the grasp pose in world axes; the schedule starts at the
    pre-grasp offset ``-pregrasp_distance * approach``.
    """
    schedule = Schedule(tick_s=tick_s)
    start = np.zeros(6)
    start[:3] = -config.pregrasp_distance_m * np.asarray(approach_world)
    schedule.mount.append(start)
    schedule.fingers.append(gripper.open_ctrl)
    schedule.phases["approach"] = 0
    schedule.move(-start, config.approach_duration_s)
    schedule.hold(config.settle_duration_s)
    schedule.begin("close")
    schedule.hold(config.close_duration_s, fingers=gripper.closed_ctrl)
    schedule.begin("lift")
    schedule.move(np.array([0, 0, config.lift_height_m, 0, 0, 0]), config.lift_duration_s)
    schedule.hold(config.hold_duration_s)
    schedule.begin("shake")
    for axis in config.tug_axes:
        schedule.tug(axis_vector(axis), config.tug_accel_m_s2, config.tug_duration_s)
    schedule.hold(config.hold_duration_s)
    schedule.begin("end")
    return schedule
