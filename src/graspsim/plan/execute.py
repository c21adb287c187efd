"""``graspsim execute``: the TIAGo grasps an object and carries out an action with it.

The paper's application phase, in physics: grasp candidates, best first
(:mod:`graspsim.plan.choose`), go to the arm planner (:mod:`graspsim.plan.planner`: mink IK,
the action's feasibility, OMPL RRTConnect); a candidate the arm cannot carry out
(``unreachable``, ``arm_collision``, ``no_path``) or that physics does not confirm (a sampled
grasp whose floating-gripper label is invalid) is passed over for the next, and the first one
that passes is executed (:mod:`graspsim.plan.rollout`) and judged like the floating gripper's
rollouts. The result is a JSON-ready dict with ``success``, ``reason``, ``grasp``,
``attempts``, ``ik_time_s``, ``planning_time_s``, ``path_length_rad`` and the details.
"""

from __future__ import annotations

import time
from collections import Counter
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from graspsim.assets.objects import ObjectRecord, get_object
from graspsim.config import DEFAULT, Config
from graspsim.frames import normalize_pose7
from graspsim.plan.choose import (
    Candidate,
    FloatingLabels,
    load_vote,
    ranked_candidates,
    reach_order,
    sampled_candidates,
)
from graspsim.plan.errors import PlanningError
from graspsim.plan.planner import ArmPlanner, PlannerSettings
from graspsim.plan.rollout import run_plan
from graspsim.sampling import rng_for
from graspsim.scene.arm_world import BASE_POSITION, ArmWorld
from graspsim.sim.actions import check_action

VIDEO_SIZE = (480, 360)


def _video_recorder(world: ArmWorld):
    from graspsim.render import VideoRecorder, orbit_camera

    camera = orbit_camera(np.array([-0.3, 0.0, 0.92]), 0.6, azimuth=150.0, elevation=-22.0)
    tick_s = world.config.trial.control_period_steps * world.model.opt.timestep
    width, height = VIDEO_SIZE
    return VideoRecorder(world.model, tick_s, camera, fps=20.0, width=width, height=height)


def _rounded(values: np.ndarray, digits: int = 6) -> list[float]:
    return [round(float(v), digits) for v in values]


def execute(
    object_name: str | ObjectRecord,
    action: str,
    *,
    model: Any = None,
    model_dir: str | Path | None = None,
    seed: int = 0,
    video: str | Path | None = None,
    config: Config = DEFAULT,
    object_yaw_rad: float = 0.0,
    candidates: Sequence[np.ndarray] | None = None,
    grasp_filter: Callable[[np.ndarray], bool] | None = None,
    samples: int = 192,
    max_attempts: int = 96,
    world: ArmWorld | None = None,
    labels: FloatingLabels | None = None,
    settings: PlannerSettings | None = None,
) -> dict[str, Any]:
    """Grasp ``object_name`` with the arm and carry out ``action``; the JSON-ready result.

    Candidates: ``candidates`` (poses, used as given), else the vote of ``model`` (a trained
    model, or the one in ``model_dir``), else ``samples`` sampled grasps verified by physics;
    ``grasp_filter`` keeps only the poses it accepts (a scenario's "by its handle").
    ``object_yaw_rad`` turns the object at its spot; ``world`` and ``labels`` may be passed in
    to reuse compiled scenes across calls (experiments).
    """
    record = object_name if isinstance(object_name, ObjectRecord) else get_object(object_name)
    check_action(action)
    if action == "pour" and record.opening is None:  # the object's, whatever the grasp
        result = _result(record, action, object_yaw_rad, [], None)
        return {**result, "reason": "no_opening", "video": None}
    if model is None and model_dir is not None:
        model = load_vote(model_dir)  # refused before any physics if unreadable
    labels = labels or FloatingLabels(record, config)
    world = world or ArmWorld.build(record, config, object_yaw_rad=object_yaw_rad)
    if candidates is not None:
        pool = [Candidate(normalize_pose7(p), "given") for p in candidates]
    elif model is not None:
        pool = ranked_candidates(model, labels, action, samples, seed)
    else:
        sampled = sampled_candidates(labels, samples, seed)
        pool = reach_order(sampled, world.start_object_pose_world(), BASE_POSITION[:2])
    if grasp_filter is not None:
        pool = [c for c in pool if grasp_filter(c.pose)]
    planner = ArmPlanner(world, rng_for(seed, record.name, 8), settings)
    recorder = _video_recorder(world) if video is not None else None
    on_tick = None if recorder is None else (lambda w: recorder.on_tick(w.data))
    log: list[dict[str, Any]] = []
    executed = None
    try:
        for candidate in pool[:max_attempts]:
            entry: dict[str, Any] = {"grasp": _rounded(candidate.pose), "source": candidate.source}
            if candidate.score is not None:
                entry["score"] = candidate.score
            log.append(entry)
            try:
                plan = planner.plan(candidate.pose, action)
            except PlanningError as error:
                entry.update(reason=error.reason, detail=str(error), **planner.stats.to_dict())
                continue
            entry.update(planner.stats.to_dict())
            if candidate.needs_verification:
                floating = labels.label(candidate.pose, action)
                entry["floating"] = floating.to_dict()
                if not floating.valid:
                    entry["reason"] = "not_verified"
                    continue
            started = time.perf_counter()
            execution = run_plan(world, planner.ik, plan, action, on_tick)
            entry.update(reason=execution.reason, physics_time_s=time.perf_counter() - started)
            executed = (candidate, plan, execution)
            break
        written = None
        if recorder is not None and executed is not None:
            written = str(recorder.write(video))
    finally:
        if recorder is not None:
            recorder.close()
    result = _result(record, action, object_yaw_rad, log, executed)
    result["video"] = written  # nothing is filmed when no candidate could be carried out
    return result


def _result(
    record: ObjectRecord, action: str, yaw: float, log: list[dict[str, Any]], executed
) -> dict[str, Any]:
    total = lambda key: round(sum(e.get(key, 0.0) for e in log), 4)  # noqa: E731
    result: dict[str, Any] = {
        "object": record.name,
        "action": action,
        "object_yaw_rad": round(yaw, 6),
        "success": False,
        "reason": None,
        "grasp": None,
        "attempts": len(log),
        "ik_time_s": total("ik_time_s"),
        "action_check_time_s": total("action_check_time_s"),
        "planning_time_s": total("planning_time_s"),
        "path_length_rad": None,
    }
    if executed is None:
        reasons = Counter(e["reason"] for e in log)
        result["reason"] = reasons.most_common(1)[0][0] if reasons else "no_candidates"
    else:
        candidate, plan, execution = executed
        result.update(
            success=execution.success,
            reason=execution.reason,
            grasp=_rounded(candidate.pose),
            source=candidate.source,
            path_length_rad=round(plan.path.length_rad, 4),
            torso_travel_m=round(plan.path.torso_travel_m, 4),
            path_waypoints=len(plan.path.waypoints),
            transit_s=round(plan.transit.duration_s, 3),
            action_slowed=[v.slowed for v in plan.action_variants],
            execution=execution.to_dict(),
        )
    result["attempt_log"] = log
    return result


__all__ = ["execute"]
