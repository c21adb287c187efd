"""Replay: re-simulate one stored grasp from the dataset file alone and compare its label.

The object is rebuilt from the file's record, mesh and hulls (:meth:`Dataset.record`), the
hand from the file's grippers table (:meth:`Dataset.gripper`: TIAGo's in a file made before
hands were stored), the physics from the file's config; the grasp runs exactly as generation
ran it (lift, then the action from the lifted snapshot), optionally rendered to an mp4.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from graspsim.dataset.reader import Dataset
from graspsim.dataset.schema import flatten_metrics
from graspsim.errors import InputError


def replay(
    dataset: Dataset,
    index: int,
    action: str,
    video: str | Path | None = None,
    *,
    perturbation: int | None = None,
) -> dict[str, Any]:
    """``{"index", "action", "stored", "replayed", "match", ...}`` for grasp ``index``;
    ``metrics_match`` says whether every stored metric of the action was reproduced too.

    ``perturbation`` k: replay the grasp in perturbed world k instead (drawn again from the
    file's ``sim.perturbation`` settings and k alone) and compare with the stored
    ``robust/<action>/outcomes[index, k]``; refused where adaptive K did not roll world k out
    for the action (``robust/<action>/rolled[index, k]`` False)."""
    from graspsim.scene.hand_world import TrialWorld
    from graspsim.sim.label import label_in_world

    if not 0 <= index < len(dataset):
        raise InputError(f"--index {index} out of range: the dataset has {len(dataset)} grasps")
    if action not in dataset.actions:
        raise InputError(f"action {action!r} is not in the dataset ({', '.join(dataset.actions)})")
    record = dataset.record(int(dataset.object_index[index]))
    config = dataset.object_config(int(dataset.object_index[index]))
    pose = dataset.poses[index]
    gripper = dataset.gripper(int(dataset.gripper_index[index]))
    world = TrialWorld.build(record, config, gripper=gripper)
    if perturbation is not None:
        return _replay_perturbed(dataset, index, action, world, perturbation)
    results = label_in_world(world, pose, [action], video=video).to_dict()
    stored = bool(dataset.labels[action][index])
    replayed = bool(results[action]["valid"])
    # Metrics as the file stores them (float32, lists spread), NaN where a grasp has none.
    flat = flatten_metrics(results[action]["metrics"])
    kept = dataset.metrics[action]
    same_metrics = set(flat) <= set(kept) and all(
        np.array_equal(column[index], np.float32(flat.get(name, np.nan)), equal_nan=True)
        for name, column in kept.items()
    )
    return {
        "index": int(index),
        "action": action,
        "stored": stored,
        "replayed": replayed,
        "match": stored == replayed,
        "object": record.name,
        "gripper": gripper.name,
        "stored_reason": str(dataset.reasons[action][index]),
        "replayed_reason": str(results[action]["reason"]),
        "metrics_match": bool(same_metrics),
        "video": None if video is None else str(video),
    }


def _replay_perturbed(
    dataset: Dataset, index: int, action: str, world: Any, k: int
) -> dict[str, Any]:
    """Grasp ``index`` in perturbed world ``k``, against its stored outcome."""
    from graspsim.sim.perturb import perturbed_labels

    if action not in dataset.robust:
        raise InputError(
            f"{dataset.path} holds no perturbed worlds of {action!r} (generate --perturb K)"
        )
    columns = dataset.robust[action]
    trials = int(columns["trials"][index])
    worlds = columns["rolled"].shape[1]
    if not 0 <= k < worlds:
        raise InputError(f"--perturbation {k} out of range: the file has {worlds} worlds")
    if not columns["rolled"][index, k]:
        raise InputError(
            f"perturbed world {k} of grasp {index} was not rolled out for {action}: its verdict "
            f"was decided after {trials} of {worlds} worlds (adaptive K); nothing to compare"
        )
    settings = world.config.perturbation
    ((drawn, labels),) = perturbed_labels(world, dataset.poses[index], [action], settings, [k])
    stored = bool(columns["outcomes"][index, k])
    verdict = labels.verdict(action)
    return {
        "index": int(index),
        "action": action,
        "perturbation": drawn.to_dict(),
        "stored": stored,
        "replayed": verdict.valid,
        "match": stored == verdict.valid,
        "object": world.record.name,
        "gripper": world.gripper.name,
        "replayed_reason": verdict.reason,
        "stored_successes": int(columns["successes"][index]),
        "trials": trials,
    }
