"""Following a schedule of hand targets with the arm: one joint target per control tick.

A :class:`~graspsim.sim.schedule.Schedule` row ``(tx, ty, tz, rx, ry, rz)`` asks for the grasp
frame at ``target_pose_world(grasp_world, row)``. The arm follows it by differential IK
(:meth:`~graspsim.plan.ik.ArmIK.track`), one velocity-limited step per tick from the previous
*commanded* configuration, so the whole joint trajectory is computed before physics runs (the
servos then track it, open loop, as the floating gripper's servos track its rows). The same
computation on a predicted state is the planner's check that an action's motion is feasible.

A held target that was reached is held without solving again (the close, the holds).

Where the schedule asks for more than the velocity limits allow (pour tips the object over in
1 s), the commanded pose lags and catches up while the schedule holds; the lag is reported.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from graspsim.plan.ik import ArmIK, pose_error
from graspsim.sim.schedule import Schedule, target_pose_world


@dataclass
class TrackedSchedule:
    """Joint targets (n, 8) and finger targets (n,), one per schedule row, and the errors of
    the commanded hand pose against the rows it was solved for (every ``stride``-th)."""

    joints: np.ndarray
    fingers: np.ndarray
    solved: np.ndarray  # the rows solved, ascending (the first and the last among them)
    position_error_m: np.ndarray
    orientation_error_deg: np.ndarray

    @property
    def final_error(self) -> tuple[float, float]:
        return float(self.position_error_m[-1]), float(self.orientation_error_deg[-1])

    def error_at(self, row: int) -> tuple[float, float]:
        """(position, angle) error at a solved ``row`` (KeyError otherwise)."""
        index = int(np.searchsorted(self.solved, row))
        if index >= len(self.solved) or self.solved[index] != row:
            raise KeyError(row)
        return float(self.position_error_m[index]), float(self.orientation_error_deg[index])


def track_schedule(
    ik: ArmIK,
    schedule: Schedule,
    grasp_world: np.ndarray,
    q_start: np.ndarray,
    *,
    stride: int = 1,
    also: tuple[int, ...] = (),
    give_up_m: float | None = None,
) -> TrackedSchedule:
    """The joint targets that follow ``schedule`` from ``q_start``.

    Every ``stride``-th row (and the last, and the rows ``also``) is solved, one velocity-limited
    step of ``stride`` ticks each; the rows between get joint targets interpolated linearly,
    which on the short moves between solved rows (a few centimetres) stays within a
    millimetre of the hand's path.

    ``give_up_m``: once the hand lags more than this behind a solved row, stop solving (a
    feasibility check that fails on the first such lag need not follow the rest): the later
    rows keep that configuration and that error.
    """
    mount, fingers = schedule.arrays()
    rows: list[Any] = [np.arange(0, len(mount), stride), [len(mount) - 1], list(also)]
    solved = np.unique(np.concatenate(rows).astype(int))
    q = np.asarray(q_start, dtype=float).copy()
    at_solved = np.empty((len(solved), len(q)))
    position = np.empty(len(solved))
    angle = np.empty(len(solved))
    previous, error = None, (np.inf, np.inf)
    for k, tick in enumerate(solved):
        row = mount[tick]
        if previous is not None and np.array_equal(row, previous) and ik.reached(error):
            at_solved[k], position[k], angle[k] = q, *error  # holding a reached target
            continue
        target = target_pose_world(grasp_world, row)
        steps = tick - solved[k - 1] if k else 1
        q = ik.track(target, q, schedule.tick_s * steps, posture=q_start)
        error = pose_error(ik.current_pose(), target)
        at_solved[k], position[k], angle[k] = q, *error
        previous = row
        if give_up_m is not None and error[0] > give_up_m:
            at_solved[k:], position[k:], angle[k:] = q, *error
            break
    ticks = np.arange(len(mount))
    joints = np.column_stack(
        [np.interp(ticks, solved, at_solved[:, j]) for j in range(at_solved.shape[1])]
    )
    return TrackedSchedule(joints, np.asarray(fingers), solved, position, angle)


def hold_ends(schedule: Schedule, min_ticks: int) -> list[int]:
    """Rows that end a hold: at least ``min_ticks`` identical hand targets in a row."""
    mount, _ = schedule.arrays()
    same = np.all(mount[1:] == mount[:-1], axis=1)
    ends, run = [], 0
    for row, still in enumerate(same, start=1):
        run = run + 1 if still else 0
        next_moves = row + 1 >= len(mount) or not same[row]
        if run >= min_ticks - 1 and next_moves:
            ends.append(row)
    return ends
