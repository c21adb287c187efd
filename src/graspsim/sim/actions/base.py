"""What every action shares: a plan made from the lifted state, the trace it records, its judge.

An action is three things, kept apart so that any hand can carry it out:

- ``plan(world, lift) -> ActionPlan``: read the current (lifted) state and script the motion as
  a :class:`~graspsim.sim.schedule.Schedule` of hand targets, with named ticks (``marks``) and the
  values the judge will need (``info``);
- a rollout that steps the schedule and records a :class:`Trace` after every tick (the floating
  gripper's :func:`roll_out` here; the arm tracks the same targets in ``graspsim.plan``);
- ``judge(trace, plan, world) -> ActionResult``: the criteria, read off the trace alone.

Rolling out never decides anything; judging never simulates. Plans, traces and judges read a
:class:`HandWorld` (the floating gripper's ``TrialWorld`` or the arm's world); the rollout here
drives the floating gripper's ``TrialWorld``.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field, replace
from typing import Any, Protocol

import mujoco
import numpy as np

from graspsim.assets.grippers import GripperSpec
from graspsim.assets.objects import ObjectRecord
from graspsim.config import Config
from graspsim.errors import SimulationError
from graspsim.scene import TABLE_TOP_Z
from graspsim.scene.hand_world import TrialWorld
from graspsim.scene.kitchen import TABLE_HALF_SIZE
from graspsim.sim.results import ActionResult, LiftResult
from graspsim.sim.schedule import Schedule


class HandWorld(Protocol):
    """What plans, traces and judges read from a world (a compiled scene with one object)."""

    record: ObjectRecord
    config: Config
    gripper: GripperSpec
    object_body: int
    grasp_site: int

    @property
    def model(self) -> mujoco.MjModel: ...
    @property
    def data(self) -> mujoco.MjData: ...
    @property
    def is_gripper_geom(self) -> np.ndarray: ...  # (ngeom,) bool
    @property
    def n_particles(self) -> int: ...
    def object_pose_world(self) -> np.ndarray: ...
    def start_object_pose_world(self) -> np.ndarray: ...
    def contact_summary(self) -> dict[str, float]: ...
    def particle_positions(self) -> np.ndarray: ...
    def particles_in_object(self) -> np.ndarray: ...


TickCallback = Callable[[Any], None]  # called with the world after every control tick


@dataclass
class Trace:
    """Per-tick observations of a rollout (world frame), stacked as arrays by the judges."""

    object_position: list[np.ndarray] = field(default_factory=list)
    object_up: list[np.ndarray] = field(default_factory=list)
    grasp_position: list[np.ndarray] = field(default_factory=list)
    held: list[bool] = field(default_factory=list)  # both pads touch the object
    touching: list[bool] = field(default_factory=list)  # any gripper geom touches the object
    object_on_table: list[bool] = field(default_factory=list)
    gripper_table: list[float] = field(default_factory=list)  # contact counts
    particles_out: list[int] = field(default_factory=list)
    particles: list[np.ndarray] = field(default_factory=list)  # only the last one is kept
    n_particles: int = 0  # particles simulated in this rollout (0: none, or not yet inserted)
    out_at_start: int = 0  # particles already outside the object when the rollout began
    stopped_early: bool = False  # the rollout ended once its outcome was decided
    steps: int = 0  # physics steps simulated

    def __len__(self) -> int:
        return len(self.held)

    def at(self, tick: int) -> int:
        """The row of ``tick`` (a schedule tick), or the last row if the rollout stopped early."""
        return min(tick, len(self) - 1)

    def record(self, world: HandWorld) -> None:
        d = world.data
        self.object_position.append(d.xpos[world.object_body].copy())
        self.object_up.append(d.xmat[world.object_body].reshape(3, 3)[:, 2].copy())
        self.grasp_position.append(d.site_xpos[world.grasp_site].copy())
        contacts = world.contact_summary()
        self.held.append(contacts["left"] > 0 and contacts["right"] > 0)
        self.touching.append(contacts["left"] + contacts["right"] + contacts["other"] > 0)
        self.gripper_table.append(contacts["table"])
        self.object_on_table.append(
            rests_on_table(world, world.config.actions.table_contact_tolerance_m)
        )
        if world.n_particles:
            self.particles_out.append(int((~world.particles_in_object()).sum()))
            self.particles = [world.particle_positions().copy()]
            self.n_particles = world.n_particles
        else:
            self.particles_out.append(0)

    def tilt_deg(self) -> np.ndarray:
        """Angle between the object's +z and world +z at each tick."""
        up = np.asarray(self.object_up)
        return np.degrees(np.arccos(np.clip(up[:, 2], -1.0, 1.0)))


StopRule = Callable[[HandWorld, Trace, int], bool]


@dataclass
class ActionPlan:
    """A scripted motion: its schedule, named ticks, and values the judge needs.

    Marks with a meaning for the rollout: ``contents_on`` / ``contents_off`` (the ticks from and
    until which contents must be simulated, where the fidelity keeps them apart; no
    ``contents_on``: the action never needs them; no ``contents_off``: until the end) and
    ``hold_until`` (before this tick the object must stay in the hand; default: the end).
    ``decided`` tells, after a tick, whether the outcome can no longer change; the ``fast``
    fidelity then stops the rollout there.
    """

    schedule: Schedule
    marks: dict[str, int] = field(default_factory=dict)
    info: dict[str, Any] = field(default_factory=dict)
    decided: StopRule | None = None

    def mark(self, name: str) -> None:
        """Name the tick the schedule has reached (the next target to be appended)."""
        self.marks[name] = len(self.schedule)


Planner = Callable[[HandWorld, LiftResult], ActionPlan]
Judge = Callable[[Trace, ActionPlan, HandWorld], ActionResult]


@dataclass(frozen=True)
class Action:
    """An action: its planner and judge (and, for pour, a rollout of its own)."""

    name: str
    plan: Planner
    judge: Judge
    run: Callable[[TrialWorld, LiftResult, TickCallback | None], ActionResult] | None = None

    def __call__(
        self, world: TrialWorld, lift: LiftResult, on_tick: TickCallback | None = None
    ) -> ActionResult:
        """Roll the action out from the lift's snapshot with the floating gripper; judge it."""
        if self.run is not None:
            return self.run(world, lift, on_tick)
        return rollout_and_judge(self.plan, self.judge, world, lift, on_tick)


def rollout_and_judge(
    plan: Planner,
    judge: Judge,
    world: TrialWorld,
    lift: LiftResult,
    on_tick: TickCallback | None = None,
) -> ActionResult:
    """Restore the lifted snapshot, plan, roll out and judge; the result counts its steps."""
    restore_lifted(world, lift)
    action_plan = plan(world, lift)
    trace = roll_out(world, action_plan, on_tick)
    return replace(judge(trace, action_plan, world), simulated_steps=trace.steps)


def restore_lifted(world: TrialWorld, lift: LiftResult) -> None:
    """Put the floating gripper's world back into the lift's snapshot."""
    if lift.lifted_state is None:
        raise SimulationError(f"the lift ended {lift.verdict.reason!r}: no held state to act from")
    world.place_gripper(lift.grasp_world)
    world.set_state(lift.lifted_state)


def begin_schedule(world: HandWorld, lift: LiftResult) -> Schedule:
    """A schedule that starts at the lift's last hand target, fingers closed."""
    tick_s = world.config.trial.control_period_steps * world.model.opt.timestep
    schedule = Schedule(tick_s=tick_s)
    schedule.mount.append(np.asarray(lift.lifted_mount_target, dtype=float).copy())
    schedule.fingers.append(world.gripper.closed_ctrl)
    return schedule


def object_lost(world: HandWorld, trace: Trace, reference_m: float, tolerance_m: float) -> bool:
    """Has the object left the hand: the pads no longer both touch it (the last traced tick)
    and its distance from the grasp point changed by more than ``tolerance_m``? (Turned far
    in the pads but still between them is not lost: it may yet be carried or dropped.)"""
    if trace.held[-1]:
        return False
    d = world.data
    offset = float(np.linalg.norm(d.xpos[world.object_body] - d.site_xpos[world.grasp_site]))
    return abs(offset - reference_m) > tolerance_m


def roll_out(world: TrialWorld, plan: ActionPlan, on_tick: TickCallback | None = None) -> Trace:
    """Step the plan with the floating gripper, recording a :class:`Trace` after every tick.

    Contents are inserted at ``contents_on`` and removed at ``contents_off`` (no-ops where the
    world keeps them in one model). At ``fast`` fidelity the rollout ends once the outcome is
    decided: the object left the hand before ``hold_until``, or ``plan.decided`` says so.
    """
    schedule, marks = plan.schedule, plan.marks
    mount, fingers = schedule.arrays()
    steps = world.config.trial.control_period_steps
    fast = world.config.fidelity == "fast"
    hold_until = marks.get("hold_until", len(schedule))
    tolerance = world.config.lift.lost_distance_m
    d = world.data
    held_at = float(np.linalg.norm(d.xpos[world.object_body] - d.site_xpos[world.grasp_site]))
    trace = Trace()
    if world.n_particles:  # a lift's tugs may have splashed some out: not this action's doing
        trace.out_at_start = int((~world.particles_in_object()).sum())
    for tick in range(len(schedule)):
        if tick == marks.get("contents_on", -1):
            world.insert_contents()
        if tick == marks.get("contents_off", -1):
            world.remove_contents()
        m, d = world.model, world.data
        d.ctrl[world.mount_actuators] = mount[tick]
        d.ctrl[world.finger_actuators] = fingers[tick]
        mujoco.mj_step(m, d, nstep=steps)
        trace.steps += steps
        trace.record(world)
        if on_tick is not None:
            on_tick(world)
        if fast and (
            (tick < hold_until and object_lost(world, trace, held_at, tolerance))
            or (plan.decided is not None and plan.decided(world, trace, tick))
        ):
            trace.stopped_early = tick < len(schedule) - 1
            break
    world.remove_contents()  # between rollouts a world is always in its primary model
    return trace


def withdraw(
    schedule: Schedule, lift: LiftResult, distance_m: float, speed_m_s: float, minimum_s: float
) -> None:
    """Append a straight move of the open hand back along its approach axis (the way it came)."""
    back = np.zeros(6)
    back[:3] = -distance_m * lift.grasp_world[:3, 2]
    schedule.move(back, travel_time(distance_m, speed_m_s, minimum_s))


def lowest_point_height(world: HandWorld) -> float:
    """Height of the object's lowest point above the table top, in the current state.

    The lowest point of a mesh is a vertex of its convex hull, so only those are transformed.
    """
    transform = world.object_pose_world()
    heights = world.record.outline_vertices @ transform[2, :3] + transform[2, 3]
    return float(heights.min() - TABLE_TOP_Z)


def rests_on_table(world: HandWorld, tolerance_m: float) -> bool:
    """Does the object reach down onto the table top: a vertex of its hull within
    ``tolerance_m`` of the top's height, and over the top (an object held beyond the table's
    edge at the table's height is not on the table)? Read as height, not as a contact: a held
    object chatters by tenths of a millimetre as it slides."""
    transform = world.object_pose_world()
    points = world.record.outline_vertices @ transform[:3, :3].T + transform[:3, 3]
    low = points[:, 2] - TABLE_TOP_Z <= tolerance_m
    over = (np.abs(points[:, 0]) <= TABLE_HALF_SIZE[0]) & (
        np.abs(points[:, 1]) <= TABLE_HALF_SIZE[1]
    )
    return bool(np.any(low & over))


def horizontal_direction(vector: np.ndarray, fallback: np.ndarray, min_norm: float) -> np.ndarray:
    """The unit horizontal part of ``vector``, or ``fallback`` if that part is shorter than
    ``min_norm`` (the vector is nearly vertical)."""
    flat = np.array([vector[0], vector[1], 0.0])
    norm = float(np.linalg.norm(flat))
    return flat / norm if norm >= min_norm else np.asarray(fallback, dtype=float)


def travel_time(distance_m: float, speed_m_s: float, minimum_s: float) -> float:
    """Seconds for a minimum-jerk move whose mean speed is ``speed_m_s``."""
    return max(minimum_s, abs(distance_m) / speed_m_s)


def rounded(value: float, digits: int = 5) -> float:
    return float(round(float(value), digits))
