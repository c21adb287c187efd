"""``pour``: carry the object over the target glass and tilt it past 100 degrees.

Motion (world frame, from the lifted snapshot): rise until the object's lowest point clears the
glass rim; travel, turning about the vertical so that the tilt axis, horizontal and across the
fingers' closing axis (:func:`pour_turn`), lies along world x, to the spot from which, once
tilted by ``pour_tilt_deg`` about world x, the opening's centre sits ``pour_height_above_rim_m``
above the glass's centre; tilt there over ``pour_tilt_duration_s``; hold ``pour_pause_s``.

With ``R = R_x(-+tilt) R_z(yaw)``, ``g`` the grasp point and ``o`` the opening centre before the
turn, the grasp point must end at ``g* = p* - R (o - g)`` for the opening to end at ``p*``.

Criteria, in order:

- ``no_opening``: the object has none (a plate): nothing is simulated;
- ``dropped``: at the end the pads no longer both hold the object;
- ``blocked_opening``: some gripper geometry at the grasp pose (as held after the lift) lies in
  the opening's clearance volume, a cylinder over the opening along its normal of radius
  ``outer rim radius + clearance_margin_m`` and height ``clearance_height_m``. Particles alone do
  not show this: a hand across a can's lid still lets them out past the pads;
- ``missed_target``: fewer than ``pour_min_fraction`` of the particles landed in the glass;
- ``ok``.
"""

from __future__ import annotations

import functools

import numpy as np
from scipy.spatial.transform import Rotation

from graspsim.assets.objects import get_object
from graspsim.scene import TABLE_TOP_Z, TARGET_GLASS_CENTER
from graspsim.scene.hand_world import TrialWorld
from graspsim.scene.kitchen import TARGET_GLASS_OBJECT
from graspsim.sim.actions.base import (
    ActionResult,
    TickCallback,
    lowest_point_height,
    roll_out,
    rounded,
    start_from_lift,
    travel_time,
)
from graspsim.sim.judge import Verdict
from graspsim.sim.trial import LiftResult


@functools.cache
def target_glass() -> tuple[float, float]:
    """(inner radius, rim height above the table) of the target glass, from its record."""
    record = get_object(TARGET_GLASS_OBJECT)
    assert record.opening is not None
    return record.opening.inner_radius_m, record.opening.center_m[2]


def opening_world(world: TrialWorld) -> tuple[np.ndarray, np.ndarray]:
    """The opening's centre and normal in world, in the current state."""
    opening = world.record.opening
    assert opening is not None
    transform = world.object_pose_world()
    centre = transform[:3, :3] @ np.asarray(opening.center_m) + transform[:3, 3]
    return centre, transform[:3, :3] @ np.asarray(opening.normal)


def gripper_points_object_frame(world: TrialWorld, per_axis: int = 5) -> np.ndarray:
    """Points filling every gripper collision box, in the object frame, in the current state."""
    m, d = world.model, world.data
    world_to_object = np.linalg.inv(world.object_pose_world())
    grid = np.linspace(-1.0, 1.0, per_axis)
    unit = np.stack(np.meshgrid(grid, grid, grid, indexing="ij"), axis=-1).reshape(-1, 3)
    points = []
    for geom in np.flatnonzero(world.is_gripper_geom & (m.geom_contype > 0)):
        local = unit * m.geom_size[geom]
        rotation = d.geom_xmat[geom].reshape(3, 3)
        points.append(local @ rotation.T + d.geom_xpos[geom])
    stacked = np.vstack(points)
    return stacked @ world_to_object[:3, :3].T + world_to_object[:3, 3]


def blocks_opening(world: TrialWorld, margin_m: float, height_m: float) -> bool:
    """Does gripper geometry lie in the clearance cylinder over the opening (object frame)?"""
    opening = world.record.opening
    assert opening is not None
    points = gripper_points_object_frame(world)
    axis = np.asarray(opening.normal)
    relative = points - np.asarray(opening.center_m)
    along = relative @ axis
    radial = np.linalg.norm(relative - np.outer(along, axis), axis=1)
    inside = (along >= -1e-3) & (along <= height_m) & (radial <= opening.outer_radius_m + margin_m)
    return bool(inside.any())


def particles_in_glass(positions: np.ndarray) -> np.ndarray:
    """Which particles are inside the target glass (within its inner radius, below its rim)."""
    inner_radius, rim_height = target_glass()
    radial = np.linalg.norm(positions[:, :2] - TARGET_GLASS_CENTER[:2], axis=1)
    height = positions[:, 2] - TABLE_TOP_Z
    return (radial <= inner_radius) & (height >= 0) & (height <= rim_height)


def pour_turn(world: TrialWorld, opening: np.ndarray) -> tuple[float, float]:
    """``(yaw, sign)``: the turn about the vertical, then the tilt direction about world x.

    The tilt axis is horizontal. For an opening well off the object's centre of mass (a can's
    mouth by its rim: offset above half the opening radius) it is across that offset, so the
    mouth goes down first. Otherwise it is across the fingers' closing axis ``c`` (along
    ``c x z``): tilting a heavy mug about the closing axis itself would leave its weight to the
    pads' torsional friction, and it would turn in the grip. ``yaw`` brings the tilt axis onto
    world x; the top then tilts towards ``sign * y``.
    """
    assert world.record.opening is not None
    offset = opening - world.data.xipos[world.object_body]
    offset[2] = 0.0
    if np.linalg.norm(offset) > 0.5 * world.record.opening.inner_radius_m:
        axis = np.cross(offset, [0.0, 0.0, 1.0])
    else:
        closing = world.data.site_xmat[world.grasp_site].reshape(3, 3)[:, 0]
        axis = np.cross(closing, [0.0, 0.0, 1.0])
        if np.linalg.norm(axis) < 0.3:  # closing nearly vertical: any horizontal axis will do
            axis = np.array([1.0, 0.0, 0.0])
    yaw = -float(np.arctan2(axis[1], axis[0]))  # turns ``axis`` onto +x
    turned = Rotation.from_euler("z", yaw).apply(offset)
    sign = -1.0 if turned[1] < -1e-3 else 1.0
    return yaw, sign


def run_pour(
    world: TrialWorld, lift: LiftResult, on_tick: TickCallback | None = None
) -> ActionResult:
    """Roll the pour out from the lifted snapshot and judge it (module docstring)."""
    settings = world.config.actions
    if world.record.opening is None:
        return ActionResult(Verdict(False, "no_opening"), {})
    schedule = start_from_lift(world, lift)
    blocked = blocks_opening(world, settings.clearance_margin_m, settings.clearance_height_m)
    grasp = world.data.site_xpos[world.grasp_site].copy()
    opening, _ = opening_world(world)

    yaw, sign = pour_turn(world, opening)
    tilt = -sign * np.radians(settings.pour_tilt_deg)
    turn = Rotation.from_euler("x", tilt) * Rotation.from_euler("z", yaw)
    _, rim_height = target_glass()
    target_opening = TARGET_GLASS_CENTER + [0, 0, rim_height + settings.pour_height_above_rim_m]
    grasp_end = target_opening - turn.apply(opening - grasp)
    # Rise so the lowest point clears the glass rim (and the tilted object stays above it).
    clearance = rim_height + 0.03 - lowest_point_height(world)
    rise = max(0.0, clearance, grasp_end[2] - grasp[2])
    speed = settings.move_speed_m_s
    schedule.move(np.array([0, 0, rise, 0, 0, 0]), travel_time(rise, speed))
    travel = np.zeros(6)
    travel[:2] = grasp_end[:2] - grasp[:2]
    travel[5] = yaw  # turn an off-centre mouth (a can's) towards the glass on the way
    schedule.move(travel, travel_time(float(np.linalg.norm(travel[:2])), speed))
    tilt_move = np.zeros(6)
    tilt_move[2] = grasp_end[2] - (grasp[2] + rise)
    tilt_move[3] = tilt
    schedule.move(tilt_move, settings.pour_tilt_duration_s)
    schedule.hold(settings.pour_pause_s)
    trace = roll_out(world, schedule, on_tick)

    poured = int(particles_in_glass(trace.particles[-1]).sum()) if world.n_particles else 0
    fraction = poured / world.n_particles if world.n_particles else 0.0
    held = bool(trace.held[-1])
    metrics = {
        "tilt_deg": rounded(trace.tilt_deg().max(), 2),
        "particles": world.n_particles,
        "particles_poured": poured,
        "particles_spilled": int(trace.particles_out[-1]) - poured,
        "poured_fraction": rounded(fraction, 3),
        "blocked_opening": blocked,
        "held": held,
    }
    if not held:
        return ActionResult(Verdict(False, "dropped"), metrics)
    if blocked:
        return ActionResult(Verdict(False, "blocked_opening"), metrics)
    if fraction < settings.pour_min_fraction:
        return ActionResult(Verdict(False, "missed_target"), metrics)
    return ActionResult(Verdict(True, "ok"), metrics)
