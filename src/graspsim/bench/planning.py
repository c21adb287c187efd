"""Bench section ``planning``: the arm's IK and RRTConnect time per attempted grasp.

Sampled grasps of the object are planned for ``clean`` (the coke can into the bin) by the arm
planner, one after another as ``graspsim execute`` tries them, without physics: per attempted
grasp, the IK time (pre-grasp, approach and lift), the time to check the action's motion, and
the planning time (RRTConnect, simplification, dense re-check, timing). Times are process (CPU)
time, as the labelling section's: on a shared machine a busy neighbour stretches wall time
(``planning_wall_over_cpu`` says by how much: 1.0 on a quiet machine), not the work.

The sample is fixed: the same :data:`GRASPS` = 24 grasps (seed 0) in the full and the quick
run, whatever ``--trials`` (which, given, caps it), so the figure is comparable between runs
and machines. Most sampled grasps cannot be carried out, whatever the machine: some are
refused by the reach bound in microseconds (approached from the far side), some have no IK
solution within the joint limits, some give a grasp whose action the arm cannot follow. So
the reachable share is reported apart from the times (``planning_reachable_share``,
``planning_refused_by_reach_bound``), and the medians over all attempts (what ``execute``
pays per candidate), over those past the reach bound, and over the planned ones.

The work per attempt does not depend on the machine: the QP solves (each one iteration of
mink: the IK's starts, the tracked approach and lift, the action's check) and the collision
checks (the same, and RRTConnect with its dense re-checks), whose medians past the reach
bound are reported (``planning_median_qp_solves_past_reach_bound``,
``planning_median_collision_checks_past_reach_bound``). The time is that work at this
machine's unit costs, the baselines of the same run, measured between the attempts (under the
load they ran under): one collision check (``mj_kinematics`` + ``mj_collision`` of the scene at
the ready pose) and one IK iteration, so a slow machine shows as such;
``planning_attempt_in_ik_iterations`` is the median attempt past the reach bound in units of
one IK iteration of the same run (the figure to compare between machines).
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np

from graspsim.bench.progress import Report

PLANNED_ACTION = "clean"
DEFAULT_OBJECT = "coke_can"
GRASPS = 24  # the sample, full and quick run alike (``trials``, given, caps it)


def _per_call(call, count: int) -> float:
    """Process seconds of one ``call()``, the mean of ``count`` calls."""
    started = time.process_time()
    for _ in range(count):
        call()
    return (time.process_time() - started) / count


def run(
    object_name: str | None = None,
    *,
    trials: int | None = None,
    seed: int = 0,
    quick: bool = False,
    report: Report | None = None,
) -> dict[str, Any]:
    """The figures (module docstring) for the first object of ``object_name`` (a name or a
    comma list; default the coke can); ``min(trials, 24)`` sampled grasps (24 if None)."""
    from graspsim.assets.objects import get_object
    from graspsim.plan.arm import READY
    from graspsim.plan.errors import PlanningError
    from graspsim.plan.goals import grasp_world, pregrasp_world
    from graspsim.plan.planner import ArmPlanner
    from graspsim.sampling import rng_for, sample_grasps
    from graspsim.scene.arm_world import ArmWorld

    report = report or (lambda done, total, what: None)
    record = get_object((object_name or DEFAULT_OBJECT).split(",")[0])
    world = ArmWorld.build(record, contents=False)
    count = GRASPS if trials is None else max(1, min(trials, GRASPS))
    grasps = sample_grasps(record, count, seed=seed)
    planner = ArmPlanner(world, rng_for(seed, record.name, 8))
    per_attempt, past_bound, planned, total, ik, check, planning = [], [], [], [], [], [], []
    reasons: dict[str, int] = {}
    bounded = 0
    iterations, checks = [], []
    checker = planner.checker
    target = planner.ik.pose(READY)
    check_costs, iteration_costs = [], []
    wall = cpu = 0.0
    steps = len(grasps) + 1
    for index, pose in enumerate(grasps.poses):
        goal = grasp_world(world.start_object_pose_world(), pose)
        steps_before, checks_before = planner.ik.steps, planner.checker.checks
        refused = not planner.ik.within_reach(
            pregrasp_world(goal, world.config.trial.pregrasp_distance_m)
        )
        try:
            planner.plan(pose, PLANNED_ACTION)
            reason = "ok"
        except PlanningError as error:
            reason = error.reason
        stats = planner.stats
        reasons[reason] = reasons.get(reason, 0) + 1
        per_attempt.append(stats.ik_cpu_s + stats.planning_cpu_s)
        bounded += refused
        if not refused:
            past_bound.append(per_attempt[-1])
            iterations.append(planner.ik.steps - steps_before)
            checks.append(planner.checker.checks - checks_before)
        if reason == "ok":
            planned.append(per_attempt[-1])
        total.append(per_attempt[-1] + stats.action_check_cpu_s)
        ik.append(stats.ik_cpu_s)
        check.append(stats.action_check_cpu_s)
        if stats.planning_cpu_s > 0:
            planning.append(stats.planning_cpu_s)
        wall += stats.ik_time_s + stats.action_check_time_s + stats.planning_time_s
        cpu += total[-1]
        # the baselines, between the attempts: under the load the attempts ran under
        check_costs.append(_per_call(lambda: checker.is_free(READY), 20))
        iteration_costs.append(_per_call(lambda: planner.ik.track(target, READY, 0.01), 10))
        report(index + 1, steps, f"grasp {index + 1}/{len(grasps)}: {reason}")
    check_s, iteration_s = float(np.median(check_costs)), float(np.median(iteration_costs))
    report(steps, steps, "baselines: one collision check, one IK iteration")
    ms = lambda values: round(1e3 * float(np.median(values)), 2) if values else None  # noqa: E731
    median = lambda values: float(np.median(values)) if values else None  # noqa: E731
    attempts = len(per_attempt)
    return {
        "planning_object": record.name,
        "planning_action": PLANNED_ACTION,
        "planning_attempts": attempts,
        "planning_planned": reasons.get("ok", 0),
        "planning_reasons": reasons,
        "planning_reachable_share": round(reasons.get("ok", 0) / attempts, 3) if attempts else None,
        "planning_refused_by_reach_bound": bounded,
        "planning_median_ik_plus_rrt_ms_per_attempt": ms(per_attempt),
        "planning_median_ik_plus_rrt_ms_past_reach_bound": ms(past_bound),
        "planning_median_ik_plus_rrt_ms_planned": ms(planned),
        "planning_median_with_action_check_ms_per_attempt": ms(total),
        "planning_median_rrt_ms": ms(planning),
        "planning_median_action_check_ms": ms(check),
        "ik_median_ms": ms(ik),
        "ik_iteration_ms": round(iteration_s * 1e3, 3),
        "planning_collision_check_us": round(check_s * 1e6, 1),
        "planning_attempt_in_ik_iterations": (
            round(float(np.median(past_bound)) / iteration_s) if past_bound else None
        ),
        "planning_median_qp_solves_past_reach_bound": median(iterations),
        "planning_median_collision_checks_past_reach_bound": median(checks),
        "planning_wall_over_cpu": round(wall / cpu, 2) if cpu > 0 else None,
    }
