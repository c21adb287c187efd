"""``pour``: bring the mouth's lip over the target glass, then tip the object about the lip.

Motion (world frame, from the lifted snapshot), as a person pours: rise until the object's
lowest point clears the glass rim; travel, turning about the vertical so that the tilt axis
(horizontal, see :func:`tilt_axis`) lies along world x, to the pose where the lip (the point of
the mouth's rim that goes lowest as the object tips, :func:`lip_point`) hangs over the glass,
``pour_lip_from_centre_m`` short of its axis; tip following ``pour_profile`` while the hand moves
so that the lip stays over that spot; shake out the last of the contents, ``pour_shakes``
times ``pour_shake_m`` there and back along the stream's direction (frictionless particles
resting on a can's flat lid beside its mouth stay there at any tilt, where a liquid would run
out: the shake lets them fall, as a person shakes out a can); hold ``pour_pause_s``.

Tipping about the lip. With ``R(t) = R_x(s t) R_z(yaw)`` (``s`` the sense), ``l`` the lip and
``g`` the grasp point in the lifted state, and ``L(t)`` the lip's target, the grasp point goes to
``g(t) = L(t) + R(t) (g - l)``. ``L(t)`` keeps its horizontal place; its height is the lowest
that keeps every point of the held object and of the hand ``pour_glass_clearance_m`` above the
glass rim wherever it is over the glass (within its outer radius plus that clearance) and above
the table, and the lip itself ``pour_height_above_rim_m`` above the rim (:func:`lip_heights`).
At small tilts the wall below the lip hangs over the glass and holds the lip higher; the lip
sinks as the tilt grows, no faster than ``pour_lip_descent_m_per_deg``. So the lip is over the
glass from before anything can leave the mouth until the end; at full tilt it rises, before
the shake, by what the shake's reach on either side needs.

Variants. A tilt about one axis can go either way, and the axis itself may be the rule's or
the horizontal one square to it: four :data:`VARIANTS`. Of the two senses, the *planned* one
keeps the hand above the stream: the one in which, at ``aim_check_deg`` of tilt, the palm
stands higher above the mouth (:func:`tilt_sense`). Each variant is scored by how far it tips
before some gripper point would enter the stream (a column of ``pour_stream_radius_m`` just
ahead of the lip, from ``pour_stream_from_deg`` on: :func:`clear_tilt`); the furthest is
carried out, the full profile, and physics shows where the contents go. If that pour misses or
spills (and the grasp is neither dropped nor blocking the mouth), the next variant is rolled
out from the lifted snapshot; ``metrics["variant"]`` says which was used.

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
- ``spilled``: more than ``pour_max_spilled_fraction`` of the contents left the object during
  the pour and ended outside the glass (on the table, the hand, the floor);
- ``missed_target``: fewer than ``pour_min_fraction`` of the contents ended in the glass;
- ``ok``: most of what left landed in the glass.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, replace

import numpy as np
from scipy.spatial.transform import Rotation

from graspsim.assets.objects import get_object
from graspsim.config import ActionConfig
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

RETRIED = ("missed_target", "spilled")  # outcomes the next variant may do better on
# The ways to tip a held object, in the order tried: about the rule's axis (tilt_axis) in the
# planned sense, then mirrored; about the horizontal axis square to it, planned, then mirrored.
VARIANTS = ("planned", "mirrored", "turned", "turned_mirrored")


@dataclass
class PourMetrics(Metrics):
    """What a pour measured; None where it was not simulated (a blocked mouth at ``fast``)."""

    blocked_opening: bool
    opening_intrusion_m: float  # depth of the deepest gripper point in the mouth's cylinder
    mirrored: bool  # tipped in the sense opposite to the planned one
    variant: str = VARIANTS[0]  # which of VARIANTS was carried out
    clear_tilt_deg: float | None = None  # the tilt up to which the hand is out of the stream
    simulated: bool = True
    tilt_deg: float | None = None  # the most the object tilted
    particles: int | None = None
    particles_poured: int | None = None  # in the glass at the end
    particles_spilled: int | None = None  # left the object in the pour, not in the glass
    poured_fraction: float | None = None
    spilled_fraction: float | None = None
    lip_rise_m: float | None = None  # how much higher the lip started than it ended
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


# The mouth check's sampling: at most this far between points along a box's axis. Five points
# an axis alone leave 50 mm between them on the Franka hand's 204 mm palm, so a palm lying
# right over a can's 14 mm mouth cylinder fell between them (``not blocked``, intrusion
# -7.4 mm; 2.1 mm in at 25 mm spacing, 6.6 mm at 4 mm).
MOUTH_POINT_SPACING_M = 0.004


def gripper_points_world(
    world: HandWorld, per_axis: int = 5, spacing_m: float | None = None
) -> np.ndarray:
    """Points filling every gripper collision box, in world, in the current state: ``per_axis``
    an axis, or, with ``spacing_m``, at least as many as keep them that close (the ``per_axis``
    grid among them when ``per_axis`` is 5)."""
    m, d = world.model, world.data
    points = []
    for geom in np.flatnonzero(world.is_gripper_geom & (m.geom_contype > 0)):
        counts = [per_axis] * 3
        if spacing_m is not None:  # 4 k + 1 points: the 5-point grid is a subset
            cells = np.ceil(2.0 * m.geom_size[geom] / (4 * spacing_m)).astype(int)
            counts = [max(per_axis, 4 * int(c) + 1) for c in cells]
        axes = [np.linspace(-1.0, 1.0, n) for n in counts]
        unit = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
        local = unit * m.geom_size[geom]
        rotation = d.geom_xmat[geom].reshape(3, 3)
        points.append(local @ rotation.T + d.geom_xpos[geom])
    return np.vstack(points)


def gripper_points_object_frame(
    world: HandWorld, per_axis: int = 5, spacing_m: float | None = None
) -> np.ndarray:
    """:func:`gripper_points_world`, in the object frame."""
    world_to_object = np.linalg.inv(world.object_pose_world())
    points = gripper_points_world(world, per_axis, spacing_m)
    return points @ world_to_object[:3, :3].T + world_to_object[:3, 3]


def held_points_world(world: HandWorld) -> np.ndarray:
    """The object's hull vertices and the gripper's points, in world, in the current state:
    what must stay clear of the glass and the table as the object tips."""
    transform = world.object_pose_world()
    outline = world.record.outline_vertices @ transform[:3, :3].T + transform[:3, 3]
    return np.vstack([outline, gripper_points_world(world)])


def _mouth_coordinates(world: HandWorld, inset_m: float) -> tuple[np.ndarray, np.ndarray, float]:
    """Gripper points in the mouth's cylinder coordinates: (along the normal from the rim
    plane, radial distance from the axis, the cylinder's radius)."""
    opening = world.record.require_opening()
    points = gripper_points_object_frame(world, spacing_m=MOUTH_POINT_SPACING_M)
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


def lip_point(world: HandWorld, opening: np.ndarray, normal: np.ndarray, turn: Rotation):
    """The lip (world): the point of the mouth's inner rim lowest once ``turn`` has tipped
    the object (for a tilt about a fixed horizontal axis the same point leads at every tilt
    below 180 degrees, so ``turn`` is taken at 90)."""
    radius = world.record.require_opening().inner_radius_m
    first = np.cross(normal, [1.0, 0.0, 0.0])
    if np.linalg.norm(first) < 0.1:
        first = np.cross(normal, [0.0, 1.0, 0.0])
    first /= np.linalg.norm(first)
    second = np.cross(normal, first)
    angles = np.linspace(0.0, 2 * np.pi, 72, endpoint=False)
    rim = opening + radius * (np.outer(np.cos(angles), first) + np.outer(np.sin(angles), second))
    return rim[np.argmin(turn.apply(rim - opening)[:, 2])]


def tilt_profile(settings: ActionConfig, tick_s: float) -> np.ndarray:
    """The tilt (degrees) at each tick of the tipping: ``pour_profile``'s knots, linear between
    them, smoothed by a moving average over ``pour_profile_smoothing_s`` (so that the tilt
    starts and ends at rest); one entry per tick, the last at the full tilt."""
    times, tilts = np.asarray(settings.pour_profile, dtype=float).T
    width = max(1, int(round(settings.pour_profile_smoothing_s / tick_s)))
    ticks = np.arange(-width, int(np.ceil(times[-1] / tick_s)) + width + 1) * tick_s
    smooth = np.convolve(np.interp(ticks, times, tilts), np.ones(width) / width, mode="valid")
    return smooth[np.flatnonzero(smooth > 1e-9)[0] :]


def lip_height(
    relative: np.ndarray, turn: Rotation, lip_xy: np.ndarray, settings: ActionConfig
) -> float:
    """The lowest lip height (world z) at ``turn`` with the lip over ``lip_xy`` that keeps the
    held points (``relative``: world offsets from the lip in the lifted state) clear of the
    glass and the table, and the lip above the rim (module docstring)."""
    _, rim_height = target_glass()
    outer_radius = get_object(TARGET_GLASS_OBJECT).require_opening().outer_radius_m
    footprint = outer_radius + settings.pour_glass_clearance_m
    rim_z = TABLE_TOP_Z + rim_height
    offsets = turn.apply(relative)
    over = np.linalg.norm(lip_xy + offsets[:, :2] - TARGET_GLASS_CENTER[:2], axis=1)
    need = TABLE_TOP_Z + settings.pour_glass_clearance_m - offsets[:, 2].min()
    if (over <= footprint).any():
        need = max(
            need, rim_z + settings.pour_glass_clearance_m - offsets[over <= footprint, 2].min()
        )
    return max(rim_z + settings.pour_height_above_rim_m, need)


def lip_heights(
    relative: np.ndarray, turns: list[Rotation], lip_xy: np.ndarray, settings: ActionConfig
) -> np.ndarray:
    """:func:`lip_height` at each of ``turns``, then raised where needed so that it never
    sinks faster than ``pour_lip_descent_m_per_deg`` per degree of the turns' grid."""
    heights = np.array([lip_height(relative, turn, lip_xy, settings) for turn in turns])
    # An upper envelope of slope ``descent`` per step: a kink becomes a ramp, never a jump.
    steps = np.arange(len(turns))
    descent = settings.pour_lip_descent_m_per_deg * 180.0 / max(len(turns) - 1, 1)
    return np.max(heights[None, :] - descent * np.abs(steps[:, None] - steps[None, :]), axis=1)


def clear_tilt(
    relative: np.ndarray,
    turns: list[Rotation],
    tilts: np.ndarray,
    lip_xy: np.ndarray,
    facing: np.ndarray,
    heights: np.ndarray,
    settings: ActionConfig,
) -> float:
    """How far the object may tip with the hand out of the stream's way (degrees). The stream
    leaves over the lip towards ``facing`` (horizontal, unit) and falls into the glass: no
    gripper point (``relative``: world offsets from the lip in the lifted state) may lie in
    the vertical cylinder of radius ``r = pour_stream_radius_m`` just ahead of the lip (its
    axis ``r`` along ``facing`` from the lip), between the glass rim and ``r`` below the lip.
    Checked from ``pour_stream_from_deg`` on (the contents may leave from there); the answer is
    the last tilt of ``tilts`` before the first that fails."""
    _, rim_height = target_glass()
    rim_z = TABLE_TOP_Z + rim_height
    radius = settings.pour_stream_radius_m
    axis_xy = lip_xy + radius * facing[:2]
    cleared = float(tilts[0])
    for turn, tilt, height in zip(turns, tilts, heights, strict=True):
        if tilt >= settings.pour_stream_from_deg:
            points = turn.apply(relative) + [*lip_xy, height]
            radial = np.linalg.norm(points[:, :2] - axis_xy, axis=1)
            below_lip = (points[:, 2] < height - radius) & (points[:, 2] > rim_z)
            if ((radial <= radius) & below_lip).any():
                return cleared
        cleared = float(tilt)
    return cleared


def plan_pour(
    world: HandWorld, lift: LiftResult, variant: int = 0, *, shaken: bool = True
) -> ActionPlan:
    """The pour from the current (lifted) state, tipped as ``VARIANTS[variant]`` says;
    ``shaken=False`` leaves out the shake at full tilt (the arm's pour, :mod:`graspsim.plan`)."""
    settings = world.config.actions
    shakes = settings.pour_shakes if shaken else 0
    plan = ActionPlan(begin_schedule(world, lift))
    schedule = plan.schedule
    plan.info["blocked"] = blocks_opening(
        world, settings.mouth_inset_m, settings.clearance_height_m
    )
    plan.info["intrusion"] = opening_intrusion(
        world, settings.mouth_inset_m, settings.clearance_height_m
    )
    grasp = world.data.site_xpos[world.grasp_site].copy()
    opening, normal = opening_world(world)

    axis = tilt_axis(world, opening)
    if VARIANTS[variant].startswith("turned"):
        axis = np.cross([0.0, 0.0, 1.0], axis)
    yaw = -float(np.arctan2(axis[1], axis[0]))  # turns ``axis`` onto +x
    sense = tilt_sense(world, yaw, opening, settings.aim_check_deg)
    mirrored = VARIANTS[variant].endswith("mirrored")
    if mirrored:
        sense = -sense
    plan.info["mirrored"] = mirrored
    plan.info["variant"] = VARIANTS[variant]

    def turn(tilt_deg: float) -> Rotation:
        return _turn(yaw, sense * np.radians(tilt_deg))

    lip = lip_point(world, opening, normal, turn(90.0))
    # The side the tipped mouth faces: the stream leaves the lip that way, so the lip waits
    # short of the glass's axis on the other side.
    facing = turn(90.0).apply(normal)
    facing[2] = 0.0
    facing /= max(float(np.linalg.norm(facing)), 1e-9)
    lip_xy = TARGET_GLASS_CENTER[:2] - settings.pour_lip_from_centre_m * facing[:2]
    grid = np.linspace(0.0, settings.pour_tilt_deg, int(round(settings.pour_tilt_deg)) + 1)
    turns = [turn(t) for t in grid]
    held = held_points_world(world) - lip
    heights = lip_heights(held, turns, lip_xy, settings)
    # The shake's reach on either side may bring the held object over the glass's rim: rise
    # first by what that needs (at full tilt, so the stream only lengthens).
    there = np.zeros(6)
    there[:2] = settings.pour_shake_m * facing[:2]
    shake_rise = 0.0
    if shakes:
        reach = [lip_height(held, turns[-1], lip_xy + s * there[:2], settings) for s in (1, -1)]
        shake_rise = max(0.0, max(reach) - heights[-1])
    plan.info["lip_rise"] = float(heights[0] - heights[-1])
    plan.info["lip_xy"] = lip_xy
    # How far it tips before the hand would be in the stream: what orders the variants.
    plan.info["clear_tilt"] = clear_tilt(
        gripper_points_world(world) - lip, turns, grid, lip_xy, facing, heights, settings
    )

    def grasp_at(tilt_deg: float) -> np.ndarray:
        lip_target = np.array([*lip_xy, np.interp(tilt_deg, grid, heights)])
        return lip_target + turn(tilt_deg).apply(grasp - lip)

    start = grasp_at(0.0)
    # Rise so the lowest point clears the glass rim, travel turning, lower onto the start.
    _, rim_height = target_glass()
    clearance = rim_height + settings.pour_rim_clearance_m - lowest_point_height(world)
    rise = max(0.0, clearance, start[2] - grasp[2])
    speed, shortest = settings.move_speed_m_s, settings.min_move_s
    schedule.move(np.array([0, 0, rise, 0, 0, 0]), travel_time(rise, speed, shortest))
    travel = np.zeros(6)
    travel[:2] = start[:2] - grasp[:2]
    travel[5] = yaw  # turn the tilt axis onto world x on the way
    # Timed by its turn as well as its distance: at the distance's pace a quarter turn took
    # 0.5 s (up to 3.6 rad/s), and short pads (the Franka hand's, the 2F-85's) let the can
    # slide out of them in it at the 2 ms step (docs/grippers.md, "The side pour").
    seconds = travel_time(float(np.linalg.norm(travel[:2])), speed, shortest)
    schedule.move(travel, max(seconds, abs(yaw) / settings.turn_speed_rad_s))
    lower = start[2] - (grasp[2] + rise)
    if lower < -1e-3:
        schedule.move(np.array([0, 0, lower, 0, 0, 0]), travel_time(lower, speed, shortest))
    plan.mark("tilt")
    plan.mark("contents_on")  # upright and still until here: the contents only ride along
    base = schedule.last_mount.copy()
    base[:3] -= start  # mount target = base + grasp point, while the turn is the tilt's
    rows = []
    for tilt_deg in tilt_profile(settings, schedule.tick_s):
        row = base.copy()
        row[:3] += grasp_at(tilt_deg)
        row[3] += sense * np.radians(tilt_deg)
        rows.append(row)
    schedule.follow(np.array(rows))
    plan.mark("shake")
    if shake_rise > 0.0:
        up = np.array([0.0, 0.0, shake_rise, 0.0, 0.0, 0.0])
        schedule.move(up, travel_time(shake_rise, speed, shortest))
    for _ in range(shakes):
        schedule.move(there, settings.pour_shake_s)
        schedule.move(-2 * there, 2 * settings.pour_shake_s)
        schedule.move(there, settings.pour_shake_s)
    plan.mark("pause")
    schedule.hold(settings.pour_pause_s)
    plan.decided = _ParticlesSettled(plan.marks["shake"], plan.marks["pause"], schedule.tick_s)
    return plan


class _ParticlesSettled:
    """Decided, once the tilt is over, when the counts can no longer cross a threshold. A
    particle is *in* when it lies inside the glass and cannot climb above its rim any more
    (energy bound ``z + v^2 / 2g < rim``); *spilled* when it is outside both the object and the
    glass and either under that bound outside the glass's footprint or at rest; *staying* when
    it is at rest inside the object once the shake is over (while it lasts, one at rest may
    still be shaken out). The rest may still go anywhere.
    Valid for sure when enough are in and even all the rest spilling would stay within the
    spill bound; invalid for sure when too many spilled, or too few are in even if all the rest
    got in."""

    def __init__(self, from_tick: int, still_from_tick: int, tick_s: float) -> None:
        self.from_tick, self.still_from_tick, self.tick_s = from_tick, still_from_tick, tick_s
        self.previous: np.ndarray | None = None

    def __call__(self, world: HandWorld, trace: Trace, tick: int) -> bool:
        n = world.n_particles
        if not n:
            return False
        positions = world.particle_positions().copy()
        previous, self.previous = self.previous, positions
        if tick < self.from_tick or previous is None:
            return False
        settings = world.config.actions
        speed = np.linalg.norm(positions - previous, axis=1) / self.tick_s
        _, rim_height = target_glass()
        gravity = float(np.linalg.norm(world.model.opt.gravity))
        trapped = positions[:, 2] - TABLE_TOP_Z + speed**2 / (2 * gravity) < rim_height
        at_rest = speed < world.config.fast.rest_speed_m_s
        in_glass = particles_in_glass(positions)
        in_object = world.particles_in_object()
        inside = int((trapped & in_glass).sum())
        spilled = int((~in_object & ~in_glass & (trapped | at_rest)).sum())
        staying = int((in_object & at_rest).sum()) if tick >= self.still_from_tick else 0
        undecided = n - inside - spilled - staying
        need_in = np.ceil(settings.pour_min_fraction * n - 1e-9)
        most_spilled = np.floor(settings.pour_max_spilled_fraction * n + 1e-9)
        sure_valid = inside >= need_in and spilled + undecided <= most_spilled
        sure_invalid = spilled > most_spilled or inside + undecided < need_in
        return bool(sure_valid or sure_invalid)


def judge_pour(trace: Trace, plan: ActionPlan, world: HandWorld) -> ActionResult:
    settings = world.config.actions
    n = trace.n_particles
    poured = int(particles_in_glass(trace.particles[-1]).sum()) if n else 0
    # What the lift's tugs splashed out before the pour began is not the pour's doing.
    spilled = max(0, int(trace.particles_out[-1]) - poured - trace.out_at_start) if n else 0
    fraction = poured / n if n else 0.0
    spilled_fraction = spilled / n if n else 0.0
    held = np.asarray(trace.held)
    tilts = trace.tilt_deg()
    kept = np.flatnonzero(held)
    drop_tick = (kept[-1] + 1 if len(kept) else 0) if not held[-1] else None
    metrics = PourMetrics(
        blocked_opening=bool(plan.info["blocked"]),
        opening_intrusion_m=rounded(plan.info["intrusion"], 5),
        mirrored=bool(plan.info["mirrored"]),
        variant=str(plan.info["variant"]),
        clear_tilt_deg=rounded(plan.info["clear_tilt"], 1),
        tilt_deg=rounded(tilts.max(), 2),
        particles=n,
        particles_poured=poured,
        particles_spilled=spilled,
        poured_fraction=rounded(fraction, 3),
        spilled_fraction=rounded(spilled_fraction, 3),
        lip_rise_m=rounded(plan.info["lip_rise"], 4),
        held=bool(held[-1]),
        # the tilt from which on the pads never again both held it (NaN: still held at the end)
        drop_tilt_deg=float("nan") if drop_tick is None else rounded(tilts[drop_tick], 2),
    )
    if metrics.blocked_opening:
        return ActionResult(Verdict(False, "blocked_opening"), metrics)
    if not metrics.held:
        return ActionResult(Verdict(False, "dropped"), metrics)
    if spilled_fraction > settings.pour_max_spilled_fraction + 1e-9:
        return ActionResult(Verdict(False, "spilled"), metrics)
    if fraction < settings.pour_min_fraction - 1e-9:
        return ActionResult(Verdict(False, "missed_target"), metrics)
    return ActionResult(Verdict(True, "ok"), metrics)


def variant_order(world: TrialWorld, lift: LiftResult) -> list[int]:
    """The indices of :data:`VARIANTS`, those that may tip furthest with the hand out of the
    stream first (:func:`clear_tilt`), in their own order among equals."""
    tilts = []
    for variant in range(len(VARIANTS)):
        restore_lifted(world, lift)
        tilts.append(plan_pour(world, lift, variant).info["clear_tilt"])
    return sorted(range(len(VARIANTS)), key=lambda v: -round(tilts[v]))


def run_pour(
    world: TrialWorld, lift: LiftResult, on_tick: TickCallback | None = None
) -> ActionResult:
    """Pour in the variant that tips furthest with the hand out of the stream; if that misses
    the glass or spills, once more in the next (the result counts the steps of both)."""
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
    first, *others = variant_order(world, lift)
    planned = functools.partial(plan_pour, variant=first)
    result = rollout_and_judge(planned, judge_pour, world, lift, on_tick)
    if result.verdict.reason not in RETRIED or not others:
        return result
    retried = functools.partial(plan_pour, variant=others[0])
    again = rollout_and_judge(retried, judge_pour, world, lift, on_tick)
    return replace(again, simulated_steps=result.simulated_steps + again.simulated_steps)


POUR = Action("pour", plan_pour, judge_pour, run=run_pour)
