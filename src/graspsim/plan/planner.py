"""Everything the arm decides before physics runs: goals, IK, the path, the action's feasibility.

For one grasp (pose7, object frame) and one action, :meth:`ArmPlanner.plan`

1. composes the goals, ``T_world_grasp = T_world_object @ T_object_grasp`` and the pre-grasp
   ``pregrasp_distance_m`` back along the approach (:mod:`graspsim.plan.goals`);
2. solves the pre-grasp with mink (:class:`~graspsim.plan.ik.ArmIK`, seeded random restarts),
   the object an obstacle like everything else;
3. follows the lift trial's own schedule (approach, close, lift ``lift_height_m``, hold; the
   tugs of the floating-gripper validation are left out) by differential IK from there
   (:mod:`graspsim.plan.track`), so the grasp configuration is where the straight approach
   ends. The approach must end within the IK tolerances, free of contact but for the pads'
   with the object; the lift must end within them too;
4. checks that the arm can carry out the action: the action's planner runs on the *predicted*
   lifted state (the object moved rigidly with the hand, the fingers at the grasp's width),
   and its schedule is followed by the same tracker; the hand may lag no more than
   ``lag_tolerance_m`` behind any target while it moves (an arm pressed against a joint limit
   falls decimetres behind), must have caught up within ``settled_tolerance_m`` by the end of
   every hold (a pull that leaves the hand 1 cm above the table lifts the object off it), and
   no torso or arm link may touch anything on the way. Where the arm
   cannot keep up, the schedule is slowed down by 2, then 3
   (:func:`~graspsim.plan.retime.stretch`: the same path, slower); the first speed that passes
   is kept; a ``pour`` is always carried out at the slowest (``unhurried``). For ``pour``, each
   of its variants (two tilt axes, two senses each) from each side of the glass (the same pour
   turned about the glass's axis, :mod:`graspsim.plan.glass_side`), 16 in all, is checked in
   the floating gripper's order (those that tip furthest with the hand out of the stream
   first), until ``max_action_variants`` are found the arm can follow; they are kept in that
   order (the executor puts first the one the floating gripper confirms);
5. plans the transit from the ready pose to the pre-grasp with RRTConnect
   (:mod:`graspsim.plan.rrt`) and times it within the velocity limits
   (:mod:`graspsim.plan.trajectory`).

If step 3 or 4 fails, the next pre-grasp solution (the next restart) is tried, up to
``max_solutions`` of them (an action the arm cannot follow from three arm postures rarely
becomes followable from a fourth, and each try costs a full kinematic rollout). The first failure
that ends the search is raised as a :class:`~graspsim.plan.errors.PlanningError` whose reason
the result reports: ``unreachable`` (no IK solution, or the motion cannot be followed),
``arm_collision`` (every solution touches something), ``no_path`` (RRTConnect failed).

Times: ``ik_time_s`` covers steps 2 and 3 (the goal configurations), ``action_check_time_s``
step 4 (following the action's motion kinematically), ``planning_time_s`` step 5: wall time
(``perf_counter``), what a caller waits; the same three as process (CPU) time, ``*_cpu_s``,
which a busy neighbour on a shared machine does not stretch (``graspsim bench`` reports those).
"""

from __future__ import annotations

import functools
import time
from collections.abc import Callable
from dataclasses import dataclass, field

import mujoco
import numpy as np

from graspsim.frames import invert_transform, matrix_to_pose7, quat_xyzw_to_wxyz
from graspsim.plan.arm import ArmGroup, ready_configuration
from graspsim.plan.collision import CollisionChecker
from graspsim.plan.errors import ArmCollision, PlanningError, Unreachable
from graspsim.plan.glass_side import QUARTERS, plan_pour_from, turn_name
from graspsim.plan.goals import grasp_world, pregrasp_world
from graspsim.plan.ik import ArmIK, IKSettings
from graspsim.plan.retime import stretch
from graspsim.plan.rrt import JointPath, RRTSettings, plan_path
from graspsim.plan.track import TrackedSchedule, hold_ends, track_schedule
from graspsim.plan.trajectory import Trajectory, time_parameterize
from graspsim.sampling.width import closing_width
from graspsim.scene.arm_world import ArmWorld
from graspsim.sim.actions import ACTIONS
from graspsim.sim.actions.base import ActionPlan
from graspsim.sim.actions.pour import VARIANTS as POUR_VARIANTS
from graspsim.sim.results import LiftMetrics, LiftResult, Verdict
from graspsim.sim.schedule import Schedule, lift_schedule

ActionPlanner = Callable[..., ActionPlan]


@dataclass(frozen=True)
class ActionVariant:
    """One way of carrying out the action: its planner, slowed down by ``slowed``; ``name``
    says which of the action's ways it is (pour: :func:`action_planners`), None for an action
    with one way only."""

    planner: ActionPlanner
    slowed: int = 1
    name: str | None = None

    def plan(self, world: ArmWorld, lift: LiftResult) -> ActionPlan:
        return stretch(self.planner(world, lift), self.slowed)


@dataclass(frozen=True)
class PlannerSettings:
    ik: IKSettings = field(default_factory=IKSettings)
    rrt: RRTSettings = field(default_factory=RRTSettings)
    final_tolerance_m: float = 0.005  # where a tracked motion must end
    final_tolerance_deg: float = 3.0
    lag_tolerance_m: float = 0.01  # worst lag behind an action's targets: slower if more
    settled_tolerance_m: float = 0.003  # the lag left at the end of a hold of hold_s or more
    hold_s: float = 0.2
    check_stride: int = 4  # the action's feasibility check follows every 4th tick
    lift_stride: int = 5  # approach and lift solved every 5th tick, interpolated between
    slow_factors: tuple[int, ...] = (1, 2, 3)  # the action's speeds tried, fastest first
    # Actions the arm carries out at the slowest of those speeds, whatever it could follow: a
    # can's contents drain off its lid with time (measured over seeds 0-9: the arm's pours at
    # 1x ended missed_target 4 of 5, at 3x ok 8 of 8), as a person pours a can slowly.
    unhurried: tuple[str, ...] = ("pour",)
    recent_seeds: int = 3  # IK seeds kept from the grasps planned before
    # The approach and lift near the table: checked every 0.002 rad, arm links kept 2 mm off
    # (a link a metre out moves 2 mm between checks), slow enough for the servos to hold it.
    approach_step_rad: float = 0.002
    approach_clearance_m: float = 0.002
    max_solutions: int = 3  # pre-grasp solutions tried per grasp
    max_action_variants: int = 3  # the action's variants kept (checked in order until this many)


def action_planners(action: str) -> list[tuple[str | None, ActionPlanner]]:
    """The action's planners, each with its name (None for an action with one way only), in
    the order the arm tries them among equals. Pour: each of its variants
    (:data:`~graspsim.sim.actions.pour.VARIANTS`) from each side of the glass
    (:mod:`graspsim.plan.glass_side`: as planned, then turned -90, +90 and 180 degrees about
    the glass's axis), named ``variant`` or ``variant@turn`` (``turned_mirrored@-90``). The
    lift alone: none."""
    if action == "lift":
        return []
    if action == "pour":
        return [
            (name + turn_name(q), functools.partial(plan_pour_from, variant=v, quarter=q))
            for q in QUARTERS
            for v, name in enumerate(POUR_VARIANTS)
        ]
    return [(None, ACTIONS[action].plan)]


@dataclass
class PlanningStats:
    """Time spent on one attempted grasp, whether or not it was planned (seconds): wall time,
    and the same as process time (``*_cpu_s``)."""

    ik_time_s: float = 0.0
    action_check_time_s: float = 0.0
    planning_time_s: float = 0.0
    ik_cpu_s: float = 0.0
    action_check_cpu_s: float = 0.0
    planning_cpu_s: float = 0.0

    def to_dict(self) -> dict[str, float]:
        return {
            "ik_time_s": round(self.ik_time_s, 4),
            "action_check_time_s": round(self.action_check_time_s, 4),
            "planning_time_s": round(self.planning_time_s, 4),
        }


@dataclass
class GraspPlan:
    """A grasp the arm can carry out, and everything physics needs to carry it out."""

    grasp: np.ndarray  # pose7, object frame
    grasp_world: np.ndarray  # 4x4
    q_pre: np.ndarray
    q_grasp: np.ndarray
    path: JointPath
    transit: Trajectory
    lift_schedule: Schedule  # hand targets: approach, close, lift, hold
    lift_joints: TrackedSchedule  # the arm's joint targets for them
    action_variants: list[ActionVariant]
    stats: PlanningStats


def arm_lift_schedule(grasp: np.ndarray, world: ArmWorld) -> Schedule:
    """The lift trial's schedule (approach, settle, close, lift, hold) without its tugs."""
    config = world.config.trial
    tick_s = config.control_period_steps * world.model.opt.timestep
    full = lift_schedule(grasp[:3, 2], tick_s, config, world.gripper)
    end = full.phases["shake"]
    schedule = Schedule(tick_s=tick_s, mount=full.mount[:end], fingers=full.fingers[:end])
    schedule.phases = {k: v for k, v in full.phases.items() if v < end}
    return schedule


class ArmPlanner:
    """Plans grasps of one arm world (see the module docstring)."""

    def __init__(
        self, world: ArmWorld, rng: np.random.Generator, settings: PlannerSettings | None = None
    ) -> None:
        self.world = world
        self.rng = rng
        self.settings = settings or PlannerSettings()
        self.ik = ArmIK(world.kinematic_model, self.settings.ik, world.gripper)
        self.checker = CollisionChecker(world)
        self.group = ArmGroup.of(world.model)
        self.start_q = ready_configuration(world)  # the hand's ready pose
        self.stats = PlanningStats()
        self.recent: list[np.ndarray] = []  # pre-grasps of the last grasps planned: seeds

    # ------------------------------------------------------------------ steps

    def _within(self, error: tuple[float, float]) -> bool:
        s = self.settings
        return error[0] <= s.final_tolerance_m and error[1] <= s.final_tolerance_deg

    def _follow_lift(
        self, grasp: np.ndarray, schedule: Schedule, q_pre: np.ndarray
    ) -> TrackedSchedule:
        """Joint targets of the approach, close and lift from ``q_pre``; PlanningError if they
        miss the grasp or touch anything but the object with the pads."""
        close = schedule.phases["close"]
        stride = self.settings.lift_stride
        tracked = track_schedule(self.ik, schedule, grasp, q_pre, stride=stride, also=(close - 1,))
        if not self._within(tracked.error_at(close - 1)) or not self._within(tracked.final_error):
            raise Unreachable("the straight approach or the lift cannot be followed")
        s = self.settings
        path = np.vstack([q_pre, tracked.joints[tracked.solved]])
        for a, b in zip(path[:-1], path[1:], strict=True):
            free = self.checker.segment_is_free(
                a, b, s.approach_step_rad, allow_pads=True, arm_clearance_m=s.approach_clearance_m
            )
            if not free:
                raise ArmCollision("the approach or the lift touches the scene")
        return tracked

    def _predicted_lift(
        self, grasp: np.ndarray, pose7: np.ndarray, schedule: Schedule, q_lifted: np.ndarray
    ) -> LiftResult:
        """Put the world's data in the state the lift should end in (kinematics only)."""
        world, d = self.world, self.world.data
        world.set_state(world.start_state)
        lifted_target = schedule.mount[-1]
        lifted = grasp.copy()
        lifted[:3, 3] += lifted_target[:3]
        object_world = lifted @ invert_transform(grasp) @ world.start_object_pose_world()
        self.group.put(d, q_lifted)
        width, _ = closing_width(
            world.record.mesh, pose7, world.gripper.max_opening_m, resolution_m=2e-3
        )
        slides = world.model.jnt_type[_finger_joints(world)] == mujoco.mjtJoint.mjJNT_SLIDE
        if slides.all():  # a slide hand's finger position is half the gap; a linkage stays open
            d.qpos[world.finger_qpos] = width / 2
        d.qpos[world.object_qpos] = _pose_qpos(object_world)
        mujoco.mj_kinematics(world.model, d)
        return LiftResult(
            Verdict(True, "ok"),
            LiftMetrics(),
            grasp,
            held=True,
            lifted_mount_target=np.asarray(lifted_target).copy(),
        )

    def _followable(self, plan: ActionPlan, lift: LiftResult, q_lifted: np.ndarray) -> bool:
        s = self.settings
        stride = s.check_stride * plan.info.get("slowed", 1)  # the original rows, every 4th
        holds = hold_ends(plan.schedule, round(s.hold_s / plan.schedule.tick_s))
        tracked = track_schedule(
            self.ik, plan.schedule, lift.grasp_world, q_lifted, stride=stride, also=tuple(holds),
            give_up_m=s.lag_tolerance_m,
        )  # fmt: skip
        if tracked.position_error_m.max() > s.lag_tolerance_m:
            return False
        if any(tracked.error_at(row)[0] > s.settled_tolerance_m for row in holds):
            return False  # still off target after holding still: pressed against a limit
        return all(self.checker.is_free(q, arm_only=True) for q in tracked.joints)

    def _feasible_variants(
        self, action: str, lift: LiftResult, q_lifted: np.ndarray
    ) -> list[ActionVariant]:
        """For each of the action's planners, the fastest speed the arm can follow, if any; in
        the floating gripper's order (pour: those that tip furthest with the hand out of the
        stream first, :func:`~graspsim.sim.actions.pour.variant_order`), else as listed."""
        named = action_planners(action)
        planned = [(name, planner, planner(self.world, lift)) for name, planner in named]
        planned.sort(key=lambda item: -round(float(item[2].info.get("clear_tilt", 0.0))))
        feasible: list[ActionVariant] = []
        factors = self.settings.slow_factors
        for name, planner, plan in planned:
            if len(feasible) == self.settings.max_action_variants:
                break
            # The slowest first: if the arm cannot follow that, it follows none.
            if not self._followable(stretch(plan, factors[-1]), lift, q_lifted):
                continue
            for factor in factors:
                if action in self.settings.unhurried or factor == factors[-1]:
                    feasible.append(ActionVariant(planner, factors[-1], name))
                    break
                if self._followable(stretch(plan, factor), lift, q_lifted):
                    feasible.append(ActionVariant(planner, factor, name))
                    break
        return feasible

    # ------------------------------------------------------------------ the plan

    def plan(self, pose7: np.ndarray, action: str) -> GraspPlan:
        """A :class:`GraspPlan` for ``pose7`` (object frame) and ``action``; PlanningError if
        the arm cannot carry it out. ``self.stats`` holds the time spent, either way."""
        self.stats = PlanningStats()
        try:
            return self._plan(np.asarray(pose7, dtype=float), action)
        finally:
            self.world.set_state(self.world.start_state)

    def _plan(self, pose7: np.ndarray, action: str) -> GraspPlan:
        world, s = self.world, self.settings
        grasp = grasp_world(world.start_object_pose_world(), pose7)
        pre = pregrasp_world(grasp, world.config.trial.pregrasp_distance_m)
        schedule = arm_lift_schedule(grasp, world)
        failure: PlanningError | None = None
        chosen = None
        clock, cpu = time.perf_counter(), time.process_time()
        checking = checking_cpu = 0.0
        try:
            seeds = np.array([self.start_q, *self.recent])
            solutions = self.ik.solutions(pre, seeds, self.rng, self.checker.is_free)
            for tried, solution in enumerate(solutions):
                if tried == s.max_solutions:
                    break
                try:
                    lift_joints = self._follow_lift(grasp, schedule, solution.q)
                except PlanningError as error:
                    failure = failure or error
                    continue
                check_started, check_cpu = time.perf_counter(), time.process_time()
                lift = self._predicted_lift(grasp, pose7, schedule, lift_joints.joints[-1])
                variants = self._feasible_variants(action, lift, lift_joints.joints[-1])
                checking += time.perf_counter() - check_started
                checking_cpu += time.process_time() - check_cpu
                if not variants and action != "lift":
                    failure = Unreachable(f"the arm cannot follow the {action} motion")
                    continue
                chosen = (solution.q, lift_joints, variants)
                break
        except PlanningError as error:
            raise failure or error from None
        finally:
            self.stats.ik_time_s = time.perf_counter() - clock - checking
            self.stats.action_check_time_s = checking
            self.stats.ik_cpu_s = time.process_time() - cpu - checking_cpu
            self.stats.action_check_cpu_s = checking_cpu
        if chosen is None:
            assert failure is not None  # the loop ended early only after failed solutions
            raise failure
        q_pre, lift_joints, variants = chosen
        self.recent = [q_pre, *self.recent[: self.settings.recent_seeds - 1]]
        planning_started, planning_cpu = time.perf_counter(), time.process_time()
        try:
            seed = int(self.rng.integers(2**31 - 1))
            path = plan_path(self.checker, self.start_q, q_pre, s.rrt, seed=seed)
            transit = time_parameterize(path.waypoints, self.group.velocity, schedule.tick_s)
        finally:
            self.stats.planning_time_s = time.perf_counter() - planning_started
            self.stats.planning_cpu_s = time.process_time() - planning_cpu
        close = schedule.phases["close"]
        return GraspPlan(
            grasp=pose7,
            grasp_world=grasp,
            q_pre=q_pre,
            q_grasp=lift_joints.joints[close - 1],
            path=path,
            transit=transit,
            lift_schedule=schedule,
            lift_joints=lift_joints,
            action_variants=variants,
            stats=self.stats,
        )


def _finger_joints(world: ArmWorld) -> np.ndarray:
    """The joint ids of the hand's finger joints (the joints at ``world.finger_qpos``)."""
    return np.flatnonzero(np.isin(world.model.jnt_qposadr, world.finger_qpos))


def _pose_qpos(transform: np.ndarray) -> np.ndarray:
    """A free joint's qpos (x y z qw qx qy qz) for a 4x4 pose."""
    pose = matrix_to_pose7(transform)
    return np.concatenate([pose[:3], quat_xyzw_to_wxyz(pose[3:])])


__all__ = ["ActionVariant", "ArmPlanner", "GraspPlan", "PlannerSettings", "action_planners"]
