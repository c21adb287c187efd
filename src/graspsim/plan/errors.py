"""Why a grasp could not be executed by the arm, before any physics ran.

Each error carries the reason code the execution result reports (``execute.py``), so a failed
attempt reads the same in the JSON as a failed rollout reads in a label.
"""

from __future__ import annotations

from graspsim.errors import GraspsimError


class PlanningError(GraspsimError):
    """The arm cannot carry out this grasp; ``reason`` is the code reported for it."""

    reason = "planning_failed"


class Unreachable(PlanningError):
    """No collision-free joint configuration puts the grasp site at the goal (or tracks the
    action's motion)."""

    reason = "unreachable"


class NoPath(PlanningError):
    """RRTConnect found no collision-free path to the pre-grasp in its time."""

    reason = "no_path"


class ArmCollision(PlanningError):
    """Every goal configuration found, or the action's motion, puts an arm link into contact."""

    reason = "arm_collision"
