"""The lift trial: approach, close, lift 10 cm, hold, tug along +-x, +-y, +z, judge.

The physics runs once per grasp. Targets come from an open-loop :mod:`schedule`; between control
ticks the loop reads only what it needs to stop early (the approach shoved the object, the fingers
closed on nothing, the object left the hand). The end state is kept as a snapshot
(``mj_getState``) from which action rollouts branch.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import mujoco
import numpy as np
from scipy.spatial.transform import Rotation

from graspsim.assets.gripper import OPEN_CTRL
from graspsim.frames import invert_transform, normalize_pose7
from graspsim.scene.hand_world import TrialWorld, object_to_world
from graspsim.scene.world import ObjectWorld
from graspsim.sim.judge import HELD_REASONS, Verdict, judge_lift
from graspsim.sim.schedule import Schedule, lift_schedule

FrameCallback = Callable[[TrialWorld], None]


@dataclass
class LiftResult:
    """What a lift trial produced: verdict, metrics and (if it ran) the lifted snapshot."""

    verdict: Verdict
    metrics: dict[str, Any]
    held: bool = False  # still between the pads at the end: actions may roll out
    lifted_state: np.ndarray | None = None
    lifted_mount_target: np.ndarray | None = None
    lifted_time_s: float = 0.0
    grasp_world: np.ndarray | None = None
    schedule: Schedule | None = field(default=None, repr=False)

    def to_dict(self) -> dict[str, Any]:
        return {**self.verdict.to_dict(), "metrics": self.metrics}


def object_in_grasp_frame(world: ObjectWorld) -> np.ndarray:
    """``T_grasp_object``: the object in the gripper's grasp frame, now."""
    return invert_transform(world.grasp_pose_world()) @ world.object_pose_world()


def _angle_deg(rotation: np.ndarray) -> float:
    return float(np.degrees(Rotation.from_matrix(rotation).magnitude()))


def pose_change(before: np.ndarray, after: np.ndarray) -> tuple[float, float]:
    """Translation (m) and rotation (deg) between two 4x4 poses."""
    delta = invert_transform(before) @ after
    return float(np.linalg.norm(after[:3, 3] - before[:3, 3])), _angle_deg(delta[:3, :3])


def _round(value: float, digits: int = 6) -> float:
    return float(round(float(value), digits))


def run_lift(
    world: TrialWorld, grasp_object: np.ndarray, on_tick: FrameCallback | None = None
) -> LiftResult:
    """Run the lift trial of the grasp ``grasp_object`` (pose7 in the object frame).

    ``on_tick`` is called after every control tick (for rendering); it must not change state.
    """
    world.set_state(world.start_state)  # the primary model, at the settled start
    m, d = world.model, world.data
    config, criteria = world.config.trial, world.config.lift
    pose = normalize_pose7(grasp_object)
    grasp_world = object_to_world(world, pose)
    metrics: dict[str, Any] = {
        "collision": False,
        "approach_shift_m": 0.0,
        "approach_rotation_deg": 0.0,
        "closed_width_m": 0.0,
        "object_in_gripper": False,
        "slip_m": float("nan"),
        "rotation_deg": float("nan"),
        "max_penetration_m": 0.0,
        "final_width_m": float("nan"),
        "left_pad_contacts": 0,
        "right_pad_contacts": 0,
        "table_contacts": 0,
        "simulated_steps": 0,
    }
    if world.collision_world().open_gripper_collides(grasp_world, criteria.collision_depth_m):
        metrics["collision"] = True
        return LiftResult(judge_lift(metrics, criteria), metrics, grasp_world=grasp_world)

    tick_steps = config.control_period_steps
    schedule = lift_schedule(grasp_world[:3, 2], tick_steps * m.opt.timestep, config)
    mount_targets, finger_targets = schedule.arrays()
    world.set_state(world.start_state)
    world.place_gripper(grasp_world)
    d.qpos[world.mount_qpos] = mount_targets[0]
    d.qpos[world.finger_qpos] = OPEN_CTRL
    d.ctrl[world.mount_actuators] = mount_targets[0]
    d.ctrl[world.finger_actuators] = OPEN_CTRL
    mujoco.mj_forward(m, d)
    object_start = world.object_pose_world()

    close_tick, lift_tick = schedule.phases["close"], schedule.phases["lift"]
    held_reference: np.ndarray | None = None
    held_distance: float | None = None
    table_contacts = 0
    penetration = 0.0
    ticks_run = 0
    stopped = False
    for tick in range(len(schedule)):
        if tick == close_tick:
            shift_m, shift_deg = pose_change(object_start, world.object_pose_world())
            metrics["approach_shift_m"] = _round(shift_m)
            metrics["approach_rotation_deg"] = _round(shift_deg, 3)
            if (
                shift_m > criteria.max_approach_shift_m
                or shift_deg > criteria.max_approach_rotation_deg
            ):
                stopped = True
                break
        if tick == lift_tick:
            metrics["closed_width_m"] = _round(world.pad_gap())
            if metrics["closed_width_m"] < criteria.min_width_m:
                stopped = True
                break
            held_reference = object_in_grasp_frame(world)
            held_distance = float(
                np.linalg.norm(d.xpos[world.object_body] - d.site_xpos[world.grasp_site])
            )
        if held_distance is not None:
            offset = np.linalg.norm(d.xpos[world.object_body] - d.site_xpos[world.grasp_site])
            if abs(offset - held_distance) > criteria.lost_distance_m:
                stopped = True  # the object left the hand: the outcome is decided
                break
        d.ctrl[world.mount_actuators] = mount_targets[tick]
        d.ctrl[world.finger_actuators] = finger_targets[tick]
        mujoco.mj_step(m, d, nstep=tick_steps)
        ticks_run += 1
        if tick % config.contact_check_ticks == 0:
            table, depth = world.gripper_contact_extremes()
            table_contacts = max(table_contacts, table)
            penetration = max(penetration, depth)
        if on_tick is not None:
            on_tick(world)

    contacts = world.contact_summary()
    metrics["left_pad_contacts"] = contacts["left"]
    metrics["right_pad_contacts"] = contacts["right"]
    metrics["table_contacts"] = table_contacts
    metrics["max_penetration_m"] = _round(penetration)
    metrics["final_width_m"] = _round(world.pad_gap())
    metrics["simulated_steps"] = ticks_run * tick_steps
    metrics["object_in_gripper"] = bool(contacts["left"] > 0 and contacts["right"] > 0)
    if held_reference is not None:
        slip, turn = pose_change(held_reference, object_in_grasp_frame(world))
        metrics["slip_m"] = _round(slip)
        metrics["rotation_deg"] = _round(turn, 3)
    metrics["stopped_early"] = stopped
    return judged_lift(world, metrics, mount_targets[-1], grasp_world, schedule)


def judged_lift(
    world: ObjectWorld,
    metrics: dict[str, Any],
    mount_target: np.ndarray,
    grasp_world: np.ndarray,
    schedule: Schedule | None = None,
) -> LiftResult:
    """Judge a finished lift by its ``metrics``; if the object is held, keep the lifted snapshot
    (state, last mount target, time) that the actions start from."""
    verdict = judge_lift(metrics, world.config.lift)
    held = verdict.reason in HELD_REASONS
    return LiftResult(
        verdict,
        metrics,
        held=held,
        lifted_state=world.get_state() if held else None,
        lifted_mount_target=np.asarray(mount_target, dtype=float).copy() if held else None,
        lifted_time_s=float(world.data.time),
        grasp_world=grasp_world,
        schedule=schedule,
    )
