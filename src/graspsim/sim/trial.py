"""The lift trial: approach, close, lift 10 cm, hold, tug along +-x, +-y, +z, judge.

The physics runs once per grasp. Targets come from an open-loop :mod:`schedule`; between control
ticks the loop reads only what it needs to stop early (the approach shoved the object, the fingers
closed on nothing, the object left the hand). The end state is kept as a snapshot
(``mj_getState``) from which action rollouts branch.
"""

from __future__ import annotations

from collections.abc import Callable

import mujoco
import numpy as np

from graspsim.config import LiftCriteria
from graspsim.frames import normalize_pose7
from graspsim.scene.hand_world import TrialWorld, object_to_world
from graspsim.scene.world import ObjectWorld
from graspsim.sim.judge import HELD_REASONS, judge_lift
from graspsim.sim.lift_monitor import LiftMonitor
from graspsim.sim.results import LiftMetrics, LiftResult
from graspsim.sim.schedule import Schedule, lift_schedule

FrameCallback = Callable[[TrialWorld], None]


def run_lift(
    world: TrialWorld,
    grasp_object: np.ndarray,
    on_tick: FrameCallback | None = None,
    *,
    criteria: LiftCriteria | None = None,
) -> LiftResult:
    """Run the lift trial of the grasp ``grasp_object`` (pose7 in the object frame).

    ``on_tick`` is called after every control tick (for rendering); it must not change state.
    ``criteria``: judge by these instead of ``world.config.lift`` (a perturbed grasp is judged
    as executed, :func:`graspsim.sim.perturb.executed_criteria`: a deep overlap alone refuses
    it, the approach may shove the object).
    """
    world.set_state(world.start_state)  # the primary model, at the settled start
    m, d = world.model, world.data
    config = world.config.trial
    criteria = world.config.lift if criteria is None else criteria
    grasp_world = object_to_world(world, normalize_pose7(grasp_object))
    if world.collision_world().open_gripper_collides(grasp_world, criteria.collision_depth_m):
        metrics = LiftMetrics(collision=True)
        return LiftResult(judge_lift(metrics, criteria), metrics, grasp_world)

    tick_steps = config.control_period_steps
    schedule = lift_schedule(grasp_world[:3, 2], tick_steps * m.opt.timestep, config, world.gripper)
    mount_targets, finger_targets = schedule.arrays()
    world.set_state(world.start_state)
    world.place_gripper(grasp_world)
    d.qpos[world.mount_qpos] = mount_targets[0]
    d.qpos[world.finger_qpos] = world.gripper.open_ctrl
    d.ctrl[world.mount_actuators] = mount_targets[0]
    d.ctrl[world.finger_actuators] = world.gripper.open_ctrl
    mujoco.mj_forward(m, d)

    monitor = LiftMonitor(
        world, schedule, contact_every=config.contact_check_ticks, criteria=criteria
    )
    stopped = False
    for tick in range(len(schedule)):
        if monitor.before_tick(tick):
            stopped = True
            break
        d.ctrl[world.mount_actuators] = mount_targets[tick]
        d.ctrl[world.finger_actuators] = finger_targets[tick]
        mujoco.mj_step(m, d, nstep=tick_steps)
        monitor.after_tick(tick)
        if on_tick is not None:
            on_tick(world)
    metrics = monitor.finish(tick_steps, stopped=stopped)
    return judged_lift(world, metrics, mount_targets[-1], grasp_world, schedule, criteria)


def judged_lift(
    world: ObjectWorld,
    metrics: LiftMetrics,
    mount_target: np.ndarray,
    grasp_world: np.ndarray,
    schedule: Schedule | None = None,
    criteria: LiftCriteria | None = None,
) -> LiftResult:
    """Judge a finished lift by its ``metrics`` (by ``criteria``, default the world's config);
    if the object is held, keep the lifted snapshot (state, last mount target, time) that the
    actions start from."""
    verdict = judge_lift(metrics, world.config.lift if criteria is None else criteria)
    held = verdict.reason in HELD_REASONS
    return LiftResult(
        verdict,
        metrics,
        grasp_world,
        held=held,
        lifted_state=world.get_state() if held else None,
        lifted_mount_target=np.asarray(mount_target, dtype=float).copy() if held else None,
        lifted_time_s=float(world.data.time),
        schedule=schedule,
    )
