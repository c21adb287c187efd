"""``push`` and ``pull``: slide the object 15 cm over the table while holding it.

Motion (from the lifted snapshot): set the object back down (descend by the height of its lowest
point above the table, plus ``slide_press_m`` so that it stays in contact), then move the hand
``slide_distance_m`` horizontally along ``+d`` (push: the object ahead of the hand, away from the
wrist) or ``-d`` (pull: drawn behind the hand, towards the wrist), and hold.

The direction ``d`` is the horizontal part of the grasp's approach axis (+z of the grasp frame,
the way from the wrist through the palm to the fingertips), normalised. For an approach within
``vertical_approach_deg`` of vertical (top-down grasps) that part is too short to mean anything,
and ``d = +x``: away from the robot, which stands at the table's -x side.

Criteria, in order: ``dropped`` (the pads no longer hold it at the end), ``collision`` (any
gripper geometry touched the table), ``slipped`` (horizontal tracking error between object and
hand above ``max_tracking_error_m`` at any tick), ``toppled`` (it turned more than
``max_tilt_deg`` away from how it stood when the slide began: a bowl held tilted in a rim pinch
is not toppled, one that tips over while sliding is), ``lifted_off`` (a point of it over the
table top and within ``table_contact_tolerance_m`` of it, ``rests_on_table``, in fewer than
``min_table_contact_fraction`` of the sliding ticks; a held object chatters by tenths of a
millimetre as it slides, so contact is read as height, not as an instantaneous contact; one
pulled off the table's edge is not on it), ``collision`` (something stopped the motion:
the object travelled less than ``min_travel_fraction`` of the distance, e.g. the hand ran into
the bin), ``ok``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from graspsim.sim.actions.base import (
    Action,
    ActionPlan,
    HandWorld,
    Trace,
    begin_schedule,
    horizontal_direction,
    lowest_point_height,
    rounded,
    travel_time,
)
from graspsim.sim.results import ActionResult, LiftResult, Metrics, Verdict

AWAY_FROM_ROBOT = np.array([1.0, 0.0, 0.0])


@dataclass
class SlideMetrics(Metrics):
    direction: tuple[float, float, float]  # of the hand's slide, world (unit)
    object_travel_m: float  # horizontal, from where the slide began
    tracking_error_m: float  # most horizontal lag of the object behind the hand
    tilt_deg: float  # most turn from how it stood when the slide began
    table_contact_fraction: float  # of the sliding ticks with its lowest point on the table
    gripper_table_contacts: int


def slide_direction(lift: LiftResult, sign: float, min_norm: float) -> np.ndarray:
    return sign * horizontal_direction(lift.grasp_world[:3, 2], AWAY_FROM_ROBOT, min_norm)


def plan_slide(world: HandWorld, lift: LiftResult, sign: float) -> ActionPlan:
    """``sign = +1`` pushes, ``-1`` pulls."""
    settings = world.config.actions
    plan = ActionPlan(begin_schedule(world, lift))
    schedule = plan.schedule
    min_norm = float(np.sin(np.radians(settings.vertical_approach_deg)))
    direction = slide_direction(lift, sign, min_norm)
    plan.info["direction"] = direction
    descend = lowest_point_height(world) + settings.slide_press_m
    down = travel_time(descend, settings.set_down_speed_m_s, settings.min_move_s)
    schedule.move(np.array([0, 0, -descend, 0, 0, 0]), down)
    schedule.hold(settings.settle_s)
    plan.mark("slide")
    move = np.zeros(6)
    move[:3] = direction * settings.slide_distance_m
    schedule.move(move, settings.slide_duration_s)
    schedule.hold(settings.settle_s)
    return plan


def judge_slide(trace: Trace, plan: ActionPlan, world: HandWorld) -> ActionResult:
    settings = world.config.actions
    first = trace.at(plan.marks["slide"] - 1)  # the row after the tick before the slide
    objects = np.asarray(trace.object_position)[first:]
    hands = np.asarray(trace.grasp_position)[first:]
    error = np.linalg.norm(((objects - objects[0]) - (hands - hands[0]))[:, :2], axis=1)
    on_table = np.asarray(trace.object_on_table)[first:]
    ups = np.asarray(trace.object_up)[first:]
    table_hits = int(np.max(trace.gripper_table))
    direction = plan.info["direction"]
    metrics = SlideMetrics(
        direction=(rounded(direction[0], 4), rounded(direction[1], 4), rounded(direction[2], 4)),
        object_travel_m=rounded(float(np.linalg.norm((objects[-1] - objects[0])[:2]))),
        tracking_error_m=rounded(float(error.max())),
        tilt_deg=rounded(float(np.degrees(np.arccos(np.clip(ups @ ups[0], -1, 1))).max()), 2),
        table_contact_fraction=rounded(float(on_table.mean()), 3),
        gripper_table_contacts=table_hits,
    )
    if not trace.held[-1]:
        return ActionResult(Verdict(False, "dropped"), metrics)
    if table_hits > 0:
        return ActionResult(Verdict(False, "collision"), metrics)
    if metrics.tracking_error_m > settings.max_tracking_error_m:
        return ActionResult(Verdict(False, "slipped"), metrics)
    if metrics.tilt_deg > settings.max_tilt_deg:
        return ActionResult(Verdict(False, "toppled"), metrics)
    if metrics.table_contact_fraction < settings.min_table_contact_fraction:
        return ActionResult(Verdict(False, "lifted_off"), metrics)
    if metrics.object_travel_m < settings.min_travel_fraction * settings.slide_distance_m:
        return ActionResult(Verdict(False, "collision"), metrics)  # something stopped the hand
    return ActionResult(Verdict(True, "ok"), metrics)


def plan_push(world: HandWorld, lift: LiftResult) -> ActionPlan:
    return plan_slide(world, lift, +1.0)


def plan_pull(world: HandWorld, lift: LiftResult) -> ActionPlan:
    return plan_slide(world, lift, -1.0)


PUSH = Action("push", plan_push, judge_slide)
PULL = Action("pull", plan_pull, judge_slide)
