"""Slowing an action's scripted motion down for the arm: the same path, ``factor`` times longer.

The floating gripper's schedules move the hand as fast as the hand's servos allow (a pour tips
the object over in one second); the arm, within its joint velocity limits, may not keep up.
:func:`stretch` keeps every target of the schedule and puts ``factor - 1`` evenly interpolated
targets between consecutive ones, so the hand follows the same path at ``1 / factor`` of the
speed (holds last ``factor`` times longer too).

Row ``i`` of the original is row ``i k`` of the stretched schedule (``k`` the factor). A mark
``m`` names the first row of a phase, whose predecessor ``m - 1`` the judges read as "just
before"; it becomes ``(m - 1) k + 1``, so the row before it is still the original's row
``m - 1``. A finger target changes with the first interpolated row after its predecessor.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from graspsim.sim.actions.base import ActionPlan
from graspsim.sim.schedule import Schedule


def stretch(plan: ActionPlan, factor: int) -> ActionPlan:
    """``plan`` with its schedule ``factor`` times slower (see the module docstring)."""
    if factor == 1:
        return plan
    schedule = plan.schedule
    mount, fingers = schedule.arrays()
    steps = np.arange(1, factor + 1) / factor
    rows = [mount[0]]
    finger_rows = [float(fingers[0])]
    for i in range(1, len(mount)):
        rows.extend(mount[i - 1] + s * (mount[i] - mount[i - 1]) for s in steps)
        finger_rows.extend([float(fingers[i])] * factor)
    stretched = Schedule(
        tick_s=schedule.tick_s,
        mount=list(rows),
        fingers=finger_rows,
        phases={name: _moved(tick, factor) for name, tick in schedule.phases.items()},
    )
    marks = {name: _moved(tick, factor) for name, tick in plan.marks.items()}
    return replace(plan, schedule=stretched, marks=marks, info={**plan.info, "slowed": factor})


def _moved(tick: int, factor: int) -> int:
    return 0 if tick == 0 else (tick - 1) * factor + 1
