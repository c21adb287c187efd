"""Replay: re-simulate one stored grasp from the dataset file alone and compare its label.

The object is rebuilt from the file's record, mesh and hulls (:meth:`Dataset.record`), the
physics from the file's config; the grasp runs exactly as generation ran it (lift, then the
action from the lifted snapshot), optionally rendered to an mp4.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from graspsim.dataset.reader import Dataset
from graspsim.dataset.schema import flatten_metrics
from graspsim.errors import InputError


def _camera(world, grasp_world: np.ndarray):
    """The view of ``graspsim trial --video``: beside the object and the grasp, from 150 deg."""
    from graspsim.render import orbit_camera

    centre = (world.start_object_pose_world()[:3, 3] + grasp_world[:3, 3]) / 2
    centre[2] += 0.05
    extent = max(0.25, float(max(world.record.extents_m)) * 1.8)
    return orbit_camera(centre, extent, azimuth=150.0, elevation=-18.0)


def replay(
    dataset: Dataset, index: int, action: str, video: str | Path | None = None
) -> dict[str, Any]:
    """``{"index", "action", "stored", "replayed", "match", ...}`` for grasp ``index``;
    ``metrics_match`` says whether every stored metric of the action was reproduced too."""
    from graspsim.frames import pose7_to_matrix
    from graspsim.scene.hand_world import TrialWorld, object_to_world
    from graspsim.sim.label import label_in_world

    if not 0 <= index < len(dataset):
        raise InputError(f"--index {index} out of range: the dataset has {len(dataset)} grasps")
    if action not in dataset.actions:
        raise InputError(f"action {action!r} is not in the dataset ({', '.join(dataset.actions)})")
    record = dataset.record(int(dataset.object_index[index]))
    config = dataset.sim_config
    pose = dataset.poses[index]
    world = TrialWorld.build(record, config)
    recorder, on_tick = None, None
    if video is not None:
        from graspsim.render import VideoRecorder

        camera = _camera(world, world.start_object_pose_world() @ pose7_to_matrix(pose))
        tick_s = config.trial.control_period_steps * world.model.opt.timestep
        recorder = VideoRecorder(world.model, tick_s, camera)
        on_tick = lambda w: recorder.on_tick(w.data)  # noqa: E731
    try:
        results = label_in_world(world, pose, [action], on_tick)
        if recorder is not None:
            if not recorder.frames:  # judged before any physics (collision): show the pose
                world.place_gripper(object_to_world(world, pose))
                world.set_state(world.start_state)
                recorder.capture(world.data)
            recorder.write(video)
    finally:
        if recorder is not None:
            recorder.close()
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
        "stored_reason": str(dataset.reasons[action][index]),
        "replayed_reason": str(results[action]["reason"]),
        "metrics_match": bool(same_metrics),
        "video": None if video is None else str(video),
    }
