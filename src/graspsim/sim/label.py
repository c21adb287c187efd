"""Labelling one grasp: validate the request, run the lift trial, return the JSON-ready result.

This is what ``graspsim trial`` calls; the dataset generator calls the same functions in bulk.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from graspsim.assets.grippers import DEFAULT_GRIPPER, GripperSpec
from graspsim.assets.objects import ObjectRecord, get_object
from graspsim.config import DEFAULT, Config, LiftCriteria
from graspsim.errors import InputError
from graspsim.frames import normalize_pose7
from graspsim.sampling.width import closing_width
from graspsim.scene import TARGET_GLASS_CENTER
from graspsim.scene.hand_world import TrialWorld, object_to_world
from graspsim.scene.staging import staging_record
from graspsim.sim.actions import ACTIONS, parse_actions
from graspsim.sim.results import ActionResult, LabelResult, Verdict
from graspsim.sim.trial import run_lift

if TYPE_CHECKING:  # perturb labels through this module: imported where it is called
    from graspsim.sim.perturb import Perturbation, RobustTally


def check_grasp(record: ObjectRecord, pose: np.ndarray, gripper: GripperSpec) -> np.ndarray:
    """Normalise the quaternion; refuse NaN, a zero quaternion or a grasp wider than the opening."""
    pose = normalize_pose7(pose)
    width, too_wide = closing_width(record.mesh, pose, gripper.max_opening_m)
    if too_wide:
        raise InputError(
            f"the object is wider than the gripper opens ({1000 * gripper.max_opening_m:.0f} mm) "
            "along this grasp's closing axis"
        )
    return pose


def video_camera(world: TrialWorld, grasp_world: np.ndarray, actions: Sequence[str] = ()):
    """The view of a grasp's video: beside the object and the grasp, from 150 degrees; with a
    pour among ``actions``, beside the target glass too (the contents' end is the label)."""
    from graspsim.render import orbit_camera

    centre = (world.start_object_pose_world()[:3, 3] + grasp_world[:3, 3]) / 2
    extent = max(0.25, float(max(world.record.extents_m)) * 1.8)
    if "pour" in actions and world.record.opening is not None:
        centre = (centre + TARGET_GLASS_CENTER) / 2
        extent += float(np.linalg.norm(TARGET_GLASS_CENTER[:2] - centre[:2]))
    centre[2] += 0.05
    return orbit_camera(centre, extent, azimuth=150.0, elevation=-18.0)


def label_in_world(
    world: TrialWorld,
    pose: np.ndarray,
    actions: Sequence[str],
    on_tick: Callable[[TrialWorld], None] | None = None,
    *,
    video: str | Path | None = None,
    lift_criteria: LiftCriteria | None = None,
) -> LabelResult:
    """Labels of one checked grasp (pose7, object frame) for ``lift`` and each of ``actions``.

    The bulk entry point (datasets call it per grasp on a world built once per object): the
    grasp is simulated once and each action rolls out from the lifted snapshot whenever the
    object is still held (``lift_failed`` otherwise: it was not held at all). ``video``: also
    film the lift and every rollout to this mp4. ``lift_criteria``: judge the lift by these
    instead of the world's config (a perturbed world's, :mod:`graspsim.sim.perturb`).
    """
    if video is None:
        return _label(world, pose, actions, on_tick, lift_criteria)
    recorder = _recorder(world, pose, actions)

    def film(w: TrialWorld) -> None:
        recorder.on_tick(w.data, w.model)
        if on_tick is not None:
            on_tick(w)

    try:
        results = _label(world, pose, actions, film, lift_criteria)
        if not recorder.frames:  # judged before any physics (collision): show the pose
            world.place_gripper(object_to_world(world, pose))
            world.set_state(world.start_state)
            recorder.capture(world.data, world.model)
        recorder.write(video)
    finally:
        recorder.close()
    return results


def _recorder(world: TrialWorld, pose: np.ndarray, actions: Sequence[str]):
    """The video recorder of a grasp's rollouts, at the view of :func:`video_camera`."""
    from graspsim.render import VideoRecorder

    camera = video_camera(world, object_to_world(world, pose), actions)
    tick_s = world.config.trial.control_period_steps * world.model.opt.timestep
    return VideoRecorder(world.model, tick_s, camera)


def _outcomes(labels: LabelResult) -> str:
    """``lift ok, pour missed_target (5/16 in the glass)``: a caption of one world's labels."""
    parts = []
    for name, verdict in labels.verdicts().items():
        metrics = labels.actions[name].metrics if name in labels.actions else None
        poured = getattr(metrics, "particles_poured", None)
        of = getattr(metrics, "particles", None)
        counted = f" ({poured}/{of} in the glass)" if poured is not None else ""
        parts.append(f"{name} {verdict.reason}{counted}")
    return ", ".join(parts)


def filmed_robust_labels(
    world: TrialWorld, pose: np.ndarray, actions: Sequence[str], video: str | Path
) -> tuple[LabelResult, RobustTally]:
    """The nominal labels and the perturbed worlds' tally of one checked grasp, every rollout
    filmed one after another into ``video``, each captioned with its world and outcomes (the
    picture of a borderline grasp: ``trial --perturb K --video``)."""
    from graspsim.sim.perturb import robust_labels

    recorder = _recorder(world, pose, actions)

    def film(w: TrialWorld) -> None:
        recorder.on_tick(w.data, w.model)

    first = 0

    def caption(perturbation: Perturbation, result: LabelResult) -> None:
        nonlocal first
        recorder.caption(first, f"perturbed world {perturbation.index}: {_outcomes(result)}")
        first = len(recorder.frames)

    try:
        labels = _label(world, pose, actions, film, None)
        recorder.caption(0, f"nominal: {_outcomes(labels)}")
        first = len(recorder.frames)
        tally = robust_labels(
            world, pose, actions, world.config.perturbation, nominal=labels, on_tick=film,
            on_world=caption,
        )  # fmt: skip
        recorder.write(video)
    finally:
        recorder.close()
    return labels, tally


def decided_by_object(record: ObjectRecord, action: str) -> str | None:
    """Why every grasp of ``record`` fails ``action`` before any rollout, or None where physics
    decides grasp by grasp: an object without a mouth pours from no grasp (``no_opening``)."""
    if action == "pour" and record.opening is None:
        return "no_opening"
    return None


def _label(
    world: TrialWorld,
    pose: np.ndarray,
    actions: Sequence[str],
    on_tick: Callable[[TrialWorld], None] | None,
    lift_criteria: LiftCriteria | None = None,
) -> LabelResult:
    lift = run_lift(world, pose, on_tick=on_tick, criteria=lift_criteria)
    results: dict[str, ActionResult] = {}
    for name in actions:
        if name == "lift":
            continue
        decided = decided_by_object(world.record, name)
        if decided is not None:
            results[name] = ActionResult(Verdict(False, decided))
        elif not lift.held:
            results[name] = ActionResult(Verdict(False, "lift_failed"))
        else:
            results[name] = ACTIONS[name](world, lift, on_tick)
    return LabelResult(lift, results)


def label_grasp(
    object_name: str | ObjectRecord,
    pose: Any,
    actions: str = "lift",
    *,
    video: str | Path | None = None,
    config: Config = DEFAULT,
    gripper: GripperSpec = DEFAULT_GRIPPER,
    world: TrialWorld | None = None,
) -> dict[str, Any]:
    """Simulate ``pose`` (object frame) on the object and judge it for the asked actions.

    The object stands where ``config.staging`` says (``auto``: resolved for it and ``gripper``
    here); the JSON's ``"staging"`` tells where (:func:`~graspsim.scene.staging.staging_record`).

    The checked entry point of ``graspsim trial``, and its JSON (``"gripper"``: the hand's
    name): ``actions`` is parsed, the pose checked (a grasp wider than ``gripper`` opens is
    refused; a ``world`` given brings its own hand), and ``video`` rendered if asked.
    With ``config.perturbation.trials`` K > 0, the grasp is also labelled in up to K perturbed
    worlds (:mod:`graspsim.sim.perturb`; each action only until its robust verdict is decided,
    unless ``perturbation.adaptive`` is off) and each action's result (``lift`` too) gains
    ``"robust"``: ``{"trials", "max_trials", "successes", "rate", "valid", "interval",
    "reasons"}`` (``trials``: the worlds rolled out, of ``max_trials`` K); the nominal label is
    unchanged.
    """
    record = object_name if isinstance(object_name, ObjectRecord) else get_object(object_name)
    wanted = parse_actions(actions)
    gripper = world.gripper if world is not None else gripper  # a world given: its hand
    pose = check_grasp(record, np.asarray(pose, dtype=float), gripper)
    if world is None:
        from graspsim.sampling.staging import resolve_staging

        staged = resolve_staging(record, config, (gripper,))
        world = TrialWorld.build(record, staged, gripper=gripper)
    tally: RobustTally | None = None
    if world.config.perturbation.trials > 0 and video is not None:
        labels, tally = filmed_robust_labels(world, pose, wanted, video)
    else:
        labels = label_in_world(world, pose, wanted, video=video)
        if world.config.perturbation.trials > 0:
            from graspsim.sim.perturb import robust_labels

            tally = robust_labels(world, pose, wanted, world.config.perturbation, nominal=labels)
    results = labels.to_dict()
    if tally is not None:
        for name, rate in tally.rates().items():
            results[name]["robust"] = rate.to_dict()
    return {
        "object": record.name,
        "gripper": gripper.name,
        "pose": [round(float(v), 6) for v in pose],
        "staging": staging_record(record, world.config.staging),
        "results": {"lift": results["lift"], **{n: results[n] for n in wanted if n != "lift"}},
    }
