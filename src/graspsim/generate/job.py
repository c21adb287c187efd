"""The job: what to generate (a typed, frozen :class:`Job`), how to run it (:class:`RunOptions`),
and its work units.

A work unit is (object, hand, chunk of grasps). Its grasps come from a random stream derived
from (seed, object name, chunk index, and the hand unless it is the default TIAGo's) alone,
never from worker order or time, so any number of
workers, either backend and a resumed run label the same grasps. The chunk size is part of the
job (it decides the streams); the number of workers is not. Jobs are read and checked from a
TOML file and flags in :mod:`graspsim.generate.settings`.
"""

from __future__ import annotations

import json
import math
import zlib
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from graspsim.config import DEFAULT, Config
from graspsim.generate.grasps_file import GivenGrasps

if TYPE_CHECKING:
    from graspsim.generate.views import ViewSettings

GENERATE_SAMPLERS = ("antipodal", "uniform", "mixed")
BACKENDS = ("local", "ray")
DEFAULT_GRASPS_PER_OBJECT = 50
DEFAULT_CHUNK_SIZE = 4
DEFAULT_UNIFORM_SHARE = 0.25


DEFAULT_GRIPPERS = ("tiago",)


@dataclass(frozen=True, eq=False)
class Unit:
    """One work unit: grasps ``first .. first + size`` of one object, for one hand."""

    object_index: int
    object_name: str
    chunk: int
    first: int
    samplers: tuple[str, ...]  # per grasp: "antipodal" | "uniform" (sampled), or given
    poses: np.ndarray | None = None  # given grasps; None: the worker samples them
    width_m: np.ndarray | None = None
    gripper_index: int = 0  # row of the job's hands (the file's grippers table)
    gripper: str = DEFAULT_GRIPPERS[0]

    @property
    def key(self) -> str:
        """The unit's file name: ``<object>-<chunk>``, ``<object>@<hand>-<chunk>`` for a hand
        other than TIAGo's (object names hold no ``@``)."""
        hand = "" if self.gripper == DEFAULT_GRIPPERS[0] else f"@{self.gripper}"
        return f"{self.object_name}{hand}-{self.chunk:06d}"

    @property
    def size(self) -> int:
        return len(self.samplers)


@dataclass(frozen=True, eq=False)
class Job:
    """What a dataset holds. Its :meth:`to_dict` is the file's ``config`` attribute."""

    objects: tuple[str, ...]
    actions: tuple[str, ...]  # "lift" first
    sampler: str  # antipodal | uniform | mixed | given
    grasps_per_object: int | None  # None: the grasps come from a file
    uniform_share: float
    seed: int
    chunk_size: int
    config: Config = DEFAULT
    given: Mapping[str, GivenGrasps] | None = field(default=None, repr=False)
    grasps_sha256: str | None = None
    grippers: tuple[str, ...] = DEFAULT_GRIPPERS  # the hands, each labels every object
    views: ViewSettings | None = None  # RGB-D views of each object (None or count 0: none)

    def to_dict(self) -> dict[str, Any]:
        """``{"job": {...}, "sim": Config.to_dict()}``: everything that decides the labels
        (and the views, where the job renders any: a job without views records none, as a
        file made before views)."""
        job: dict[str, Any] = {
            "objects": list(self.objects),
            "actions": list(self.actions),
            "sampler": self.sampler,
            "grasps_per_object": self.grasps_per_object,
            "uniform_share": self.uniform_share,
            "seed": self.seed,
            "chunk_size": self.chunk_size,
            "grasps_sha256": self.grasps_sha256,
            "grippers": list(self.grippers),
        }
        if self.views is not None and self.views.count:
            job["views"] = self.views.to_dict()
        return {"job": job, "sim": self.config.to_dict()}

    def units(self) -> list[Unit]:
        """Every work unit, in the order the dataset stores them (object, then hand, then
        chunk)."""
        units = []
        for index, name in enumerate(self.objects):
            plan: Sequence[str]
            if self.given is not None:
                grasps = self.given[name]
                plan = grasps.sampler
            else:
                plan = sampler_plan(self.sampler, self.uniform_share, self.grasps_per_object or 0)
            for hand_index, hand in enumerate(self.grippers):
                for chunk, first in enumerate(range(0, len(plan), self.chunk_size)):
                    rows = slice(first, first + self.chunk_size)
                    unit = Unit(index, name, chunk, first, tuple(plan[rows]),
                                gripper_index=hand_index, gripper=hand)  # fmt: skip
                    if self.given is not None:
                        unit = replace(unit, poses=grasps.poses[rows], width_m=grasps.width_m[rows])
                    units.append(unit)
        return units


@dataclass(frozen=True)
class RunOptions:
    """How a job runs; none of it changes a label."""

    out: Path
    workers: int
    backend: str = "local"
    ray_address: str | None = None
    resume: bool = False
    overwrite: bool = False


def sampler_plan(sampler: str, uniform_share: float, count: int) -> list[str]:
    """The sampler of each of an object's ``count`` grasps. ``mixed`` spreads the uniform ones
    evenly: grasp j is uniform when floor((j + 1) s) > floor(j s), s the share."""
    if sampler != "mixed":
        return [sampler] * count
    return [
        "uniform" if math.floor((j + 1) * uniform_share) > math.floor(j * uniform_share)
        else "antipodal"
        for j in range(count)
    ]  # fmt: skip


def unit_seed(seed: int, chunk: int, stream: int, gripper: str = DEFAULT_GRIPPERS[0]) -> int:
    """The sampler seed of (job seed, chunk, stream, hand); ``sample_grasps`` adds the object
    name (``rng_for(seed, name)``), so a unit's stream depends on (seed, object, chunk, hand)
    alone. TIAGo's stream is that of a file made before hands (the hand not mixed in)."""
    entropy = [seed, chunk, stream]
    if gripper != DEFAULT_GRIPPERS[0]:
        entropy.append(zlib.crc32(gripper.encode()))
    return int(np.random.SeedSequence(entropy).generate_state(1)[0])


def first_difference(stored: Any, asked: Any, where: str = "") -> str | None:
    """The first setting that differs between two JSON-like configs, as a sentence."""
    if isinstance(stored, dict) and isinstance(asked, dict):
        for key in sorted(set(stored) | set(asked)):
            if key not in stored or key not in asked:
                return f"{where}{key} is only in the {'new run' if key in asked else 'file'}"
            found = first_difference(stored[key], asked[key], f"{where}{key}.")
            if found:
                return found
        return None
    if stored != asked:
        return f"{where.rstrip('.')} is {json.dumps(stored)} in the file, {json.dumps(asked)} asked"
    return None
