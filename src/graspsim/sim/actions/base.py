"""What every action shares: the rollout from the lifted snapshot and the trace it records.

An action is a scripted :class:`~graspsim.sim.schedule.Schedule` that starts where the lift
ended (the snapshot taken by :func:`~graspsim.sim.trial.run_lift`), and a judge that reads the
recorded :class:`Trace`. Rolling out never decides anything; judging never simulates.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import mujoco
import numpy as np

from graspsim.assets.gripper import CLOSED_CTRL
from graspsim.scene import TABLE_TOP_Z
from graspsim.scene.hand_world import TrialWorld
from graspsim.sim.judge import Verdict
from graspsim.sim.schedule import Schedule
from graspsim.sim.trial import LiftResult

TickCallback = Callable[[TrialWorld], None]


@dataclass
class Trace:
    """Per-tick observations of a rollout (world frame), stacked as arrays by :meth:`finish`."""

    object_position: list[np.ndarray] = field(default_factory=list)
    object_up: list[np.ndarray] = field(default_factory=list)
    grasp_position: list[np.ndarray] = field(default_factory=list)
    held: list[bool] = field(default_factory=list)  # both pads touch the object
    touching: list[bool] = field(default_factory=list)  # any gripper geom touches the object
    object_on_table: list[bool] = field(default_factory=list)
    gripper_table: list[int] = field(default_factory=list)
    particles_out: list[int] = field(default_factory=list)
    particles: list[np.ndarray] = field(default_factory=list)  # only the last one is kept

    def record(self, world: TrialWorld) -> None:
        d = world.data
        self.object_position.append(d.xpos[world.object_body].copy())
        self.object_up.append(d.xmat[world.object_body].reshape(3, 3)[:, 2].copy())
        self.grasp_position.append(d.site_xpos[world.grasp_site].copy())
        contacts = world.contact_summary()
        self.held.append(contacts["left"] > 0 and contacts["right"] > 0)
        self.touching.append(contacts["left"] + contacts["right"] + contacts["other"] > 0)
        self.gripper_table.append(contacts["table"])
        self.object_on_table.append(
            lowest_point_height(world) <= world.config.actions.table_contact_tolerance_m
        )
        if world.n_particles:
            self.particles_out.append(int((~world.particles_in_object()).sum()))
            self.particles = [world.particle_positions().copy()]
        else:
            self.particles_out.append(0)

    def tilt_deg(self) -> np.ndarray:
        """Angle between the object's +z and world +z at each tick."""
        up = np.asarray(self.object_up)
        return np.degrees(np.arccos(np.clip(up[:, 2], -1.0, 1.0)))


@dataclass
class ActionResult:
    verdict: Verdict
    metrics: dict[str, Any]

    def to_dict(self) -> dict[str, Any]:
        return {**self.verdict.to_dict(), "metrics": self.metrics}


def start_from_lift(world: TrialWorld, lift: LiftResult) -> Schedule:
    """Restore the lifted snapshot; return a schedule that begins at its mount targets, closed."""
    assert lift.lifted_state is not None and lift.grasp_world is not None
    world.place_gripper(lift.grasp_world)
    world.set_state(lift.lifted_state)
    tick_s = world.config.trial.control_period_steps * world.model.opt.timestep
    schedule = Schedule(tick_s=tick_s)
    schedule.mount.append(np.asarray(lift.lifted_mount_target, dtype=float).copy())
    schedule.fingers.append(CLOSED_CTRL)
    return schedule


def roll_out(world: TrialWorld, schedule: Schedule, on_tick: TickCallback | None = None) -> Trace:
    """Step the schedule from the current state, recording a :class:`Trace` after every tick."""
    m, d = world.model, world.data
    world.last_schedule = schedule  # kept for benchmarks that replay it with bare mj_step
    mount, fingers = schedule.arrays()
    steps = world.config.trial.control_period_steps
    trace = Trace()
    for tick in range(len(schedule)):
        d.ctrl[world.mount_actuators] = mount[tick]
        d.ctrl[world.finger_actuators] = fingers[tick]
        mujoco.mj_step(m, d, nstep=steps)
        trace.record(world)
        if on_tick is not None:
            on_tick(world)
    return trace


def withdraw(schedule: Schedule, lift: LiftResult, distance_m: float, speed_m_s: float) -> None:
    """Append a straight move of the open hand back along its approach axis (the way it came)."""
    assert lift.grasp_world is not None
    back = np.zeros(6)
    back[:3] = -distance_m * lift.grasp_world[:3, 2]
    schedule.move(back, travel_time(distance_m, speed_m_s))


def lowest_point_height(world: TrialWorld) -> float:
    """Height of the object's lowest point above the table top, in the current state.

    The lowest point of a mesh is a vertex of its convex hull, so only those are transformed.
    """
    transform = world.object_pose_world()
    heights = world.record.outline_vertices @ transform[2, :3] + transform[2, 3]
    return float(heights.min() - TABLE_TOP_Z)


def horizontal_direction(vector: np.ndarray, fallback: np.ndarray, min_norm: float) -> np.ndarray:
    """The unit horizontal part of ``vector``, or ``fallback`` if that part is shorter than
    ``min_norm`` (the vector is nearly vertical)."""
    flat = np.array([vector[0], vector[1], 0.0])
    norm = float(np.linalg.norm(flat))
    return flat / norm if norm >= min_norm else np.asarray(fallback, dtype=float)


def travel_time(distance_m: float, speed_m_s: float, minimum_s: float = 0.3) -> float:
    """Seconds for a minimum-jerk move whose mean speed is ``speed_m_s``."""
    return max(minimum_s, abs(distance_m) / speed_m_s)


def rounded(value: float, digits: int = 5) -> float:
    return float(round(float(value), digits))
