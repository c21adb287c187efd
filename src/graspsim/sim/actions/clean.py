"""``clean``: the paper's kitchen example, the coke can thrown into the bin.

Motion (from the lifted snapshot): rise until the object's lowest point clears the bin's walls
by ``clean_clearance_m``; travel until the object's centre is over the bin's centre; open the
fingers and wait ``release_wait_s``; withdraw ``withdraw_distance_m`` back along the approach
axis, the way the hand came in (straight up would hook a handle held with a finger beneath it).

Criteria, in order: ``dropped`` (not held on arrival over the bin), ``not_released`` (a pad
still touches the object at the end), ``missed_target`` (the object did not end inside the bin:
its centre within the bin's inner walls and below their top), ``ok``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from graspsim.scene import BIN_CENTER
from graspsim.scene.kitchen import BIN_HALF_SIZE
from graspsim.sim.actions.base import (
    Action,
    ActionPlan,
    HandWorld,
    Trace,
    begin_schedule,
    lowest_point_height,
    rounded,
    travel_time,
    withdraw,
)
from graspsim.sim.results import ActionResult, LiftResult, Metrics, Verdict


@dataclass
class CleanMetrics(Metrics):
    final_position_m: tuple[float, float, float]  # the object's origin at the end, world
    in_bin: bool
    released: bool  # no gripper geometry touches it at the end


def inside_bin(position: np.ndarray) -> bool:
    hx, hy, hz = BIN_HALF_SIZE
    offset = position - BIN_CENTER
    return bool(abs(offset[0]) <= hx and abs(offset[1]) <= hy and 0.0 <= offset[2] <= 2 * hz)


def plan_clean(world: HandWorld, lift: LiftResult) -> ActionPlan:
    settings = world.config.actions
    plan = ActionPlan(begin_schedule(world, lift))
    schedule = plan.schedule
    centre = world.data.xipos[world.object_body].copy()  # centre of mass, world
    rise = max(0.0, 2 * BIN_HALF_SIZE[2] + settings.clean_clearance_m - lowest_point_height(world))
    up = travel_time(rise, settings.move_speed_m_s, settings.min_move_s)
    schedule.move(np.array([0, 0, rise, 0, 0, 0]), up)
    travel = np.zeros(6)
    travel[:2] = BIN_CENTER[:2] - centre[:2]
    across = float(np.linalg.norm(travel[:2]))
    schedule.move(travel, travel_time(across, settings.move_speed_m_s, settings.min_move_s))
    schedule.hold(settings.settle_s)
    plan.mark("release")
    plan.mark("hold_until")
    schedule.hold(settings.release_wait_s, fingers=world.gripper.open_ctrl)
    withdraw(
        schedule, lift, settings.withdraw_distance_m, settings.move_speed_m_s, settings.min_move_s
    )
    return plan


def judge_clean(trace: Trace, plan: ActionPlan, world: HandWorld) -> ActionResult:
    final = np.asarray(trace.object_position[-1])
    metrics = CleanMetrics(
        final_position_m=(rounded(final[0], 4), rounded(final[1], 4), rounded(final[2], 4)),
        in_bin=inside_bin(final),
        released=not trace.touching[-1],
    )
    if not trace.held[trace.at(plan.marks["release"] - 1)]:
        return ActionResult(Verdict(False, "dropped"), metrics)
    if not metrics.released:
        return ActionResult(Verdict(False, "not_released"), metrics)
    if not metrics.in_bin:
        return ActionResult(Verdict(False, "missed_target"), metrics)
    return ActionResult(Verdict(True, "ok"), metrics)


CLEAN = Action("clean", plan_clean, judge_clean)
