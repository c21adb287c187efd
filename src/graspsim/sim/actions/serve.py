"""``serve``: carry the filled object 30 cm across and 10 cm up, set it down upright, let go.

Motion (from the lifted snapshot): rise ``serve_rise_m`` while travelling ``serve_offset_m``
(world x, y) over ``serve_carry_s``; descend until the lowest point is 1 mm above the table;
open the fingers; withdraw ``withdraw_distance_m`` back along the approach axis.

The target spot is the object's starting spot on the table plus ``serve_offset_m``.

Criteria, in order: ``dropped`` (not held when the carry ends), ``spilled`` (more than
``serve_max_spilled`` particles outside the object's bounding box at any tick before the
release that were inside when the serve began: a lift's tugs may splash some out first),
``toppled`` (final tilt above ``serve_max_tilt_deg``), ``missed_target`` (final
horizontal distance to the spot above ``serve_max_target_error_m``), ``dragged`` (the withdrawing
hand moved the object more than ``serve_max_drag_m``), ``ok``.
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
    lowest_point_height,
    rounded,
    travel_time,
    withdraw,
)
from graspsim.sim.results import ActionResult, LiftResult, Metrics, Verdict


@dataclass
class ServeMetrics(Metrics):
    particles: int  # simulated in the carry
    particles_spilled: int  # left the object before the release (not counting the lift's)
    target_error_m: float  # horizontal distance from the spot at the end
    tilt_deg: float  # from upright at the end
    drag_m: float  # how far the withdrawing hand moved it


def plan_serve(world: HandWorld, lift: LiftResult) -> ActionPlan:
    settings = world.config.actions
    start_spot = world.start_object_pose_world()[:3, 3]
    plan = ActionPlan(begin_schedule(world, lift), decided=_spilled)
    plan.info["target_xy"] = start_spot[:2] + np.asarray(settings.serve_offset_m)
    plan.mark("contents_on")
    schedule = plan.schedule
    carry = np.zeros(6)
    carry[:2] = settings.serve_offset_m
    carry[2] = settings.serve_rise_m
    schedule.move(carry, settings.serve_carry_s)
    # Spills come from the carry's accelerations; where the fidelity keeps contents apart
    # (fast), they ride along no further (docs/benchmarks.md: how often labels still agree).
    plan.mark("contents_off")
    descend = lowest_point_height(world) + settings.serve_rise_m - settings.serve_set_down_gap_m
    down = travel_time(descend, settings.set_down_speed_m_s, settings.min_move_s)
    schedule.move(np.array([0, 0, -descend, 0, 0, 0]), down)
    schedule.hold(settings.settle_s)
    plan.mark("release")
    plan.mark("hold_until")
    schedule.hold(settings.serve_release_s, fingers=world.gripper.open_ctrl)
    plan.mark("withdraw")
    withdraw(
        schedule,
        lift,
        settings.withdraw_distance_m,
        settings.serve_withdraw_speed_m_s,
        settings.min_move_s,
    )
    schedule.hold(settings.settle_s)
    return plan


def _spilled(world: HandWorld, trace: Trace, tick: int) -> bool:
    """Decided: more particles left the object than may before the release."""
    spilled = trace.particles_out[-1] - trace.out_at_start
    return spilled > world.config.actions.serve_max_spilled


def judge_serve(trace: Trace, plan: ActionPlan, world: HandWorld) -> ActionResult:
    settings = world.config.actions
    release, withdraw_start = plan.marks["release"], plan.marks["withdraw"]
    objects = np.asarray(trace.object_position)
    spilled = (
        int(np.max(trace.particles_out[:release])) - trace.out_at_start if trace.n_particles else 0
    )
    drag = float(np.linalg.norm(objects[-1] - objects[trace.at(withdraw_start - 1)]))
    metrics = ServeMetrics(
        particles=trace.n_particles,
        particles_spilled=spilled,
        target_error_m=rounded(float(np.linalg.norm(objects[-1][:2] - plan.info["target_xy"]))),
        tilt_deg=rounded(float(trace.tilt_deg()[-1]), 2),
        drag_m=rounded(drag),
    )
    if not trace.held[trace.at(release - 1)]:
        return ActionResult(Verdict(False, "dropped"), metrics)
    if spilled > settings.serve_max_spilled:
        return ActionResult(Verdict(False, "spilled"), metrics)
    if metrics.tilt_deg > settings.serve_max_tilt_deg:
        return ActionResult(Verdict(False, "toppled"), metrics)
    if metrics.target_error_m > settings.serve_max_target_error_m:
        return ActionResult(Verdict(False, "missed_target"), metrics)
    if drag > settings.serve_max_drag_m:
        return ActionResult(Verdict(False, "dragged"), metrics)
    return ActionResult(Verdict(True, "ok"), metrics)


SERVE = Action("serve", plan_serve, judge_serve)
