"""One work unit, in whichever process runs it: the object's world (built once per process and
kept), the unit's grasps (sampled from its own stream, or given), and their labels.
"""

from __future__ import annotations

import json
from collections import OrderedDict
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from typing import Any, Generic, TypeVar

import numpy as np

from graspsim.assets.objects import ObjectRecord
from graspsim.config import Config, StagingConfig
from graspsim.dataset.shards import UnitResult
from graspsim.generate.job import Unit, unit_seed
from graspsim.scene.hand_world import TrialWorld
from graspsim.scene.staging import staging_record
from graspsim.sim.results import LabelResult

K = TypeVar("K")
V = TypeVar("V")


@dataclass(frozen=True)
class JobContext:
    """What every unit of a job shares, sent to each worker once."""

    seed: int
    actions: tuple[str, ...]
    config: dict[str, Any]  # Config.to_dict()
    grippers: tuple[str, ...] = ("tiago",)  # the job's hands: an ``auto`` staging asks them all

    @property
    def config_key(self) -> str:
        return json.dumps(self.config, sort_keys=True)


class RecentCache(Generic[K, V]):
    """The values of the ``size`` most recently used keys: a key not kept is made, and the least
    recently used leaves. Units come object by object, so a few suffice, and a job of thousands
    of objects does not keep them all."""

    def __init__(self, size: int) -> None:
        self.size = size
        self._values: OrderedDict[K, V] = OrderedDict()

    def get(self, key: K, make: Callable[[], V]) -> V:
        if key not in self._values:
            self._values[key] = make()
            while len(self._values) > self.size:
                self._values.popitem(last=False)
        self._values.move_to_end(key)
        return self._values[key]

    def __len__(self) -> int:
        return len(self._values)


def record_cache() -> RecentCache[str, ObjectRecord]:
    """A process's latest objects, by key (name or content)."""
    return RecentCache(size=8)


class WorldCache:
    """The compiled trial worlds of one process, the most recently used kept.

    Keyed by the object's content (record, mesh and hulls) and the job's config, never by a
    folder path: an object re-imported under the same name gets a world of its own. A label is
    a function of the grasp alone, whichever grasps a world simulated before
    (tests/test_fidelity.py checks it), so reusing a world never changes a label.
    """

    def __init__(self, size: int = 4) -> None:
        self._worlds: RecentCache[tuple[str, str, str], TrialWorld] = RecentCache(size)
        self._stagings: dict[tuple[str, str], StagingConfig] = {}

    def world_for(
        self, record: ObjectRecord, context: JobContext, gripper: str = "tiago"
    ) -> TrialWorld:
        key = (record.content_sha256, context.config_key, gripper)
        return self._worlds.get(key, lambda: self._build(record, context, gripper))

    def _build(self, record: ObjectRecord, context: JobContext, gripper: str) -> TrialWorld:
        from graspsim.assets.grippers import get_gripper
        from graspsim.sampling.staging import resolve_staging

        config = Config.from_dict(context.config)
        staged = (record.content_sha256, context.config_key)
        if staged not in self._stagings:  # kept beyond the worlds: a probe builds a world too
            hands = [get_gripper(name) for name in context.grippers]
            self._stagings[staged] = resolve_staging(record, config, hands).staging
        config = replace(config, staging=self._stagings[staged])
        return TrialWorld.build(record, config, gripper=get_gripper(gripper))


def unit_grasps(
    unit: Unit, world: TrialWorld, seed: int
) -> tuple[np.ndarray, np.ndarray, list[str]]:
    """``(poses, widths, samplers)`` of the unit: the given ones, or sampled for the world's
    hand, each sampler from its own stream of (seed, object, chunk, hand). A sampler that finds
    fewer collision-free grasps than asked (the object allows no more) leaves its places out."""
    if unit.poses is not None:
        widths = np.full(len(unit.poses), np.nan) if unit.width_m is None else unit.width_m
        return unit.poses, widths, list(unit.samplers)
    from graspsim.sampling import sample_grasps

    poses = np.zeros((unit.size, 7))
    widths = np.full(unit.size, np.nan)
    found = np.zeros(unit.size, dtype=bool)
    for stream, sampler in enumerate(("antipodal", "uniform")):
        places = [i for i, s in enumerate(unit.samplers) if s == sampler]
        if not places:
            continue
        grasps = sample_grasps(
            world.record, len(places), seed=unit_seed(seed, unit.chunk, stream, unit.gripper),
            sampler=sampler, config=world.config, world=world,
        )  # fmt: skip
        taken = places[: len(grasps)]
        poses[taken], widths[taken], found[taken] = grasps.poses, grasps.widths_m, True
    samplers = [s for s, ok in zip(unit.samplers, found, strict=True) if ok]
    return poses[found], widths[found], samplers


def label_unit(
    unit: Unit, record: ObjectRecord, context: JobContext, worlds: WorldCache
) -> UnitResult:
    """The unit's grasps, labelled for lift and the job's actions (in a world of ``worlds``)."""
    from graspsim.sim.label import label_in_world

    world = worlds.world_for(record, context, unit.gripper)
    poses, widths, samplers = unit_grasps(unit, world, context.seed)
    # Typed results become the file's columns here, once (JSON-ready dicts, then columns).
    labels = [label_in_world(world, pose, context.actions) for pose in poses]
    outcomes = [result.to_dict() for result in labels]
    robust = robust_columns(world, poses, context.actions, labels)
    return UnitResult.from_outcomes(
        unit.key, unit.object_name, poses, widths, samplers, context.actions, outcomes, robust,
        staging=staging_record(world.record, world.config.staging),
    )  # fmt: skip


def robust_columns(
    world: TrialWorld,
    poses: np.ndarray,
    actions: tuple[str, ...],
    nominal: Sequence[LabelResult] | None = None,
) -> dict[str, dict[str, np.ndarray]]:
    """Each grasp labelled in up to the config's K perturbed worlds (:mod:`graspsim.sim.perturb`,
    adaptive K unless ``perturbation.adaptive`` is off; ``nominal``: each grasp's nominal labels,
    a vote in the stopping rule), as the unit's robust columns per action
    (``dataset.schema.ROBUST_COLUMNS``): ``rolled[i, k]`` marks the worlds grasp i's action was
    rolled out in, ``outcomes`` their verdicts (False elsewhere); empty for K 0."""
    from graspsim.sim.perturb import robust_labels

    settings = world.config.perturbation
    if settings.trials == 0:
        return {}
    known = [None] * len(poses) if nominal is None else list(nominal)
    tallies = [
        robust_labels(world, pose, actions, settings, nominal=labels)
        for pose, labels in zip(poses, known, strict=True)
    ]
    n, k = len(poses), settings.trials
    columns = {}
    for action in actions:
        outcomes = np.zeros((n, k), dtype=bool)
        rolled = np.zeros((n, k), dtype=bool)
        for row, tally in enumerate(tallies):
            worlds = tally.worlds.get(action, [])
            outcomes[row, worlds] = tally.outcomes.get(action, [])
            rolled[row, worlds] = True
        rates = [tally.rate(action) for tally in tallies]
        columns[action] = {
            "trials": np.array([r.trials for r in rates], dtype=np.int16),
            "successes": np.array([r.successes for r in rates], dtype=np.int16),
            "valid": np.array([r.valid for r in rates], dtype=bool),
            "outcomes": outcomes,
            "rolled": rolled,
        }
    return columns
