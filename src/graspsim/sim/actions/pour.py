"""``pour``: carry the object over the target glass and tip it over, aimed like a person would.

Motion (world frame, from the lifted snapshot): rise until the object's lowest point clears the
glass rim; travel, turning about the vertical so that the tilt axis (horizontal, see
:func:`tilt_axis`) lies along world x, to the spot from which, once tilted by ``pour_tilt_deg``
about world x, the opening's centre sits ``pour_height_above_rim_m`` above the glass's centre;
tilt there over ``pour_tilt_duration_s``; hold ``pour_pause_s``.

With ``R = R_x(tilt) R_z(yaw)``, ``g`` the grasp point and ``o`` the opening centre before the
turn, the grasp point must end at ``g* = p* - R (o - g)`` for the opening to end at ``p*``.

Aim. A tilt about one axis can go either way; the two senses end in the same pose at 180
degrees but pour along different paths. The planned sense keeps the hand above the stream: of
the two, the one in which, at ``aim_check_deg`` of tilt, the palm stands higher above the mouth
(:func:`tilt_sense`). If that pour misses the glass (and the grasp is neither dropped nor
blocking the mouth), it is rolled out once more from the lifted snapshot in the mirrored sense;
``metrics["mirrored"]`` says which was used.

Criteria, in order:

- ``no_opening``: the object has none (a plate): nothing is simulated;
- ``blocked_opening``: some gripper geometry at the grasp pose (as held after the lift) lies over
  the open mouth: inside the cylinder of radius ``inner radius - mouth_inset_m`` along the
  opening's normal, from the rim plane up to ``clearance_height_m``. Geometry beside the outer
  wall, at any height, does not block. Particles alone do not show this: a hand across a can's
  lid still lets them out past the pads. It is a property of the grasp, decided before the
  motion, so it comes before what the motion shows (``opening_intrusion_m``: how deep the
  deepest gripper point lies inside that cylinder, >= 0 exactly when blocked);
- ``dropped``: at the end the pads no longer both hold the object (``drop_tilt_deg``: the tilt
  from which on they never held it again);
- ``missed_target``: fewer than ``pour_min_fraction`` of the particles landed in the glass;
- ``ok``.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, replace

import numpy as np
from scipy.spatial.transform import Rotation

from graspsim.assets.objects import get_object
from graspsim.scene import TABLE_TOP_Z, TARGET_GLASS_CENTER
from graspsim.scene.hand_world import TrialWorld
from graspsim.scene.kitchen import TARGET_GLASS_OBJECT
from graspsim.sim.actions.base import (
    Action,
    ActionPlan,
    HandWorld,
    TickCallback,
    Trace,
    begin_schedule,
    lowest_point_height,
    restore_lifted,
    rollout_and_judge,
    rounded,
    travel_time,
)
from graspsim.sim.results import ActionResult, LiftResult, Metrics, Verdict


@dataclass
class PourMetrics(Metrics):
    """What a pour measured; None where it was not simulated (a blocked mouth at ``fast``)."""

    blocked_opening: bool
    opening_intrusion_m: float  # depth of the deepest gripper point in the mouth's cylinder
    mirrored: bool  # tipped in the sense opposite to the planned one
    simulated: bool = True
    tilt_deg: float | None = None  # the most the object tilted
    particles: int | None = None
    particles_poured: int | None = None  # in the glass at the end
    particles_spilled: int | None = None  # out of the object, not in the glass
    poured_fraction: float | None = None
    held: bool | None = None  # both pads on it at the end
    drop_tilt_deg: float | None = None  # the tilt it left the pads at (NaN: still held)


@functools.cache
def target_glass() -> tuple[float, float]:
    """(inner radius, rim height above the table) of the target glass, from its record."""
    opening = get_object(TARGET_GLASS_OBJECT).require_opening()
    return opening.inner_radius_m, opening.center_m[2]


def opening_world(world: HandWorld) -> tuple[np.ndarray, np.ndarray]:
    """The opening's centre and normal in world, in the current state."""
    opening = world.record.require_opening()
    transform = world.object_pose_world()
    centre = transform[:3, :3] @ np.asarray(opening.center_m) + transform[:3, 3]
    return centre, transform[:3, :3] @ np.asarray(opening.normal)


def gripper_points_object_frame(world: HandWorld, per_axis: int = 5) -> np.ndarray:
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


def _mouth_coordinates(world: HandWorld, inset_m: float) -> tuple[np.ndarray, np.ndarray, float]:
    """Gripper points in the mouth's cylinder coordinates: (along the normal from the rim
    plane, radial distance from the axis, the cylinder's radius)."""
    opening = world.record.require_opening()
    points = gripper_points_object_frame(world)
    axis = np.asarray(opening.normal)
    relative = points - np.asarray(opening.center_m)
    along = relative @ axis
    radial = np.linalg.norm(relative - np.outer(along, axis), axis=1)
    return along, radial, max(opening.inner_radius_m - inset_m, 0.0)


def blocks_opening(world: HandWorld, inset_m: float, height_m: float) -> bool:
    """Does gripper geometry lie over the open mouth (object frame; see the module docstring)?"""
    along, radial, radius = _mouth_coordinates(world, inset_m)
    inside = (along >= -1e-3) & (along <= height_m) & (radial <= radius)
    return bool(inside.any())


def opening_intrusion(world: HandWorld, inset_m: float, height_m: float) -> float:
    """How deep the deepest gripper point lies inside the mouth's cylinder (m, signed): over the
    points, the largest ``min(radius - radial, along + 1 mm, height - along)``. It is >= 0
    exactly when :func:`blocks_opening`; below 0 it is how far the nearest point stays out.
    Recorded so that a ``blocked_opening`` label shows by how much it was decided."""
    along, radial, radius = _mouth_coordinates(world, inset_m)
    depth = np.minimum(np.minimum(radius - radial, along + 1e-3), height_m - along)
    return float(depth.max())


def particles_in_glass(positions: np.ndarray) -> np.ndarray:
    """Which particles are inside the target glass (within its inner radius, below its rim)."""
    inner_radius, rim_height = target_glass()
    radial = np.linalg.norm(positions[:, :2] - TARGET_GLASS_CENTER[:2], axis=1)
    height = positions[:, 2] - TABLE_TOP_Z
    return (radial <= inner_radius) & (height >= 0) & (height <= rim_height)


def tilt_axis(world: HandWorld, opening: np.ndarray) -> np.ndarray:
    """The horizontal axis (world, unit) the object is tipped about.

    For an opening well off the object's centre of mass (a can's mouth by its rim: offset above
    half the opening radius) it is across that offset, so the mouth goes over the edge first.
    Otherwise it is across the fingers' closing axis ``c`` (along ``c x z``): tipping a heavy mug
    about the closing axis itself would leave its weight to the pads' torsional friction, and it
    would turn in the grip.
    """
    settings = world.config.actions
    offset = opening - world.data.xipos[world.object_body]
    offset[2] = 0.0
    inner_radius = world.record.require_opening().inner_radius_m
    if np.linalg.norm(offset) > settings.off_centre_mouth_fraction * inner_radius:
        axis = np.cross(offset, [0.0, 0.0, 1.0])
    else:
        closing = world.data.site_xmat[world.grasp_site].reshape(3, 3)[:, 0]
        axis = np.cross(closing, [0.0, 0.0, 1.0])
        if np.linalg.norm(axis) < settings.vertical_closing_sin:  # any horizontal axis will do
            axis = np.array([1.0, 0.0, 0.0])
    return axis / np.linalg.norm(axis)


def _turn(yaw: float, tilt_rad: float) -> Rotation:
    """``R = R_x(tilt) R_z(yaw)``: the mount turns about the vertical first, then tips."""
    return Rotation.from_euler("x", tilt_rad) * Rotation.from_euler("z", yaw)


def tilt_sense(world: HandWorld, yaw: float, opening: np.ndarray, check_deg: float) -> float:
    """+1 or -1: the sense of the tilt about world x that keeps the palm above the mouth.

    Both senses are evaluated at ``check_deg`` of tilt, rotating the mouth ``o`` and the palm
    ``h = g - p a`` (``a`` the approach axis, ``p`` the hand's ``palm_behind_grasp_m``) about
    the grasp point ``g``; the sense with the larger ``h_z - o_z`` wins. On a tie (within
    ``aim_tie_m``: the hand rolls about its own approach axis) the mouth-leading sense wins, the
    one that lowers the mouth first.
    """
    grasp = world.data.site_xpos[world.grasp_site]
    approach = world.data.site_xmat[world.grasp_site].reshape(3, 3)[:, 2]
    palm = -world.gripper.palm_behind_grasp_m * approach
    mouth = opening - grasp
    clearance: dict[float, float] = {}
    for sense in (1.0, -1.0):
        turn = _turn(yaw, sense * np.radians(check_deg))
        clearance[sense] = turn.apply(palm)[2] - turn.apply(mouth)[2]
    if abs(clearance[1.0] - clearance[-1.0]) > world.config.actions.aim_tie_m:
        return max(clearance, key=clearance.__getitem__)
    lowered = {sense: _turn(yaw, sense * np.radians(check_deg)).apply(mouth)[2]
               for sense in (1.0, -1.0)}  # fmt: skip
    return min(lowered, key=lowered.__getitem__)


def plan_pour(world: HandWorld, lift: LiftResult, mirrored: bool = False) -> ActionPlan:
    """The pour from the current (lifted) state; ``mirrored`` tips the other way."""
    settings = world.config.actions
    plan = ActionPlan(begin_schedule(world, lift))
    schedule = plan.schedule
    plan.info["blocked"] = blocks_opening(
        world, settings.mouth_inset_m, settings.clearance_height_m
    )
    plan.info["intrusion"] = opening_intrusion(
        world, settings.mouth_inset_m, settings.clearance_height_m
    )
    grasp = world.data.site_xpos[world.grasp_site].copy()
    opening, _ = opening_world(world)

    axis = tilt_axis(world, opening)
    yaw = -float(np.arctan2(axis[1], axis[0]))  # turns ``axis`` onto +x
    sense = tilt_sense(world, yaw, opening, settings.aim_check_deg)
    if mirrored:
        sense = -sense
    plan.info["mirrored"] = mirrored
    tilt = sense * np.radians(settings.pour_tilt_deg)
    turn = _turn(yaw, tilt)
    _, rim_height = target_glass()
    target_opening = TARGET_GLASS_CENTER + [0, 0, rim_height + settings.pour_height_above_rim_m]
    grasp_end = target_opening - turn.apply(opening - grasp)
    # Rise so the lowest point clears the glass rim (and the tilted object stays above it).
    clearance = rim_height + settings.pour_rim_clearance_m - lowest_point_height(world)
    rise = max(0.0, clearance, grasp_end[2] - grasp[2])
    speed, shortest = settings.move_speed_m_s, settings.min_move_s
    schedule.move(np.array([0, 0, rise, 0, 0, 0]), travel_time(rise, speed, shortest))
    travel = np.zeros(6)
    travel[:2] = grasp_end[:2] - grasp[:2]
    travel[5] = yaw  # turn the tilt axis onto world x on the way
    across = float(np.linalg.norm(travel[:2]))
    schedule.move(travel, travel_time(across, speed, shortest))
    plan.mark("tilt")
    plan.mark("contents_on")  # upright and still until here: the contents only ride along
    tilt_move = np.zeros(6)
    tilt_move[2] = grasp_end[2] - (grasp[2] + rise)
    tilt_move[3] = tilt
    schedule.move(tilt_move, settings.pour_tilt_duration_s)
    plan.mark("pause")
    schedule.hold(settings.pour_pause_s)
    plan.decided = _ParticlesSettled(plan.marks["pause"], schedule.tick_s)
    return plan


class _ParticlesSettled:
    """Decided, once the tilt is over, when the count in the glass can no longer cross the
    threshold. A particle is *in* when it lies inside the glass and cannot climb above its rim
    any more (energy bound ``z + v^2 / 2g < rim``), *out* when it lies outside the glass's
    footprint under that bound or is at rest elsewhere (inside the object, on the hand): it can
    never get in. Decided when the particles in reach the threshold, or when those in plus those
    not yet out fall short of it."""

    def __init__(self, from_tick: int, tick_s: float) -> None:
        self.from_tick, self.tick_s = from_tick, tick_s
        self.previous: np.ndarray | None = None

    def __call__(self, world: HandWorld, trace: Trace, tick: int) -> bool:
        n = world.n_particles
        if not n:
            return False
        positions = world.particle_positions().copy()
        previous, self.previous = self.previous, positions
        if tick < self.from_tick or previous is None:
            return False
        speed = np.linalg.norm(positions - previous, axis=1) / self.tick_s
        _, rim_height = target_glass()
        gravity = float(np.linalg.norm(world.model.opt.gravity))
        trapped = positions[:, 2] - TABLE_TOP_Z + speed**2 / (2 * gravity) < rim_height
        in_glass = particles_in_glass(positions)
        inside = trapped & in_glass
        out = (trapped & ~in_glass) | (~in_glass & (speed < world.config.fast.rest_speed_m_s))
        need = np.ceil(world.config.actions.pour_min_fraction * n - 1e-9)
        return bool(inside.sum() >= need or n - out.sum() < need)


def judge_pour(trace: Trace, plan: ActionPlan, world: HandWorld) -> ActionResult:
    settings = world.config.actions
    n = trace.n_particles
    poured = int(particles_in_glass(trace.particles[-1]).sum()) if n else 0
    fraction = poured / n if n else 0.0
    held = np.asarray(trace.held)
    tilts = trace.tilt_deg()
    kept = np.flatnonzero(held)
    drop_tick = (kept[-1] + 1 if len(kept) else 0) if not held[-1] else None
    metrics = PourMetrics(
        blocked_opening=bool(plan.info["blocked"]),
        opening_intrusion_m=rounded(plan.info["intrusion"], 5),
        mirrored=bool(plan.info["mirrored"]),
        tilt_deg=rounded(tilts.max(), 2),
        particles=n,
        particles_poured=poured,
        particles_spilled=int(trace.particles_out[-1]) - poured,
        poured_fraction=rounded(fraction, 3),
        held=bool(held[-1]),
        # the tilt from which on the pads never again both held it (NaN: still held at the end)
        drop_tilt_deg=float("nan") if drop_tick is None else rounded(tilts[drop_tick], 2),
    )
    if metrics.blocked_opening:
        return ActionResult(Verdict(False, "blocked_opening"), metrics)
    if not metrics.held:
        return ActionResult(Verdict(False, "dropped"), metrics)
    if fraction < settings.pour_min_fraction:
        return ActionResult(Verdict(False, "missed_target"), metrics)
    return ActionResult(Verdict(True, "ok"), metrics)


def run_pour(
    world: TrialWorld, lift: LiftResult, on_tick: TickCallback | None = None
) -> ActionResult:
    """Pour in the planned sense; if that misses the glass, once more in the mirrored sense
    (the result counts the steps of both)."""
    if world.record.opening is None:
        return ActionResult(Verdict(False, "no_opening"))
    if world.config.fidelity == "fast":
        restore_lifted(world, lift)
        settings = world.config.actions
        if blocks_opening(world, settings.mouth_inset_m, settings.clearance_height_m):
            # Decided by the grasp before any motion: nothing to simulate.
            intrusion = opening_intrusion(
                world, settings.mouth_inset_m, settings.clearance_height_m
            )
            metrics = PourMetrics(
                blocked_opening=True, opening_intrusion_m=rounded(intrusion, 5), mirrored=False,
                simulated=False,
            )  # fmt: skip
            return ActionResult(Verdict(False, "blocked_opening"), metrics)
    result = rollout_and_judge(plan_pour, judge_pour, world, lift, on_tick)
    if result.verdict.reason != "missed_target":
        return result
    mirrored = functools.partial(plan_pour, mirrored=True)
    again = rollout_and_judge(mirrored, judge_pour, world, lift, on_tick)
    return replace(again, simulated_steps=result.simulated_steps + again.simulated_steps)


POUR = Action("pour", plan_pour, judge_pour, run=run_pour)
