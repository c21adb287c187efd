"""One work unit, in whichever process runs it: the object's world (built once per process and
kept), the unit's grasps (sampled from its own stream, or given), and their labels.
"""

from __future__ import annotations

import json
from collections import OrderedDict
from dataclasses import dataclass
from typing import Any

import numpy as np

from graspsim.assets.objects import ObjectRecord
from graspsim.config import Config
from graspsim.dataset.writer import UnitResult
from graspsim.generate.plan import Unit, unit_seed
from graspsim.scene.hand_world import TrialWorld

MAX_WORLDS = 4  # compiled worlds kept per process (units come object by object)
_WORLDS: OrderedDict[tuple[str, str], TrialWorld] = OrderedDict()


@dataclass(frozen=True)
class JobContext:
    """What every unit of a job shares, sent to each worker once."""

    seed: int
    actions: tuple[str, ...]
    config: dict[str, Any]  # Config.to_dict()

    @property
    def config_key(self) -> str:
        return json.dumps(self.config, sort_keys=True)


def world_for(record: ObjectRecord, context: JobContext) -> TrialWorld:
    """The trial world of ``record`` under the job's config, compiled once per process and
    reused for every grasp: a label is a function of the grasp alone, whichever grasps the
    world simulated before (tests/test_fidelity.py checks it)."""
    key = (str(record.folder), context.config_key)
    if key in _WORLDS:
        _WORLDS.move_to_end(key)
        return _WORLDS[key]
    world = TrialWorld.build(record, Config.from_dict(context.config))
    _WORLDS[key] = world
    while len(_WORLDS) > MAX_WORLDS:
        _WORLDS.popitem(last=False)
    return world


def unit_grasps(
    unit: Unit, world: TrialWorld, seed: int
) -> tuple[np.ndarray, np.ndarray, list[str]]:
    """``(poses, widths, samplers)`` of the unit: the given ones, or sampled, each sampler from
    its own stream of (seed, object, chunk). A sampler that finds fewer collision-free grasps than
    asked (the object allows no more) leaves its places out."""
    if unit.poses is not None:
        return unit.poses, unit.width_m, list(unit.samplers)
    from graspsim.sampling import sample_grasps

    poses = np.zeros((unit.size, 7))
    widths = np.full(unit.size, np.nan)
    found = np.zeros(unit.size, dtype=bool)
    for stream, sampler in enumerate(("antipodal", "uniform")):
        places = [i for i, s in enumerate(unit.samplers) if s == sampler]
        if not places:
            continue
        grasps = sample_grasps(
            world.record, len(places), seed=unit_seed(seed, unit.chunk, stream),
            sampler=sampler, config=world.config, world=world,
        )  # fmt: skip
        taken = places[: len(grasps)]
        poses[taken], widths[taken], found[taken] = grasps.poses, grasps.widths_m, True
    samplers = [s for s, ok in zip(unit.samplers, found, strict=True) if ok]
    return poses[found], widths[found], samplers


def label_unit(unit: Unit, record: ObjectRecord, context: JobContext) -> UnitResult:
    """The unit's grasps, labelled for lift and the job's actions."""
    from graspsim.sim.label import label_in_world

    world = world_for(record, context)
    poses, widths, samplers = unit_grasps(unit, world, context.seed)
    # Typed results become the file's columns here, once (JSON-ready dicts, then columns).
    outcomes = [label_in_world(world, pose, context.actions).to_dict() for pose in poses]
    return UnitResult.from_outcomes(
        unit.key, unit.object_name, poses, widths, samplers, context.actions, outcomes
    )
