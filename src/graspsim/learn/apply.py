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


def check_applicable(model: TrainedModel, record: ObjectRecord, action: str) -> None:
    """Refuse an action F was not trained for, or an object a ``paper`` model cannot encode."""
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
    from graspsim.scene.hand_world import TrialWorld

    if perturbation is not None and (not verify or perturbation.trials < 1):
        raise InputError("robust rates need --verify and at least one perturbed world")
    check_applicable(model, record, action)
    if world is None:  # one compiled world samples and verifies
        world = TrialWorld.build(record, gripper=gripper or DEFAULT_GRIPPER)
    hand = world.gripper
    grasps = sample_grasps(record, n, seed=seed, sampler="antipodal", world=world)
    if len(grasps) == 0:
        raise InputError(f"no collision-free grasp of {record.name!r} was found")
    rows = grasp_columns(ObjectShape.from_record(record), grasps.poses, hand)
    rows["object"] = record.name
    rows["family"] = record.family
    needed = [action] + (["lift"] if action != "lift" and "lift" in model.actions else [])
    votes, scores = [], []
    for name in needed:
        X = rows.assign(action=name)[model.schema.columns]
        votes.append(model.vote.votes(X).sum(axis=1))
        scores.append(model.soft_vote.valid_score(X))
    passed = np.all([2 * v > len(model.selected) for v in votes], axis=0)
    score = np.min(scores, axis=0)
    votes = votes[0]
    feasible = np.flatnonzero(passed)
    ranked = feasible[np.argsort(-score[feasible], kind="stable")][:top]
    chosen: list[dict[str, Any]] = [
        {
            "pose": [round(float(v), 6) for v in grasps.poses[i]],
            "score": round(float(score[i]), 4),
            "votes": int(votes[i]),
        }
        for i in ranked
    ]
    result = {
        "object": record.name,
        "action": action,
        "gripper": hand.name,
        "sampled": len(grasps),
        "feasible": int(len(feasible)),
        "grasps": chosen,
        "verified": None,
    }
    if verify:
        result["verified"] = _verify(world, record, action, chosen, perturbation, on_verified)
    return result


def _verify(
    world,
    record: ObjectRecord,
    action: str,
    chosen: list[dict[str, Any]],
    perturbation: PerturbationConfig | None,
    on_verified: Callable[[int], None] | None,
) -> dict[str, Any]:
    """Physics on each pick (``grasp["physics"]``, in place); the counts of the report."""
    from graspsim.sim.label import label_grasp
    from graspsim.sim.perturb import robust_labels

    confirmed, robust = 0, []
    for i, grasp in enumerate(chosen):
        try:
            labelled = label_grasp(record, grasp["pose"], action, world=world)
            physics = labelled["results"][action]
            grasp["physics"] = {"valid": bool(physics["valid"]), "reason": physics["reason"]}
            if perturbation is not None:
                # The checked (normalised) pose, as the nominal trial ran it.
                pose = np.asarray(labelled["pose"], dtype=float)
                tally = robust_labels(world, pose, [action], perturbation)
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
