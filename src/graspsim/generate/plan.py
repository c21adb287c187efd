"""The job: what to generate (a typed, frozen :class:`Job`), how to run it (:class:`RunOptions`),
read from a TOML file and/or flags and validated once, here; and its work units.

A work unit is (object, chunk of grasps). Its grasps come from a random stream derived from
(seed, object name, chunk index) alone, never from worker order or time, so any number of
workers, either backend and a resumed run label the same grasps. The chunk size is part of the
job (it decides the streams); the number of workers is not.
"""

from __future__ import annotations

import difflib
import hashlib
import json
import math
import os
import tomllib
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from graspsim.config import DEFAULT, FIDELITIES, Config
from graspsim.errors import InputError, UnknownObjectError
from graspsim.frames import normalize_pose7

GENERATE_SAMPLERS = ("antipodal", "uniform", "mixed")
BACKENDS = ("local", "ray")
DEFAULT_GRASPS_PER_OBJECT = 50
DEFAULT_CHUNK_SIZE = 4
DEFAULT_UNIFORM_SHARE = 0.25

JOB_KEYS = frozenset({
    "objects", "grasps_per_object", "sampler", "uniform_share", "grasps", "actions", "seed",
    "chunk_size", "fidelity", "config",
})  # fmt: skip
RUN_KEYS = frozenset({"workers", "backend", "ray_address", "out", "resume", "overwrite"})


@dataclass(frozen=True, eq=False)
class GivenGrasps:
    """Grasps the user brought for one object (``--grasps``): checked, quaternions normalised."""

    poses: np.ndarray  # (n, 7)
    width_m: np.ndarray  # (n,), NaN where the file gives none
    sampler: tuple[str, ...]  # per grasp: "given", or the sampler a graspsim .npz records


@dataclass(frozen=True, eq=False)
class Unit:
    """One work unit: grasps ``first .. first + size`` of one object."""

    object_index: int
    object_name: str
    chunk: int
    first: int
    samplers: tuple[str, ...]  # per grasp: "antipodal" | "uniform" (sampled), or given
    poses: np.ndarray | None = None  # given grasps; None: the worker samples them
    width_m: np.ndarray | None = None

    @property
    def key(self) -> str:
        return f"{self.object_name}-{self.chunk:06d}"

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

    def to_dict(self) -> dict[str, Any]:
        """``{"job": {...}, "sim": Config.to_dict()}``: everything that decides the labels."""
        job = {
            "objects": list(self.objects),
            "actions": list(self.actions),
            "sampler": self.sampler,
            "grasps_per_object": self.grasps_per_object,
            "uniform_share": self.uniform_share,
            "seed": self.seed,
            "chunk_size": self.chunk_size,
            "grasps_sha256": self.grasps_sha256,
        }
        return {"job": job, "sim": self.config.to_dict()}

    def units(self) -> list[Unit]:
        """Every work unit, in the order the dataset stores them (object, then chunk)."""
        units = []
        for index, name in enumerate(self.objects):
            if self.given is not None:
                grasps = self.given[name]
                plan = grasps.sampler
            else:
                plan = sampler_plan(self.sampler, self.uniform_share, self.grasps_per_object or 0)
            for chunk, first in enumerate(range(0, len(plan), self.chunk_size)):
                rows = slice(first, first + self.chunk_size)
                unit = Unit(index, name, chunk, first, tuple(plan[rows]))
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


# --------------------------------------------------------------------------- grasps and seeds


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


def unit_seed(seed: int, chunk: int, stream: int) -> int:
    """The sampler seed of (job seed, chunk, stream); ``sample_grasps`` adds the object name
    (``rng_for(seed, name)``), so a unit's stream depends on (seed, object, chunk) alone."""
    return int(np.random.SeedSequence([seed, chunk, stream]).generate_state(1)[0])


# --------------------------------------------------------------------------- reading settings


def read_toml(path: Path) -> dict[str, Any]:
    """A job file: top-level keys named like the flags (``grasps_per_object = 50``), and an
    optional ``[config]`` table of physics overrides (``[config.contents] count = 16``)."""
    try:
        data = tomllib.loads(path.read_text())
    except FileNotFoundError:
        raise InputError(f"no such config file: {path}") from None
    except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError) as exc:
        raise InputError(f"{path}: not a valid TOML file ({exc})") from None
    unknown = sorted(set(data) - JOB_KEYS - RUN_KEYS)
    if unknown:
        known = sorted(JOB_KEYS | RUN_KEYS)
        close = difflib.get_close_matches(unknown[0], known, n=1)
        hint = f" (did you mean {close[0]}?)" if close else f" (known: {', '.join(known)})"
        raise InputError(f"{path}: unknown key {unknown[0]!r}{hint}")
    return data


def _typed(settings: Mapping[str, Any], key: str, kind: type, default: Any) -> Any:
    value = settings.get(key, default)
    if value is None:
        return None
    ok = isinstance(value, kind) and not (kind in (int, float) and isinstance(value, bool))
    if kind is float and isinstance(value, int) and not isinstance(value, bool):
        value, ok = float(value), True
    if not ok:
        raise InputError(f"{key} must be {kind.__name__}, got {value!r}")
    return value


def _names(value: Any, key: str) -> list[str]:
    """A comma list or a list of strings."""
    if isinstance(value, str):
        return [part.strip() for part in value.split(",") if part.strip()]
    if isinstance(value, list) and all(isinstance(v, str) for v in value):
        return [v.strip() for v in value if v.strip()]
    raise InputError(f"{key} must be a comma-separated string or a list of names, got {value!r}")


def resolve_objects(tokens: Sequence[str]) -> list[str]:
    """Object names from names, families or ``all`` (built-ins then user objects), in order."""
    from graspsim.assets.objects import list_objects

    records = list_objects()
    names = [r.name for r in records]
    resolved: list[str] = []
    for token in tokens:
        if token == "all":
            matches = names
        elif token in names:
            matches = [token]
        else:
            matches = [r.name for r in records if r.family == token]
        if not matches:
            families = sorted({r.family for r in records})
            close = difflib.get_close_matches(token, names + families, n=3)
            hint = (
                f" (did you mean {', '.join(close)}?)" if close else " (see graspsim objects list)"
            )
            raise UnknownObjectError(f"unknown object or family {token!r}{hint}")
        resolved += [m for m in matches if m not in resolved]
    return resolved


def _override(base: dict[str, Any], changes: Mapping[str, Any], where: str) -> dict[str, Any]:
    """``base`` with ``changes`` applied; unknown keys and values of the wrong kind refused."""
    merged = dict(base)
    for key, value in changes.items():
        if key not in base:
            close = difflib.get_close_matches(key, list(base), n=1)
            hint = f" (did you mean {close[0]}?)" if close else ""
            raise InputError(f"unknown setting {where}{key}{hint}")
        old = base[key]
        if isinstance(old, dict):
            if not isinstance(value, dict):
                raise InputError(f"{where}{key} must be a table")
            merged[key] = _override(old, value, f"{where}{key}.")
        elif isinstance(old, list | tuple):
            if not isinstance(value, list) or len(value) != len(old):
                raise InputError(f"{where}{key} must be a list of {len(old)} values")
            merged[key] = list(value)
        elif (
            isinstance(old, bool) != isinstance(value, bool)
            or (isinstance(old, int | float) and not isinstance(value, int | float))
            or (isinstance(old, str) and not isinstance(value, str))
        ):
            raise InputError(f"{where}{key} must be like {old!r}, got {value!r}")
        else:
            merged[key] = float(value) if isinstance(old, float) else value
    return merged


def _sim_config(settings: Mapping[str, Any]) -> Config:
    overrides = settings.get("config", {})
    if not isinstance(overrides, dict):
        raise InputError("config must be a table of physics settings ([config.contents] ...)")
    data = _override(DEFAULT.to_dict(), overrides, "config.")
    fidelity = settings.get("fidelity")
    if fidelity is not None:
        if fidelity not in FIDELITIES:
            raise InputError(f"unknown fidelity {fidelity!r} (choose from {', '.join(FIDELITIES)})")
        data["fidelity"] = fidelity
    return Config.from_dict(data)


def _actions(value: Any) -> tuple[str, ...]:
    from graspsim.sim.actions import LABELS, parse_actions

    text = ",".join(_names(value, "actions")) if not isinstance(value, str) else value
    wanted = set(parse_actions(text.strip()))
    return tuple(a for a in LABELS if a == "lift" or a in wanted)  # lift first, then in order


def job_from_settings(settings: Mapping[str, Any]) -> Job:
    """The job from merged settings (TOML keys overridden by flags); every check is here."""
    config = _sim_config(settings)
    seed = _typed(settings, "seed", int, 0)
    chunk = _typed(settings, "chunk_size", int, DEFAULT_CHUNK_SIZE)
    share = _typed(settings, "uniform_share", float, DEFAULT_UNIFORM_SHARE)
    if seed < 0:
        raise InputError(f"seed must be >= 0, got {seed}")
    if chunk < 1:
        raise InputError(f"chunk_size must be at least 1, got {chunk}")
    if not 0.0 <= share <= 1.0:
        raise InputError(f"uniform_share must be between 0 and 1, got {share}")
    actions = _actions(settings.get("actions", "all"))
    tokens = _names(settings["objects"], "objects") if "objects" in settings else None
    common = {"actions": actions, "uniform_share": share, "seed": seed, "chunk_size": chunk,
              "config": config}  # fmt: skip

    grasps_file = settings.get("grasps")
    if grasps_file is not None:
        clash = [k for k in ("grasps_per_object", "sampler") if k in settings]
        if clash:
            flag = "--" + clash[0].replace("_", "-")
            raise InputError(f"--grasps labels the file's grasps; drop {flag}")
        given = load_grasps_file(Path(_typed(settings, "grasps", str, None)))
        objects = list(given)
        if tokens is not None:
            wanted = resolve_objects(tokens)
            missing = [n for n in wanted if n not in given]
            if missing:
                raise InputError(f"--objects {missing[0]} has no grasps in {grasps_file}")
            objects = wanted
        given = {name: given[name] for name in objects}
        return Job(tuple(objects), sampler="given", grasps_per_object=None, given=given,
                   grasps_sha256=_grasps_sha256(given), **common)  # fmt: skip

    if not tokens:
        raise InputError("no objects: give --objects (names, families or all) or --grasps FILE")
    count = _typed(settings, "grasps_per_object", int, DEFAULT_GRASPS_PER_OBJECT)
    if count < 1:
        raise InputError(f"grasps_per_object must be at least 1, got {count}")
    sampler = _typed(settings, "sampler", str, "antipodal")
    if sampler not in GENERATE_SAMPLERS:
        raise InputError(
            f"unknown sampler {sampler!r} (choose from {', '.join(GENERATE_SAMPLERS)})"
        )
    return Job(tuple(resolve_objects(tokens)), sampler=sampler, grasps_per_object=count, **common)


def run_options_from_settings(settings: Mapping[str, Any]) -> RunOptions:
    out = _typed(settings, "out", str, None)
    if not out:
        raise InputError("no output file: give --out data.h5")
    workers = _typed(settings, "workers", int, None) or default_workers()
    if workers < 1:
        raise InputError(f"workers must be at least 1, got {workers}")
    backend = _typed(settings, "backend", str, "local")
    if backend not in BACKENDS:
        raise InputError(f"unknown backend {backend!r} (choose from {', '.join(BACKENDS)})")
    address = _typed(settings, "ray_address", str, None)
    if address and backend != "ray":
        raise InputError("--ray-address needs --backend ray")
    resume = _typed(settings, "resume", bool, False)
    overwrite = _typed(settings, "overwrite", bool, False)
    if resume and overwrite:
        raise InputError("--resume and --overwrite contradict each other; choose one")
    return RunOptions(Path(out), workers, backend, address, resume, overwrite)


def default_workers() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        return os.cpu_count() or 1


def settings_from(config_file: str | Path | None, flags: Mapping[str, Any]) -> dict[str, Any]:
    """TOML settings (if any) overridden by the flags that were given (not None)."""
    settings = read_toml(Path(config_file)) if config_file else {}
    settings.update({k: v for k, v in flags.items() if v is not None})
    return settings


# --------------------------------------------------------------------------- the user's grasps


def _check_poses(rows: Any, where: str) -> np.ndarray:
    try:
        poses = np.asarray(rows, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"{where}: poses must be lists of 7 numbers") from None
    if poses.ndim != 2 or poses.shape[1] != 7 or len(poses) == 0:
        raise InputError(f"{where}: expected a non-empty list of 7-number poses "
                         f"[x, y, z, qx, qy, qz, qw], got shape {poses.shape}")  # fmt: skip
    checked = []
    for i, pose in enumerate(poses):
        try:
            checked.append(normalize_pose7(pose))
        except InputError as exc:
            raise InputError(f"{where}: grasp {i}: {exc}") from None
    return np.asarray(checked)


def load_grasps_file(path: Path) -> dict[str, GivenGrasps]:
    """The user's grasps: a JSON object ``{object name: [[x, y, z, qx, qy, qz, qw], ...]}`` (or
    what ``graspsim grasps sample --json`` prints), or the .npz ``graspsim grasps sample -o``
    writes. Object names must be known; every pose is checked."""
    from graspsim.assets.objects import get_object
    from graspsim.dataset.schema import SAMPLERS

    if not path.is_file():
        raise InputError(f"no such grasps file: {path}")
    result: dict[str, GivenGrasps] = {}
    if path.suffix == ".npz":
        try:
            with np.load(path, allow_pickle=False) as data:
                name, rows = str(data["object"]), data["grasps"]
                sampler = str(data["sampler"]) if "sampler" in data.files else "given"
                widths = data["width_m"] if "width_m" in data.files else None
        except (OSError, ValueError, KeyError) as exc:
            raise InputError(
                f"{path}: not a grasps .npz as `graspsim grasps sample -o` writes ({exc})"
            ) from None
        poses = _check_poses(rows, f"{path}: {name}")
        width = np.full(len(poses), np.nan)
        if widths is not None and np.shape(widths) == (len(poses),):
            width = np.asarray(widths, dtype=float)
        sampler = sampler if sampler in SAMPLERS else "given"
        table = {name: (poses, width, sampler)}
    else:
        try:
            data = json.loads(path.read_text())
        except (OSError, UnicodeDecodeError, ValueError) as exc:
            raise InputError(f"{path}: not a JSON file ({exc})") from None
        if isinstance(data, dict) and "object" in data and "grasps" in data:
            data = {data["object"]: data["grasps"]}  # the output of grasps sample --json
        if not isinstance(data, dict) or not data:
            raise InputError(f"{path}: expected a JSON object mapping object names to poses")
        table = {}
        for name, rows in data.items():
            poses = _check_poses(rows, f"{path}: {name}")
            table[str(name)] = (poses, np.full(len(poses), np.nan), "given")
    for name, (poses, width, sampler) in table.items():
        get_object(name)  # unknown names: UnknownObjectError with suggestions
        result[name] = GivenGrasps(poses, width, (sampler,) * len(poses))
    return result


def _grasps_sha256(given: Mapping[str, GivenGrasps]) -> str:
    digest = hashlib.sha256()
    for name, grasps in given.items():
        digest.update(name.encode() + b"\0")
        digest.update(np.ascontiguousarray(grasps.poses, dtype="<f8").tobytes())
        digest.update(np.ascontiguousarray(grasps.width_m, dtype="<f8").tobytes())
        digest.update(",".join(grasps.sampler).encode())
    return digest.hexdigest()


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
