"""Bench section ``planning``: the arm's IK and RRTConnect time per attempted grasp.

Sampled grasps of the object are planned for ``clean`` (the coke can into the bin) by the arm
planner, one after another as ``graspsim execute`` tries them, without physics: per attempted
grasp, the IK time (pre-grasp, approach and lift), the time to check the action's motion, and
the planning time (RRTConnect, simplification, dense re-check, timing). A grasp refused by the
reach bound costs microseconds and counts as an attempt like any other, so the medians are
reported over all attempts and over those past the bound; the median with the action's check
added is reported too (the check is neither IK nor planning, but is spent per attempt).

The baseline of the same run: the cost of one collision check (``mj_kinematics`` +
``mj_collision`` of the scene) and of one IK iteration, so a slow machine shows as such.
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np

PLANNED_ACTION = "clean"
DEFAULT_OBJECT = "coke_can"


def run(object_name: str | None = None, *, trials: int = 40, seed: int = 0) -> dict[str, Any]:
    """The figures (module docstring) for the first object of ``object_name`` (a name or a
    comma list; default the coke can); ``trials`` sampled grasps (at most 24)."""
    from graspsim.assets.objects import get_object
    from graspsim.plan.arm import READY
    from graspsim.plan.errors import PlanningError
    from graspsim.plan.goals import grasp_world, pregrasp_world
    from graspsim.plan.planner import ArmPlanner
    from graspsim.sampling import rng_for, sample_grasps
    from graspsim.scene.arm_world import ArmWorld

    record = get_object((object_name or DEFAULT_OBJECT).split(",")[0])
    world = ArmWorld.build(record, contents=False)
    grasps = sample_grasps(record, max(1, min(trials, 24)), seed=seed)
    planner = ArmPlanner(world, rng_for(seed, record.name, 8))
    per_attempt, past_bound, total, ik, check, planning, reasons = [], [], [], [], [], [], {}
    for pose in grasps.poses:
        goal = grasp_world(world.start_object_pose_world(), pose)
        bounded = not planner.ik.within_reach(
            pregrasp_world(goal, world.config.trial.pregrasp_distance_m)
        )
        try:
            planner.plan(pose, PLANNED_ACTION)
            reason = "ok"
        except PlanningError as error:
            reason = error.reason
        stats = planner.stats
        reasons[reason] = reasons.get(reason, 0) + 1
        per_attempt.append(stats.ik_time_s + stats.planning_time_s)
        if not bounded:
            past_bound.append(per_attempt[-1])
        total.append(stats.ik_time_s + stats.action_check_time_s + stats.planning_time_s)
        ik.append(stats.ik_time_s)
        check.append(stats.action_check_time_s)
        if stats.planning_time_s > 0:
            planning.append(stats.planning_time_s)
    checker = planner.checker
    started = time.perf_counter()
    for _ in range(200):
        checker.is_free(READY)
    check_us = (time.perf_counter() - started) / 200 * 1e6
    target = planner.ik.pose(READY)
    started = time.perf_counter()
    for _ in range(100):
        planner.ik.track(target, READY, 0.01)
    iteration_ms = (time.perf_counter() - started) / 100 * 1e3
    ms = lambda values: round(1e3 * float(np.median(values)), 2) if values else None  # noqa: E731
    return {
        "planning_object": record.name,
        "planning_action": PLANNED_ACTION,
        "planning_attempts": len(per_attempt),
        "planning_planned": reasons.get("ok", 0),
        "planning_reasons": reasons,
        "planning_median_ik_plus_rrt_ms_per_attempt": ms(per_attempt),
        "planning_median_ik_plus_rrt_ms_past_reach_bound": ms(past_bound),
        "planning_median_with_action_check_ms_per_attempt": ms(total),
        "planning_median_rrt_ms": ms(planning),
        "planning_median_action_check_ms": ms(check),
        "ik_median_ms": ms(ik),
        "ik_iteration_ms": round(iteration_ms, 3),
        "planning_collision_check_us": round(check_us, 1),
    }
