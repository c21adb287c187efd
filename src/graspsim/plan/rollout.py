"""The arm carries out a planned grasp in physics: transit, approach, close, lift, the action.

Every phase is open loop, as the floating gripper's are: the joint targets were computed by
the planner (the transit's timed path; the approach, close and lift followed by differential
IK), the position servos track them one control tick (``control_period_steps`` steps) at a
time, and the state is read between ticks. A position servo moving at a steady ``v`` settles
``(kv + b) v / kp`` behind its target (``b`` the joint's damping: 8 cm per m/s for the torso,
0.02 rad per rad/s for the arm), so each target is led by that much along the trajectory's
own velocity (velocity feed-forward): the links pass where the planner checked them.

1. **transit**: the timed RRTConnect path from the ready pose to the pre-grasp, fingers open,
   then ``settle_s`` holding the pre-grasp;
2. **lift**: approach, close, lift and hold as in the lift trial (without its tugs), judged by
   :func:`graspsim.sim.judge.judge_lift` from the same metrics, so the reasons read the same
   (``approach_collision``, ``missed``, ``dropped``, ``slipped``, ``rotated``). An object that
   is no longer between the pads fails every action with ``lift_failed``;
3. **action**: the action's own planner reads the lifted state and scripts the hand's targets
   (:mod:`graspsim.sim.actions`); the arm follows them by differential IK from the lift's last
   commanded configuration, a :class:`~graspsim.sim.actions.base.Trace` is recorded after every
   tick and the action's judge decides. A pour that misses the glass or spills is rolled out
   once more from the lifted snapshot in its next feasible variant, as the floating gripper's
   is.

Reasons of the arm's own: ``arm_collision`` when a torso or arm link touched anything but the
contents (a spilt particle landing on the base is the action's business), in any phase,
whatever the action's verdict. The hand's own contacts are the lift's and the action's
business, as for the floating gripper (a pad grazing the table as the hand arrives at a low
pre-grasp, 5 mm above it, is listed in ``hand_contacts`` and decides nothing; a hand that
knocked the object on its way shows as the lift's ``approach_collision``).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import mujoco
import numpy as np

from graspsim.plan.arm import ArmGroup
from graspsim.plan.ik import ArmIK
from graspsim.plan.planner import GraspPlan
from graspsim.plan.track import track_schedule
from graspsim.scene.arm_world import ArmWorld
from graspsim.sim.actions import ACTIONS
from graspsim.sim.actions.base import Trace
from graspsim.sim.actions.pour import RETRIED as POUR_RETRIED
from graspsim.sim.lift_monitor import LiftMonitor
from graspsim.sim.results import ActionResult, LiftResult
from graspsim.sim.trial import judged_lift

TickCallback = Callable[[ArmWorld], None]


@dataclass
class ArmActionResult:
    """The action as the arm carried it out: the judge's result and how the arm followed."""

    result: ActionResult
    arm_lag_m: float  # the most the hand lagged behind the action's targets
    arm_slowed: int  # the factor the action was slowed by so that the arm could follow (1: not)
    variant: str | None = None  # which of the action's ways was carried out (pour), last
    tried: list[str] = field(default_factory=list)  # the named ways rolled out, in turn

    def to_dict(self) -> dict[str, Any]:
        data = self.result.to_dict()
        data["metrics"].update(arm_lag_m=self.arm_lag_m, arm_slowed=self.arm_slowed)
        if self.variant is not None:
            data["metrics"].update(arm_variant=self.variant, arm_variants_tried=self.tried)
        return data


@dataclass
class ExecutionResult:
    """What physics made of a planned grasp: the lift, the action, and the arm's contacts."""

    success: bool
    reason: str
    lift: LiftResult
    action: ArmActionResult | None = None
    arm_contacts: list[str] = field(default_factory=list)
    hand_contacts: list[str] = field(default_factory=list)  # the gripper's, in the transit
    simulated_s: float = 0.0

    def to_dict(self) -> dict[str, Any]:
        return {
            "success": self.success,
            "reason": self.reason,
            "lift": self.lift.to_dict(),
            "action": None if self.action is None else self.action.to_dict(),
            "arm_contacts": self.arm_contacts,
            "hand_contacts": self.hand_contacts,
            "simulated_s": round(self.simulated_s, 3),
        }


class _Stepper:
    """One control tick at a time: set the targets, step, note arm contacts, report."""

    def __init__(self, world: ArmWorld, on_tick: TickCallback | None) -> None:
        self.world = world
        self.group = ArmGroup.of(world.model)
        self.steps = world.config.trial.control_period_steps
        self.on_tick = on_tick
        self.contacts: set[str] = set()  # of the torso and arm links, in any phase
        self.hand_contacts: set[str] = set()  # of the gripper, noted in the transit only
        self.phase = "transit"
        m, actuators = world.model, self.group.actuators
        kp = m.actuator_gainprm[actuators, 0]
        self.lead_s = (-m.actuator_biasprm[actuators, 2] + m.dof_damping[self.group.dof]) / kp
        self.tick_s = self.steps * m.opt.timestep
        self.previous: np.ndarray | None = None

    def tick(self, q: np.ndarray, fingers: float) -> None:
        m, d, world = self.world.model, self.world.data, self.world
        velocity = 0.0 if self.previous is None else (q - self.previous) / self.tick_s
        self.previous = np.asarray(q, dtype=float)
        d.ctrl[self.group.actuators] = self.group.clip(q + self.lead_s * velocity)
        d.ctrl[world.finger_actuators] = fingers
        mujoco.mj_step(m, d, nstep=self.steps)
        self._note_contacts()
        if self.on_tick is not None:
            self.on_tick(world)

    def _note_contacts(self) -> None:
        world, d = self.world, self.world.data
        n = d.ncon
        if n == 0:
            return
        g1, g2 = d.contact.geom1[:n], d.contact.geom2[:n]
        name = world.model.geom
        robot, spilt = world.is_robot_geom, world.is_particle_geom  # contents are no obstacle
        for i in np.flatnonzero((robot[g1] | robot[g2]) & ~(spilt[g1] | spilt[g2])):
            pair = f"{self.phase}: {name(g1[i]).name}|{name(g2[i]).name}"
            if world.is_arm_geom[g1[i]] or world.is_arm_geom[g2[i]]:
                self.contacts.add(pair)
            elif self.phase == "transit":
                self.hand_contacts.add(pair)


def _lift(world: ArmWorld, plan: GraspPlan, stepper: _Stepper) -> LiftResult:
    """Approach, close, lift and hold in physics, read by the lift trial's own monitor and
    judged by its judge (no early stop: the arm plays its plan out)."""
    schedule, joints = plan.lift_schedule, plan.lift_joints
    monitor = LiftMonitor(world, schedule)
    for tick in range(len(schedule)):
        monitor.before_tick(tick)
        stepper.tick(joints.joints[tick], joints.fingers[tick])
        monitor.after_tick(tick)
    metrics = monitor.finish(stepper.steps)
    return judged_lift(world, metrics, schedule.mount[-1], plan.grasp_world)


def _action(
    world: ArmWorld,
    ik: ArmIK,
    plan: GraspPlan,
    action: str,
    lift: LiftResult,
    stepper: _Stepper,
) -> ArmActionResult:
    """The action's feasible variants in turn (pour: the next one tried on ``missed_target``
    or ``spilled``, as the floating gripper's is)."""
    judge = ACTIONS[action].judge
    q_lifted = plan.lift_joints.joints[-1]
    result: ArmActionResult | None = None
    tried: list[str] = []
    for index, variant in enumerate(plan.action_variants):
        if index and lift.lifted_state is not None:
            world.set_state(lift.lifted_state)
        action_plan = variant.plan(world, lift)
        tracked = track_schedule(ik, action_plan.schedule, plan.grasp_world, q_lifted)
        trace = Trace()
        for tick in range(len(action_plan.schedule)):
            stepper.tick(tracked.joints[tick], tracked.fingers[tick])
            trace.record(world)
        lag = round(float(tracked.position_error_m.max()), 4)
        if variant.name is not None:
            tried.append(variant.name)
        result = ArmActionResult(
            judge(trace, action_plan, world), lag, variant.slowed, variant.name, list(tried)
        )
        if result.result.verdict.reason not in POUR_RETRIED:
            break
    if result is None:
        raise ValueError(f"the plan holds no variant of {action!r} to carry out")
    return result


def run_plan(
    world: ArmWorld,
    ik: ArmIK,
    plan: GraspPlan,
    action: str,
    on_tick: TickCallback | None = None,
) -> ExecutionResult:
    """Carry out ``plan`` and then ``action`` (or only the lift, for ``"lift"``) in physics."""
    world.set_state(world.start_state)
    stepper = _Stepper(world, on_tick)
    opened = world.gripper.open_ctrl
    for q in plan.transit.positions[1:]:
        stepper.tick(q, opened)
    for _ in range(max(1, round(world.config.actions.settle_s / plan.lift_schedule.tick_s))):
        stepper.tick(plan.q_pre, opened)
    stepper.phase = "lift"
    lift = _lift(world, plan, stepper)
    execution = ExecutionResult(False, lift.verdict.reason, lift)
    if action == "lift":
        execution.success = lift.verdict.valid
    elif not lift.held:
        execution.reason = "lift_failed"
    else:
        stepper.phase = action
        execution.action = _action(world, ik, plan, action, lift, stepper)
        verdict = execution.action.result.verdict
        execution.success, execution.reason = verdict.valid, verdict.reason
    execution.arm_contacts = sorted(stepper.contacts)
    execution.hand_contacts = sorted(stepper.hand_contacts)
    if execution.arm_contacts:
        execution.success, execution.reason = False, "arm_collision"
    execution.simulated_s = float(world.data.time)
    return execution


__all__ = ["ArmActionResult", "ExecutionResult", "run_plan"]
