"""The pour from another side of the glass: the same pour, turned about the glass's axis.

A pour (:func:`~graspsim.sim.actions.pour.plan_pour`) brings the lip over the target glass from
one side, the tilt axis along world x, so the object hangs beside the glass on its +y or -y
side. The glass is round and the table flat, so the same pour turned about the glass's vertical
axis by a quarter turn (or two, or three) is as good a pour: the lip over the same spot relative
to the glass, the object tipping about the same horizontal axis relative to it, the stream
falling into it; only the way there and the arm's posture differ. A person pours from wherever
their arm is comfortable: the object on the near or the far side of the glass as well as on
its left or right, whichever keeps the wrist within its range (from the TIAGo's spot at the
table's -x side, the can as placed by default is poured most often held beyond the glass, the
stream towards the robot: ``turned_mirrored@+90``, the arm's planner finds).

:func:`turned_about_glass` turns a pour's plan by ``quarter`` quarter turns (counter-clockwise
seen from above), from the object's lifted state:

- the rise is kept (it clears the glass rim wherever the object then goes);
- the travel is made anew, a minimum-jerk move at the rise's height to the turned start of the
  tilt (turning about the vertical on the way, as the original does), then lowered onto it;
- every row of the tilt and the pause is turned: the grasp point ``g`` goes to
  ``c + R_z(phi) (g - c)`` (``c`` the glass's axis) and the hand's turn ``R_x(a) R_z(yaw)``
  to ``R_z(phi) R_x(a) R_z(yaw)``, which for a quarter turn is again a single tilt about a
  world axis (``R_y(a)``, ``R_x(-a)``, ``R_y(-a)``) followed by the yaw ``yaw + phi``: exact,
  and free of the singularity an Euler decomposition would meet at 90 degrees of tilt.

The marks move with the rows, ``info["lip_xy"]`` is turned and ``info["turn_deg"]`` records the
turn. ``decided`` (the ``fast`` fidelity's early stop) is dropped, since it counts the
original's ticks: the turned plan is played out in full.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from graspsim.scene import TARGET_GLASS_CENTER
from graspsim.sim.actions.base import ActionPlan, HandWorld, travel_time
from graspsim.sim.actions.pour import plan_pour
from graspsim.sim.results import LiftResult
from graspsim.sim.schedule import Schedule

QUARTERS = (0, -1, 1, 2)  # the turns tried among equals: none, a quarter either way, a half


def turn_degrees(quarter: int) -> int:
    """The turn in degrees, in (-180, 180]: 0, 90, 180 or -90."""
    return {0: 0, 1: 90, 2: 180, 3: -90}[quarter % 4]


def turn_name(quarter: int) -> str:
    """How a turn is written after a variant's name: "" for none, else "@+90", "@-90", "@180"."""
    degrees = turn_degrees(quarter)
    return "" if degrees == 0 else "@180" if degrees == 180 else f"@{degrees:+d}"


def _wrap(angle: float) -> float:
    return float((angle + np.pi) % (2 * np.pi) - np.pi)


def _turned_xy(xy: np.ndarray, quarter: int) -> np.ndarray:
    """A world point (x, y) turned about the glass's axis."""
    phi = np.radians(turn_degrees(quarter))
    cos, sin = round(np.cos(phi)), round(np.sin(phi))
    x, y = np.asarray(xy, dtype=float)[:2] - TARGET_GLASS_CENTER[:2]
    return TARGET_GLASS_CENTER[:2] + np.array([cos * x - sin * y, sin * x + cos * y])


def _turned_row(row: np.ndarray, grasp: np.ndarray, quarter: int) -> np.ndarray:
    """One mount target ``(tx, ty, tz, rx, ry, rz)`` (offsets from ``grasp``, the grasp point
    the schedule is relative to) turned about the glass's axis (module docstring)."""
    if abs(row[4]) > 1e-12:
        raise ValueError("a pour's rows tilt about world x only (ry = 0)")
    turned = np.asarray(row, dtype=float).copy()
    turned[:2] = _turned_xy(grasp[:2] + row[:2], quarter) - grasp[:2]
    tilt = row[3]
    k = quarter % 4
    turned[3], turned[4] = {0: (tilt, 0.0), 1: (0.0, tilt), 2: (-tilt, 0.0), 3: (0.0, -tilt)}[k]
    turned[5] = _wrap(row[5] + np.radians(turn_degrees(quarter)))
    return turned


def turned_about_glass(
    plan: ActionPlan, lift: LiftResult, quarter: int, speed_m_s: float, shortest_s: float
) -> ActionPlan:
    """``plan`` (a pour's) turned ``quarter`` quarter turns about the glass's axis (see the
    module docstring); ``speed_m_s`` and ``shortest_s`` time the new travel as the pour times
    its own (``move_speed_m_s``, ``min_move_s``)."""
    if quarter % 4 == 0:
        return plan
    mount, fingers = plan.schedule.arrays()
    tilt = plan.marks["tilt"]
    grasp = np.asarray(lift.grasp_world)[:3, 3]
    moved = np.flatnonzero(np.any(mount[:tilt, [0, 1, 5]] != mount[0, [0, 1, 5]], axis=1))
    rise_end = int(moved[0]) - 1 if len(moved) else tilt - 1
    schedule = Schedule(
        tick_s=plan.schedule.tick_s,
        mount=[row.copy() for row in mount[: rise_end + 1]],
        fingers=[float(f) for f in fingers[: rise_end + 1]],
    )
    start = _turned_row(mount[tilt - 1], grasp, quarter)
    risen = schedule.last_mount
    travel = np.zeros(6)
    travel[:2] = start[:2] - risen[:2]
    travel[3:] = start[3:] - risen[3:]
    travel[5] = _wrap(travel[5])
    schedule.move(travel, travel_time(float(np.linalg.norm(travel[:2])), speed_m_s, shortest_s))
    lower = start[2] - schedule.last_mount[2]
    if abs(lower) > 1e-9:
        delta = np.zeros(6)
        delta[2] = lower
        schedule.move(delta, travel_time(lower, speed_m_s, shortest_s))
    shift = len(schedule) - tilt
    schedule.follow(np.array([_turned_row(row, grasp, quarter) for row in mount[tilt:]]))
    schedule.fingers[-(len(mount) - tilt) :] = [float(f) for f in fingers[tilt:]]
    schedule.phases = {k: v + shift if v >= tilt else v for k, v in plan.schedule.phases.items()}
    marks = {k: v + shift if v >= tilt else v for k, v in plan.marks.items()}
    info = dict(plan.info, turn_deg=turn_degrees(quarter))
    if "lip_xy" in info:
        info["lip_xy"] = _turned_xy(info["lip_xy"], quarter)
    return replace(plan, schedule=schedule, marks=marks, info=info, decided=None)


def plan_pour_from(
    world: HandWorld, lift: LiftResult, variant: int = 0, quarter: int = 0
) -> ActionPlan:
    """:func:`~graspsim.sim.actions.pour.plan_pour` in ``variant``, turned ``quarter`` quarter
    turns about the glass's axis (any hand: the arm's world or the floating gripper's), without
    the shake at full tilt: the arm pours slowly enough for a can's contents to drain (see
    :class:`~graspsim.plan.planner.PlannerSettings`), and with the shake the floating check
    accepted a mirrored pour the arm then dropped at 52 degrees (the coke can at yaw 90, seed
    0: the arm swung off its targets, 0.5 m behind them, though the tracked motion kept 2.5 cm
    from the table and the glass)."""
    settings = world.config.actions
    plan = plan_pour(world, lift, variant, shaken=False)
    return turned_about_glass(plan, lift, quarter, settings.move_speed_m_s, settings.min_move_s)


__all__ = ["QUARTERS", "plan_pour_from", "turn_degrees", "turn_name", "turned_about_glass"]
