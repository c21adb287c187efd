"""``graspsim execute``: the TIAGo grasps an object and carries out an action with it.

The paper's application phase, in physics: grasp candidates, best first
(:mod:`graspsim.plan.choose`), go to the arm planner (:mod:`graspsim.plan.planner`: mink IK,
the action's feasibility, OMPL RRTConnect); a candidate the arm cannot carry out
(``unreachable``, ``arm_collision``, ``no_path``) or that physics does not confirm (a sampled
grasp whose floating-gripper label is invalid) is passed over for the next, and the first one
that passes is executed (:mod:`graspsim.plan.rollout`) and judged like the floating gripper's
rollouts. An action with variants (pour) is verified in the very motion the arm will carry
out: the floating gripper rolls out each of the arm's feasible variants, as slow as the arm
will, until one is valid, and that one goes first (:func:`_confirmed_variant`); the JSON's
``pour_variant`` names the variant carried out (``turned_mirrored@+90``: that variant of
:mod:`graspsim.sim.actions.pour`, turned 90 degrees about the glass's axis,
:mod:`graspsim.plan.glass_side`), ``action_variants`` the ones the arm could follow.

The result is an :class:`ExecuteReport` (``to_dict``: the JSON of ``graspsim execute --json``:
``success``, ``reason``, ``grasp``, ``attempts``, ``ik_time_s``, ``planning_time_s``,
``path_length_rad`` and the details).
"""

from __future__ import annotations

import functools
import time
from collections import Counter
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from graspsim.assets.grippers import DEFAULT_GRIPPER, GripperSpec
from graspsim.assets.objects import ObjectRecord
from graspsim.config import DEFAULT, Config
from graspsim.errors import InputError
from graspsim.frames import normalize_pose7
from graspsim.plan.choose import (
    Candidate,
    FloatingLabels,
    ranked_candidates,
    reach_order,
    sampled_candidates,
)
from graspsim.plan.errors import PlanningError
from graspsim.plan.planner import ActionVariant, ArmPlanner, GraspPlan, PlannerSettings
from graspsim.plan.rollout import ExecutionResult, run_plan
from graspsim.sampling import rng_for
from graspsim.scene.arm_world import BASE_POSITION, ArmWorld
from graspsim.sim.actions import check_action
from graspsim.sim.results import Verdict

VIDEO_SIZE = (480, 360)


@dataclass(frozen=True)
class CandidateSource:
    """Which grasps the arm tries, and how many: ``poses`` as given, else the vote of
    ``model`` over ``samples`` sampled grasps, else ``samples`` sampled grasps that physics
    confirms; ``keep`` filters them (a scenario's "by its handle"); at most ``max_attempts``."""

    poses: Sequence[np.ndarray] | None = None
    model: Any = None
    samples: int = 192
    keep: Callable[[np.ndarray], bool] | None = None
    max_attempts: int = 96


@dataclass
class ArmScene:
    """The compiled worlds of one object at the table, reusable across executions: the arm's
    and the floating gripper's (which verifies sampled grasps), both with the same hand."""

    world: ArmWorld
    labels: FloatingLabels

    @property
    def gripper(self) -> GripperSpec:
        return self.world.gripper

    @classmethod
    def build(
        cls,
        record: ObjectRecord,
        config: Config = DEFAULT,
        object_yaw_rad: float = 0.0,
        gripper: GripperSpec = DEFAULT_GRIPPER,
    ) -> ArmScene:
        world = ArmWorld.build(record, config, gripper=gripper, object_yaw_rad=object_yaw_rad)
        return cls(world, FloatingLabels(record, config, gripper))


def _rounded(values: np.ndarray, digits: int = 6) -> list[float]:
    return [round(float(v), digits) for v in values]


@dataclass
class Attempt:
    """One candidate the arm tried: what the planner made of it, and physics if it ran."""

    candidate: Candidate
    reason: str | None = None
    detail: str | None = None  # why the planner refused it
    planning: dict[str, float] = field(default_factory=dict)  # PlanningStats.to_dict()
    floating: Verdict | None = None  # the floating gripper's label, for a sampled grasp
    physics_time_s: float | None = None
    # The action's named ways the arm can follow, in the order it tries them (a planned grasp
    # of pour); for a sampled grasp the first is the one the floating gripper confirmed (when
    # ``floating`` is valid: :func:`_confirmed_variant`).
    variants: list[str] | None = None

    def to_dict(self) -> dict[str, Any]:
        entry: dict[str, Any] = {"grasp": _rounded(self.candidate.pose)}
        entry["source"] = self.candidate.source
        if self.candidate.score is not None:
            entry["score"] = self.candidate.score
        if self.reason is not None:
            entry["reason"] = self.reason
        if self.detail is not None:
            entry["detail"] = self.detail
        entry.update(self.planning)
        if self.variants is not None:
            entry["variants"] = self.variants
        if self.floating is not None:
            entry["floating"] = self.floating.to_dict()
        if self.physics_time_s is not None:
            entry["physics_time_s"] = self.physics_time_s
        return entry


@dataclass
class ExecuteReport:
    """What ``graspsim execute`` did: every attempt, and the one carried out in physics."""

    object_name: str
    action: str
    object_yaw_rad: float
    attempts: list[Attempt]
    gripper: str = DEFAULT_GRIPPER.name  # the hand on the wrist flange
    executed: tuple[Attempt, GraspPlan, ExecutionResult] | None = None
    no_opening: bool = False  # a pour of an object with nothing to pour from
    video: str | None = None  # nothing is filmed when no candidate could be carried out

    @property
    def success(self) -> bool:
        return self.executed is not None and self.executed[2].success

    @property
    def reason(self) -> str:
        if self.no_opening:
            return "no_opening"
        if self.executed is not None:
            return self.executed[2].reason
        reasons = Counter(a.reason for a in self.attempts)
        return str(reasons.most_common(1)[0][0]) if reasons else "no_candidates"

    @property
    def grasp(self) -> list[float] | None:
        return None if self.executed is None else _rounded(self.executed[0].candidate.pose)

    @property
    def pour_variant(self) -> str | None:
        """The pour's variant the arm carried out (the last rolled out, where a missed or
        spilled pour was tried again in the next): ``action_variants``' name for it."""
        if self.action != "pour" or self.executed is None:
            return None
        action = self.executed[2].action
        return None if action is None else action.variant

    def total(self, key: str) -> float:
        """A planning time summed over every attempt (``ik_time_s``, ``planning_time_s``...)."""
        return round(sum(a.planning.get(key, 0.0) for a in self.attempts), 4)

    def to_dict(self) -> dict[str, Any]:
        result: dict[str, Any] = {
            "object": self.object_name,
            "action": self.action,
            "object_yaw_rad": round(self.object_yaw_rad, 6),
            "gripper": self.gripper,
            "success": self.success,
            "reason": self.reason,
            "grasp": self.grasp,
            "attempts": len(self.attempts),
            "ik_time_s": self.total("ik_time_s"),
            "action_check_time_s": self.total("action_check_time_s"),
            "planning_time_s": self.total("planning_time_s"),
            "path_length_rad": None,
        }
        if self.executed is not None:
            attempt, plan, execution = self.executed
            result.update(
                source=attempt.candidate.source,
                path_length_rad=round(plan.path.length_rad, 4),
                torso_travel_m=round(plan.path.torso_travel_m, 4),
                path_waypoints=len(plan.path.waypoints),
                transit_s=round(plan.transit.duration_s, 3),
                action_slowed=[v.slowed for v in plan.action_variants],
                action_variants=[v.name for v in plan.action_variants],
                execution=execution.to_dict(),
            )
        result["pour_variant"] = self.pour_variant
        result["attempt_log"] = [a.to_dict() for a in self.attempts]
        result["video"] = self.video
        return result


def _video_recorder(world: ArmWorld):
    from graspsim.render import VideoRecorder, orbit_camera

    camera = orbit_camera(np.array([-0.3, 0.0, 0.92]), 0.6, azimuth=150.0, elevation=-22.0)
    tick_s = world.config.trial.control_period_steps * world.model.opt.timestep
    width, height = VIDEO_SIZE
    # No shadows: the arm's meshes made the shadow pass two thirds of a CPU-rendered frame.
    return VideoRecorder(
        world.model, tick_s, camera, fps=20.0, width=width, height=height, shadows=False
    )


def _candidates(
    source: CandidateSource, scene: ArmScene, action: str, seed: int
) -> list[Candidate]:
    labels = scene.labels
    if source.poses is not None:
        pool = [Candidate(normalize_pose7(p), "given") for p in source.poses]
    elif source.model is not None:
        pool = ranked_candidates(source.model, labels, action, source.samples, seed)
    else:
        sampled = sampled_candidates(labels, source.samples, seed)
        pool = reach_order(sampled, scene.world.start_object_pose_world(), BASE_POSITION[:2])
    if source.keep is not None:
        pool = [c for c in pool if source.keep(c.pose)]
    return pool[: source.max_attempts]


def _confirmed_variant(
    labels: FloatingLabels, pose: np.ndarray, action: str, variants: list[ActionVariant]
) -> tuple[Verdict, list[ActionVariant]]:
    """The first of the arm's feasible ``variants`` whose motion (as slow as the arm's) the
    floating gripper carries out validly, put first, the others after it in their order; its
    verdict (or the last one's, when none is valid: the variants as they were)."""
    verdict = Verdict(False, "no_variant")
    for index, variant in enumerate(variants):
        motion = functools.partial(_floating_motion, variant)
        verdict = labels.confirm(pose, action, motion, (variant.name, variant.slowed)).verdict
        if verdict.valid:
            return verdict, [variant, *variants[:index], *variants[index + 1 :]]
    return verdict, variants


def _floating_motion(variant: ActionVariant, world: Any, lift: Any) -> Any:
    """``variant``'s plan for the floating gripper: slowed as the arm's, played out in full
    (the ``fast`` fidelity's early stop reads the unslowed schedule's ticks)."""
    plan = variant.plan(world, lift)
    return plan if variant.slowed == 1 else replace(plan, decided=None)


def execute(
    record: ObjectRecord,
    action: str,
    *,
    candidates: CandidateSource | None = None,
    seed: int = 0,
    video: str | Path | None = None,
    config: Config = DEFAULT,
    object_yaw_rad: float = 0.0,
    settings: PlannerSettings | None = None,
    scene: ArmScene | None = None,
    gripper: GripperSpec | None = None,
) -> ExecuteReport:
    """Grasp ``record`` with the arm and carry out ``action`` (see the module docstring).

    ``gripper`` is the hand on the wrist flange (default TIAGo's PAL gripper; a ``scene``
    given brings its own, and a different ``gripper`` with it is an :class:`InputError`);
    ``object_yaw_rad`` turns the object at its spot; ``scene`` may be passed in to reuse the
    compiled worlds across calls (experiments); ``settings`` tune the planner.
    """
    check_action(action)
    if scene is not None and gripper is not None and scene.gripper.name != gripper.name:
        raise InputError(f"the scene holds {scene.gripper.name!r}, not {gripper.name!r}")
    hand = scene.gripper if scene is not None else gripper or DEFAULT_GRIPPER
    source = candidates or CandidateSource()
    if action == "pour" and record.opening is None:  # the object's, whatever the grasp
        return ExecuteReport(record.name, action, object_yaw_rad, [], hand.name, no_opening=True)
    scene = scene or ArmScene.build(record, config, object_yaw_rad, hand)
    world = scene.world
    pool = _candidates(source, scene, action, seed)
    planner = ArmPlanner(world, rng_for(seed, record.name, 8), settings)
    recorder = _video_recorder(world) if video is not None else None
    on_tick = None if recorder is None else (lambda w: recorder.on_tick(w.data))
    report = ExecuteReport(record.name, action, object_yaw_rad, [], hand.name)
    try:
        for candidate in pool:
            attempt = Attempt(candidate)
            report.attempts.append(attempt)
            try:
                plan = planner.plan(candidate.pose, action)
            except PlanningError as error:
                attempt.reason, attempt.detail = error.reason, str(error)
                attempt.planning = planner.stats.to_dict()
                continue
            attempt.planning = planner.stats.to_dict()
            named = any(v.name is not None for v in plan.action_variants)
            if candidate.needs_verification:
                if named:  # verify the very motion the arm will carry out
                    attempt.floating, plan.action_variants = _confirmed_variant(
                        scene.labels, candidate.pose, action, plan.action_variants
                    )
                else:
                    attempt.floating = scene.labels.label(candidate.pose, action).verdict(action)
            if named:
                attempt.variants = [str(v.name) for v in plan.action_variants]
            if attempt.floating is not None and not attempt.floating.valid:
                attempt.reason = "not_verified"
                continue
            started = time.perf_counter()
            execution = run_plan(world, planner.ik, plan, action, on_tick)
            attempt.reason = execution.reason
            attempt.physics_time_s = time.perf_counter() - started
            report.executed = (attempt, plan, execution)
            break
        if recorder is not None and report.executed is not None:
            report.video = str(recorder.write(video))
    finally:
        if recorder is not None:
            recorder.close()
    return report


__all__ = ["ArmScene", "Attempt", "CandidateSource", "ExecuteReport", "execute"]
