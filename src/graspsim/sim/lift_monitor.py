"""Reading a lift while it runs: the one accumulator of lift metrics, whoever holds the hand.

The floating gripper's trial (:mod:`graspsim.sim.trial`) and the arm's execution
(:mod:`graspsim.plan.rollout`) step their own controls and call the same monitor around each
control tick, so their lifts are measured, and then judged, alike:

- at the tick the fingers start closing: the approach's shift of the object,
  ``pose_change(T_world_object(start), T_world_object(now))``;
- at the tick the lift starts: the closed pad gap, and the object in the grasp frame
  ``T_grasp_object = T_world_grasp^-1 T_world_object``, the reference of slip and turn;
- after every ``contact_every``-th tick: the gripper-table contacts and the deepest gripper
  penetration;
- at the end: the pads' contacts, the final gap, and slip and turn since the close.

:meth:`LiftMonitor.before_tick` also says when the outcome is already decided (the approach
shoved the object, the fingers closed on nothing, the object left the hand); a caller that may
stop early stops there.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from graspsim.config import LiftCriteria
from graspsim.frames import invert_transform
from graspsim.scene.world import ObjectWorld
from graspsim.sim.results import LiftMetrics
from graspsim.sim.schedule import Schedule


def object_in_grasp_frame(world: ObjectWorld) -> np.ndarray:
    """``T_grasp_object``: the object in the gripper's grasp frame, now."""
    return invert_transform(world.grasp_pose_world()) @ world.object_pose_world()


def pose_change(before: np.ndarray, after: np.ndarray) -> tuple[float, float]:
    """Translation (m) and rotation (deg) between two 4x4 poses."""
    delta = invert_transform(before) @ after
    turn = float(np.degrees(Rotation.from_matrix(delta[:3, :3]).magnitude()))
    return float(np.linalg.norm(after[:3, 3] - before[:3, 3])), turn


def _round(value: float, digits: int = 6) -> float:
    return float(round(float(value), digits))


class LiftMonitor:
    """The metrics of one lift, read from ``world`` as the ticks of ``schedule`` run."""

    def __init__(
        self,
        world: ObjectWorld,
        schedule: Schedule,
        *,
        contact_every: int = 1,
        criteria: LiftCriteria | None = None,
    ) -> None:
        self.world = world
        self.criteria = world.config.lift if criteria is None else criteria
        self.close_tick = schedule.phases["close"]
        self.lift_tick = schedule.phases["lift"]
        self.contact_every = contact_every
        self.metrics = LiftMetrics()
        self.ticks_run = 0
        self._object_start = world.object_pose_world()
        self._reference: np.ndarray | None = None  # T_grasp_object when the lift began
        self._held_distance: float | None = None  # |object - grasp point| then

    def _grasp_distance(self) -> float:
        d, world = self.world.data, self.world
        return float(np.linalg.norm(d.xpos[world.object_body] - d.site_xpos[world.grasp_site]))

    def before_tick(self, tick: int) -> bool:
        """Read what tick ``tick`` starts with; True when the outcome is already decided."""
        world, metrics, criteria = self.world, self.metrics, self.criteria
        if tick == self.close_tick:
            shift_m, shift_deg = pose_change(self._object_start, world.object_pose_world())
            metrics.approach_shift_m = _round(shift_m)
            metrics.approach_rotation_deg = _round(shift_deg, 3)
            if (
                shift_m > criteria.max_approach_shift_m
                or shift_deg > criteria.max_approach_rotation_deg
            ):
                return True
        if tick == self.lift_tick:
            metrics.closed_width_m = _round(world.pad_gap())
            if metrics.closed_width_m < criteria.min_width_m:
                return True
            self._reference = object_in_grasp_frame(world)
            self._held_distance = self._grasp_distance()
        if self._held_distance is not None:
            # The object left the hand: the outcome is decided.
            return abs(self._grasp_distance() - self._held_distance) > criteria.lost_distance_m
        return False

    def after_tick(self, tick: int) -> None:
        """Note the contacts after tick ``tick`` was stepped."""
        self.ticks_run += 1
        if tick % self.contact_every == 0:
            table, depth = self.world.gripper_contact_extremes()
            self.metrics.table_contacts = max(self.metrics.table_contacts, table)
            self.metrics.max_penetration_m = max(self.metrics.max_penetration_m, depth)

    def finish(self, steps_per_tick: int, *, stopped: bool = False) -> LiftMetrics:
        """The lift's metrics, read off the final state."""
        world, metrics = self.world, self.metrics
        contacts = world.contact_summary()
        metrics.left_pad_contacts = int(contacts["left"])
        metrics.right_pad_contacts = int(contacts["right"])
        metrics.max_penetration_m = _round(metrics.max_penetration_m)
        metrics.final_width_m = _round(world.pad_gap())
        metrics.simulated_steps = self.ticks_run * steps_per_tick
        metrics.object_in_gripper = bool(contacts["left"] > 0 and contacts["right"] > 0)
        if self._reference is not None:
            slip, turn = pose_change(self._reference, object_in_grasp_frame(world))
            metrics.slip_m = _round(slip)
            metrics.rotation_deg = _round(turn, 3)
        metrics.stopped_early = stopped
        return metrics
