"""The application phase (the paper's Sec. III-C): grasps of an object, filtered and ranked by F.

For an object (built-in or imported) and an action: sample ``n`` antipodal grasps, compute
their features, let the vote of the three classify them, keep those at least two of three call
valid, and rank them by the mean ``P(valid)`` of the three (the soft vote's score). With
``verify``, physics labels the top ``k`` (``graspsim.sim.label.label_grasp``, the very trial a
dataset runs) and the report says how many it confirms. With a ``perturbation`` too, each pick
is also labelled in its K perturbed worlds (``graspsim.sim.perturb.robust_labels``, what
``trial --perturb K`` runs) and gains ``physics.robust``: ``{trials, successes, rate, valid,
interval, reasons}``; the report adds how many are robustly valid and their mean rate.

An action is rolled out only from a grasp that held the object up (``lift_failed`` otherwise),
so when the model also learnt ``lift`` a grasp must pass both votes, and its score is the smaller
of its two scores: a grasp F thinks would pour well, were it held, but would not hold, is not
offered. (A lift that held but slipped a little is invalid for ``lift`` yet may still pour: the
rare valid grasp this gate drops is the price of the picks physics confirms.)

Physics decides one label without a rollout, and so does the ranking: an object without a
mouth pours from no grasp (``no_opening``, :func:`graspsim.sim.label.decided_by_object`), so
``pour`` offers none there (the report's ``decided``), whatever F would say. F learnt the rule
only from plates, the one mouthless family of the kitchen, and called pours of a bread loaf
valid.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from graspsim.assets.grippers import DEFAULT_GRIPPER, GripperSpec
from graspsim.assets.objects import ObjectRecord
from graspsim.config import PerturbationConfig
from graspsim.errors import InputError
from graspsim.learn.features import HandFigures, grasp_columns
from graspsim.learn.shape import ObjectShape
from graspsim.learn.train import TrainedModel


def check_action_known(model: TrainedModel, action: str) -> None:
    """Refuse an action F was not trained for, saying why when training left it out."""
    if action not in model.actions:
        skipped = model.card.get("skipped_actions", {})
        why = (
            f" (its training data had a single class: {skipped[action]})"
            if action in skipped
            else ""
        )
        raise InputError(
            f"the model was not trained for {action!r}{why}; it knows {', '.join(model.actions)}"
        )


def check_applicable(model: TrainedModel, record: ObjectRecord, action: str) -> None:
    """Refuse an action F was not trained for, or an object a ``paper`` model cannot encode."""
    if model.schema.id == "observed":
        raise InputError(
            "the model was trained on observed features: it ranks grasps on a depth view, "
            "given with --observation view.npz"
        )
    check_action_known(model, action)
    if model.schema.encodes_object and record.name not in model.known_objects:
        raise InputError(
            f"a 'paper' model label-encodes the objects it was trained on and has no code for "
            f"{record.name!r}: train with --features geometric to label unseen objects"
        )


def unseen_hand(model: TrainedModel, hand: HandFigures) -> str | None:
    """Why ``model`` never saw ``hand`` (None when it did): no hand of its card has the name, or
    the one that has differs in its figures (a user hand added again with other figures). A card
    saved before hands were stored names TIAGo's alone, without figures: the name decides."""
    known = model.known_hands
    names = [k if isinstance(k, str) else k.name for k in known]
    for entry in known:
        if isinstance(entry, str) and entry == hand.name:
            return None
        if isinstance(entry, HandFigures) and entry.name == hand.name:
            if entry.same_as(hand):
                return None
            return (
                f"the model was trained on a {hand.name!r} with other figures (stroke "
                f"{entry.max_opening_m * 1000:.1f} mm, force {entry.finger_force_n:.1f} N, finger "
                f"{entry.finger_length_m * 1000:.1f} mm; this one: {hand.max_opening_m * 1000:.1f}"
                f" mm, {hand.finger_force_n:.1f} N, {hand.finger_length_m * 1000:.1f} mm)"
            )
    return (
        f"the model never saw the {hand.name!r} gripper (it was trained on "
        f"{', '.join(names)}): its picks for this hand are extrapolated"
    )


def rank_grasps(
    model: TrainedModel,
    record: ObjectRecord,
    action: str,
    *,
    n: int = 200,
    top: int = 10,
    seed: int = 0,
    verify: bool = False,
    on_verified: Callable[[int], None] | None = None,
    world=None,
    perturbation: PerturbationConfig | None = None,
    gripper: GripperSpec | None = None,
) -> dict:
    """``{"object", "action", "gripper", "grasps": [{"pose", "score", "votes"}, ...],
    "verified"}``: grasps of ``gripper`` (the default hand; a ``world`` given brings its own),
    sampled, classified and verified for that hand.

    ``perturbation`` (with ``trials`` >= 1; only with ``verify``): also the robust rate of each
    verified pick in those perturbed worlds."""
    from graspsim.sampling import sample_grasps
    from graspsim.sampling.staging import auto_staged
    from graspsim.scene.hand_world import TrialWorld
    from graspsim.sim.label import decided_by_object

    if perturbation is not None and (not verify or perturbation.trials < 1):
        raise InputError("robust rates need --verify and at least one perturbed world")
    check_applicable(model, record, action)
    if world is None:  # one compiled world samples and verifies, the object staged as generate
        hand = gripper or DEFAULT_GRIPPER
        world = TrialWorld.build(record, auto_staged(record, hand), gripper=hand)
    hand = world.gripper
    grasps = sample_grasps(record, n, seed=seed, sampler="antipodal", world=world)
    if len(grasps) == 0:
        raise InputError(f"no collision-free grasp of {record.name!r} was found")
    decided = decided_by_object(record, action)
    feasible, chosen = 0, []
    if decided is None:  # F is asked only where physics decides grasp by grasp
        contact = model.schema.id == "contact"
        rows = grasp_columns(ObjectShape.from_record(record), grasps.poses, hand, contact=contact)
        rows["object"] = record.name
        rows["family"] = record.family
        passed, ranked, score, votes = vote_rank(model, rows, action, top)
        feasible = len(passed)
        chosen = [{"pose": _rounded(grasps.poses[i]), **_scored(score, votes, i)} for i in ranked]
    result = _report(record.name, action, hand.name, len(grasps), feasible, chosen)
    if decided is not None:
        result["decided"] = decided
    if verify:
        result["verified"] = _verify(world, record, action, chosen, perturbation, on_verified)
    return result


def rank_observed_grasps(
    model: TrainedModel,
    observation,
    action: str,
    *,
    n: int = 200,
    top: int = 10,
    seed: int = 0,
    gripper: GripperSpec | None = None,
    verify_record: ObjectRecord | None = None,
    on_verified: Callable[[int], None] | None = None,
    perturbation: PerturbationConfig | None = None,
) -> dict:
    """Grasps of an object known only by ``observation`` (a checked
    :class:`~graspsim.views.observation.Observation`): candidates sampled on its points
    (:func:`graspsim.sampling.observed.sample_observed_grasps`), ranked by the vote on their
    ``observed`` features, as :func:`rank_grasps` ranks mesh candidates. ``{"object" (the view's
    name, or None), "action", "gripper", "sampled", "feasible", "grasps": [{"pose_world",
    "pose_camera", "score", "votes"}], "verified"}``; poses are pose7 (quaternion scalar-last).

    ``verify_record``: physics on the top ``top`` with that (true) object at rest in the trial
    world, where the view was taken (each pick gains ``physics``).
    """
    from graspsim.frames import matrix_to_pose7
    from graspsim.learn.observed import observed_columns
    from graspsim.sampling.observed import sample_observed_grasps

    if model.schema.id != "observed":
        raise InputError(
            f"the model was trained on {model.schema.id!r} features, which read the object's "
            "record: train with --features observed (on a dataset with --views K) to label a view"
        )
    check_action_known(model, action)
    if perturbation is not None and (verify_record is None or perturbation.trials < 1):
        raise InputError("robust rates need --verify and at least one perturbed world")
    hand_spec = gripper or DEFAULT_GRIPPER
    world = None
    if verify_record is not None:  # refused before any sampling when the view is of another
        world, T_world_object = _verification_world(observation, verify_record, hand_spec)
    grasps = sample_observed_grasps(observation, n, seed=seed, gripper=hand_spec)
    if len(grasps) == 0:
        raise InputError(
            "no candidate grasp was found on the view: no two visible surfaces face each other "
            "within the hand's opening with the open hand clear of what the view shows"
        )
    rows = observed_columns(observation, grasps.T_world_grasp, HandFigures.of_spec(hand_spec))
    feasible, ranked, score, votes = vote_rank(model, rows, action, top)
    T_camera_world = observation.T_camera_world
    chosen = [
        {
            "pose_world": _rounded(matrix_to_pose7(grasps.T_world_grasp[i])),
            "pose_camera": _rounded(matrix_to_pose7(T_camera_world @ grasps.T_world_grasp[i])),
            "width_m": round(float(grasps.widths_m[i]), 5),
            **_scored(score, votes, i),
        }
        for i in ranked
    ]
    result = _report(
        observation.object_name, action, hand_spec.name, len(grasps), len(feasible), chosen
    )
    if verify_record is not None:
        T_object_world = np.linalg.inv(T_world_object)
        poses = [matrix_to_pose7(T_object_world @ grasps.T_world_grasp[i]) for i in ranked]
        result["verified"] = _verify(
            world, verify_record, action, chosen, perturbation, on_verified, poses
        )
    return result


# A view's object pose further than these from the true object's rest pose is of another scene.
POSE_MATCH_M = 0.01
POSE_MATCH_DEG = 5.0


def _verification_world(observation, record: ObjectRecord, gripper: GripperSpec):
    """The trial world of ``record`` and the object's rest pose there, refused when the view
    names another object or poses it elsewhere."""
    from graspsim.sampling.staging import auto_staged
    from graspsim.scene.hand_world import TrialWorld

    if observation.object_name is not None and observation.object_name != record.name:
        raise InputError(
            f"the view is of {observation.object_name!r}, not {record.name!r}: --verify "
            "--object must name the object the view shows"
        )
    world = TrialWorld.build(record, auto_staged(record, gripper), gripper=gripper)
    T_world_object = world.start_object_pose_world()
    if observation.T_world_object is not None:
        shift = float(np.linalg.norm(observation.T_world_object[:3, 3] - T_world_object[:3, 3]))
        relative = observation.T_world_object[:3, :3].T @ T_world_object[:3, :3]
        turn = float(np.degrees(np.arccos(np.clip((np.trace(relative) - 1) / 2, -1, 1))))
        if shift > POSE_MATCH_M or turn > POSE_MATCH_DEG:
            raise InputError(
                f"the view's T_world_object is {shift * 1000:.0f} mm and {turn:.0f} deg from "
                f"{record.name!r} at rest in the trial world: physics would grasp elsewhere"
            )
    return world, T_world_object


def _rounded(values) -> list[float]:
    return [round(float(v), 6) for v in values]


def _scored(score: np.ndarray, votes: np.ndarray, i: int) -> dict[str, Any]:
    return {"score": round(float(score[i]), 4), "votes": int(votes[i])}


def _report(
    name: str | None, action: str, gripper: str, sampled: int, feasible: int, chosen: list
) -> dict[str, Any]:
    """The result of a ranking, before physics (``verified`` None)."""
    return {
        "object": name,
        "action": action,
        "gripper": gripper,
        "sampled": sampled,
        "feasible": int(feasible),
        "grasps": chosen,
        "verified": None,
    }


def vote_rank(
    model: TrainedModel, rows, action: str, top: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """``(feasible, ranked, score, votes)`` of candidate ``rows`` (the model's columns but the
    action): the rows that pass the vote for ``action`` (and for ``lift`` when the model learnt
    it: module docstring), the best ``top`` of them by score, every row's score (the smaller
    soft vote) and votes for ``action``."""
    needed = [action] + (["lift"] if action != "lift" and "lift" in model.actions else [])
    votes, scores = [], []
    for name in needed:
        X = rows.assign(action=name)[model.schema.columns]
        votes.append(model.vote.votes(X).sum(axis=1))
        scores.append(model.soft_vote.valid_score(X))
    passed = np.all([2 * v > len(model.selected) for v in votes], axis=0)
    score = np.min(scores, axis=0)
    feasible = np.flatnonzero(passed)
    ranked = feasible[np.argsort(-score[feasible], kind="stable")][:top]
    return feasible, ranked, score, votes[0]


def _verify(
    world,
    record: ObjectRecord,
    action: str,
    chosen: list[dict[str, Any]],
    perturbation: PerturbationConfig | None,
    on_verified: Callable[[int], None] | None,
    poses_object: list | None = None,
) -> dict[str, Any]:
    """Physics on each pick (``grasp["physics"]``, in place); the counts of the report. The
    picks' poses in the object frame are ``poses_object`` (default: each pick's ``pose``)."""
    from graspsim.sim.label import label_grasp
    from graspsim.sim.perturb import robust_labels

    confirmed, robust = 0, []
    for i, grasp in enumerate(chosen):
        try:
            pose = grasp["pose"] if poses_object is None else poses_object[i]
            labelled = label_grasp(record, pose, action, world=world)
            physics = labelled["results"][action]
            grasp["physics"] = {"valid": bool(physics["valid"]), "reason": physics["reason"]}
            if perturbation is not None:
                # The checked (normalised) pose, as the nominal trial ran it.
                checked = np.asarray(labelled["pose"], dtype=float)
                tally = robust_labels(world, checked, [action], perturbation)
                grasp["physics"]["robust"] = tally.rate(action).to_dict()
        except InputError as exc:  # e.g. wider than the gripper opens: physics refuses it
            grasp["physics"] = {"valid": False, "reason": f"refused: {exc}"}
        confirmed += grasp["physics"]["valid"]
        if "robust" in grasp["physics"]:
            robust.append(grasp["physics"]["robust"])
        if on_verified is not None:
            on_verified(i + 1)
    verified: dict[str, Any] = {"checked": len(chosen), "confirmed": int(confirmed)}
    if perturbation is not None:
        # A refused pick has no rate and is not robustly valid.
        rates = [r["rate"] for r in robust]
        verified["robust"] = {
            "trials": perturbation.trials,
            # Adaptive K stops a pick's worlds once its verdict is decided: up to ``trials``.
            "adaptive": bool(getattr(perturbation, "adaptive", False)),
            "seed": perturbation.seed,
            "valid_threshold": perturbation.valid_threshold,
            "robust_valid": int(sum(r["valid"] for r in robust)),
            "mean_rate": round(float(np.mean(rates)), 4) if rates else None,
        }
    return verified
