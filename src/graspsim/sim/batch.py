"""Many lift trials of one object, in this process or over a pool of worker processes.

Each worker compiles the object's :class:`TrialWorld` once and reuses it. A trial's result
depends only on (object, grasp, config): every trial starts from the same settled snapshot, so
serial, batched and pooled runs give the same metrics bit for bit on one machine.
"""

from __future__ import annotations

import multiprocessing
from concurrent.futures import ProcessPoolExecutor
from typing import Any

import numpy as np

from graspsim.assets.objects import get_object
from graspsim.config import DEFAULT, Config
from graspsim.scene.hand_world import TrialWorld
from graspsim.sim.trial import run_lift

_WORKER_WORLD: TrialWorld | None = None


def _init_worker(object_name: str, config_dict: dict[str, Any]) -> None:
    global _WORKER_WORLD
    _WORKER_WORLD = TrialWorld.build(get_object(object_name), Config.from_dict(config_dict))


def _lift_chunk(poses: np.ndarray) -> list[dict[str, Any]]:
    assert _WORKER_WORLD is not None
    return [run_lift(_WORKER_WORLD, pose).to_dict() for pose in poses]


def lift_many(
    object_name: str, poses: np.ndarray, *, workers: int = 1, config: Config = DEFAULT
) -> list[dict[str, Any]]:
    """Lift results (``valid``, ``reason``, ``metrics``) of every pose, in input order."""
    poses = np.asarray(poses, dtype=float).reshape(-1, 7)
    if workers <= 1 or len(poses) < 2:
        world = TrialWorld.build(get_object(object_name), config)
        return [run_lift(world, pose).to_dict() for pose in poses]
    chunks = np.array_split(poses, min(workers * 4, len(poses)))
    context = multiprocessing.get_context("spawn")  # no forked GL or solver state
    with ProcessPoolExecutor(
        workers, mp_context=context, initializer=_init_worker,
        initargs=(object_name, config.to_dict()),
    ) as pool:  # fmt: skip
        return [result for chunk in pool.map(_lift_chunk, chunks) for result in chunk]
