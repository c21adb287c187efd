"""Judging: recorded metrics -> (valid, reason). Criteria come from :mod:`graspsim.config`.

Simulation records what happened; this module alone decides what it means, so every criterion
is read, tested and changed in one place.

Lift reasons, checked in this order:

- ``collision``: the open gripper at the grasp pose already overlaps the object or the table;
- ``approach_collision``: approaching moved the object more than ``max_approach_shift_m`` or
  ``max_approach_rotation_deg`` before the fingers closed (the grasp was not executed as asked);
- ``missed``: the fingers closed on nothing (pad gap below ``min_width_m``);
- ``dropped``: at the end the object is not between the pads with both in contact;
- ``slipped``: it moved more than ``max_slip_m`` relative to the gripper since the fingers closed;
- ``rotated``: it turned more than ``max_rotation_deg`` relative to the gripper;
- ``ok``: valid.

``lift`` is the strict stability label (ACRONYM's and GraspGen's check). Actions are gated by a
weaker one, *held*: the lift ended with the object between the pads, both touching it (``ok``,
``slipped`` or ``rotated``); each action then applies its own criteria.
"""

from __future__ import annotations

from graspsim.config import LiftCriteria
from graspsim.sim.results import LiftMetrics, Verdict

LIFT_REASONS = ("ok", "collision", "approach_collision", "missed", "dropped", "slipped", "rotated")
# Lift outcomes in which the object is still between the pads at the end: the gate for actions.
HELD_REASONS = frozenset({"ok", "slipped", "rotated"})


def judge_lift(metrics: LiftMetrics, criteria: LiftCriteria) -> Verdict:
    """The lift verdict from a trial's metrics (see the module docstring for the order)."""
    if metrics.collision:
        return Verdict(False, "collision")
    if (
        metrics.approach_shift_m > criteria.max_approach_shift_m
        or metrics.approach_rotation_deg > criteria.max_approach_rotation_deg
    ):
        return Verdict(False, "approach_collision")
    if metrics.closed_width_m < criteria.min_width_m:
        return Verdict(False, "missed")
    if not metrics.object_in_gripper:
        return Verdict(False, "dropped")
    if metrics.slip_m > criteria.max_slip_m:
        return Verdict(False, "slipped")
    if metrics.rotation_deg > criteria.max_rotation_deg:
        return Verdict(False, "rotated")
    return Verdict(True, "ok")
