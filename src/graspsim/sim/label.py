"""Labelling one grasp: validate the request, run the lift trial, return the JSON-ready result.

This is what ``graspsim trial`` calls; the dataset generator calls the same functions in bulk.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from graspsim.assets.gripper import OPEN_CTRL
from graspsim.assets.objects import ObjectRecord, get_object
from graspsim.config import DEFAULT, Config
from graspsim.errors import InputError
from graspsim.frames import normalize_pose7
from graspsim.sampling.width import closing_width
from graspsim.scene.hand_world import TrialWorld, object_to_world
from graspsim.sim.actions import ACTIONS as ROLLOUTS
from graspsim.sim.trial import run_lift

ACTIONS = ("lift", *ROLLOUTS)
MAX_OPENING_M = 2 * OPEN_CTRL


def parse_actions(text: str) -> list[str]:
    """``"lift"``, an action, a comma list, or ``"all"`` (the five). Unknown names: InputError."""
    names = list(ROLLOUTS) if text == "all" else [n.strip() for n in text.split(",") if n.strip()]
    unknown = [n for n in names if n not in ACTIONS]
    if unknown or not names:
        raise InputError(
            f"unknown action {', '.join(unknown) or text!r} (choose from {', '.join(ACTIONS)}, all)"
        )
    return names


def check_grasp(record: ObjectRecord, pose: np.ndarray) -> np.ndarray:
    """Normalise the quaternion; refuse NaN, a zero quaternion or a grasp wider than the opening."""
    pose = normalize_pose7(pose)
    width, too_wide = closing_width(record.mesh, pose, MAX_OPENING_M)
    if too_wide:
        raise InputError(
            f"the object is wider than the gripper opens ({1000 * MAX_OPENING_M:.0f} mm) "
            "along this grasp's closing axis"
        )
    return pose


def video_camera(world: TrialWorld, grasp_world: np.ndarray):
    """The view of a grasp's video: beside the object and the grasp, from 150 degrees."""
    from graspsim.render import orbit_camera

    centre = (world.start_object_pose_world()[:3, 3] + grasp_world[:3, 3]) / 2
    centre[2] += 0.05
    extent = max(0.25, float(max(world.record.extents_m)) * 1.8)
    return orbit_camera(centre, extent, azimuth=150.0, elevation=-18.0)


def label_in_world(
    world: TrialWorld,
    pose: np.ndarray,
    actions: Sequence[str],
    on_tick: Callable[[TrialWorld], None] | None = None,
    *,
    video: str | Path | None = None,
) -> dict[str, dict[str, Any]]:
    """Labels of one checked grasp (pose7, object frame) for ``lift`` and each of ``actions``.

    The bulk entry point (datasets call it per grasp on a world built once per object): the
    grasp is simulated once and each action rolls out from the lifted snapshot whenever the
    object is still held (``lift_failed`` otherwise: it was not held at all). Returns
    ``{action: {"valid", "reason", "metrics"}}`` with ``lift`` first. ``video``: also film the
    lift and every rollout to this mp4.
    """
    if video is None:
        return _label(world, pose, actions, on_tick)
    from graspsim.render import VideoRecorder

    camera = video_camera(world, object_to_world(world, pose))
    tick_s = world.config.trial.control_period_steps * world.model.opt.timestep
    recorder = VideoRecorder(world.model, tick_s, camera)

    def film(w: TrialWorld) -> None:
        recorder.on_tick(w.data, w.model)
        if on_tick is not None:
            on_tick(w)

    try:
        results = _label(world, pose, actions, film)
        if not recorder.frames:  # judged before any physics (collision): show the pose
            world.place_gripper(object_to_world(world, pose))
            world.set_state(world.start_state)
            recorder.capture(world.data, world.model)
        recorder.write(video)
    finally:
        recorder.close()
    return results


def _label(
    world: TrialWorld,
    pose: np.ndarray,
    actions: Sequence[str],
    on_tick: Callable[[TrialWorld], None] | None,
) -> dict[str, dict[str, Any]]:
    record = world.record
    lift = run_lift(world, pose, on_tick=on_tick)
    results = {"lift": lift.to_dict()}
    # The lift's own slip and turn travel with every action, so users can still filter strictly.
    strict = {
        "lift_valid": lift.verdict.valid,
        "lift_slip_m": lift.metrics["slip_m"],
        "lift_rotation_deg": lift.metrics["rotation_deg"],
    }
    for name in actions:
        if name == "lift":
            continue
        if name == "pour" and record.opening is None:
            # A property of the object, whatever the grasp: nothing to pour from.
            results[name] = {"valid": False, "reason": "no_opening", "metrics": {}}
            continue
        if not lift.held:
            results[name] = {"valid": False, "reason": "lift_failed", "metrics": {}}
            continue
        before = world.rollout_steps
        results[name] = ROLLOUTS[name](world, lift, on_tick).to_dict()
        results[name]["metrics"].update(strict)
        results[name]["metrics"]["simulated_steps"] = world.rollout_steps - before
    return results


def label_grasp(
    object_name: str | ObjectRecord,
    pose: Any,
    actions: str = "lift",
    *,
    video: str | Path | None = None,
    config: Config = DEFAULT,
    world: TrialWorld | None = None,
) -> dict[str, Any]:
    """Simulate ``pose`` (object frame) on the object and judge it for the asked actions.

    The checked entry point of ``graspsim trial``: ``actions`` is parsed, the pose checked
    (a grasp wider than the opening is refused), and ``video`` rendered if asked.
    """
    record = object_name if isinstance(object_name, ObjectRecord) else get_object(object_name)
    wanted = parse_actions(actions)
    pose = check_grasp(record, np.asarray(pose, dtype=float))
    world = world or TrialWorld.build(record, config)
    results = label_in_world(world, pose, wanted, video=video)
    return {
        "object": record.name,
        "pose": [round(float(v), 6) for v in pose],
        "results": {"lift": results["lift"], **{n: results[n] for n in wanted if n != "lift"}},
    }
