"""Reading a job: TOML keys and flags merged, every value checked once, here.

``settings_from`` merges a job file (top-level keys named like the flags, an optional
``[config]`` table of physics overrides) with the flags given; ``job_from_settings`` and
``run_options_from_settings`` turn the merged settings into a :class:`~graspsim.generate.job.Job`
and :class:`~graspsim.generate.job.RunOptions`, refusing anything unknown with a suggestion.
"""

from __future__ import annotations

import difflib
import os
import tomllib
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from graspsim.config import DEFAULT, FIDELITIES, Config
from graspsim.errors import InputError, UnknownObjectError
from graspsim.generate.grasps_file import grasps_sha256, load_grasps_file
from graspsim.generate.job import (
    BACKENDS,
    DEFAULT_CHUNK_SIZE,
    DEFAULT_GRASPS_PER_OBJECT,
    DEFAULT_GRIPPERS,
    DEFAULT_UNIFORM_SHARE,
    GENERATE_SAMPLERS,
    Job,
    RunOptions,
)
from graspsim.generate.views import ViewSettings

JOB_KEYS = frozenset({
    "objects", "grasps_per_object", "sampler", "uniform_share", "grasps", "actions", "seed",
    "chunk_size", "fidelity", "config", "perturb", "perturb_seed", "perturb_max", "perturb_full",
    "gripper", "views", "image_size", "depth_noise", "view_props",
    "view_randomize",
})  # fmt: skip
# The most perturbed worlds a grasp unless perturb_max (--perturb-max) raises it.
PERTURB_MAX = 64
RUN_KEYS = frozenset({"workers", "backend", "ray_address", "out", "resume", "overwrite"})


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
    # A job stages each object where it can be grasped (auto) unless told otherwise.
    spot = _typed(settings, "staging", str, None)
    if spot is None and "spot" not in overrides.get("staging", {}):
        spot = "auto"
    overhang = _typed(settings, "overhang", float, None)
    data["staging"] = {
        **data["staging"],
        **({"spot": spot} if spot is not None else {}),
        **({"overhang_m": overhang} if overhang is not None else {}),
    }
    trials = _typed(settings, "perturb", int, None)
    if trials is not None:
        most = _typed(settings, "perturb_max", int, PERTURB_MAX)
        if trials < 1:
            raise InputError(f"perturb must be at least 1, got {trials}")
        if trials > most:
            raise InputError(
                f"perturb {trials} is more than {most} perturbed worlds a grasp; "
                "raise the limit with --perturb-max N"
            )
        data["perturbation"] = {**data["perturbation"], "trials": trials}
    seed = _typed(settings, "perturb_seed", int, None)
    if seed is not None:
        if seed < 0:
            raise InputError(f"perturb_seed must be >= 0, got {seed}")
        data["perturbation"] = {**data["perturbation"], "seed": seed}
    if _typed(settings, "perturb_full", bool, False):  # every action in all K worlds
        data["perturbation"] = {**data["perturbation"], "adaptive": False}
    return Config.from_dict(data)


def resolve_grippers(value: Any) -> tuple[str, ...]:
    """The job's hands from a comma list or a list of names: each known, none twice, at least
    one (the default: TIAGo's alone)."""
    from graspsim.assets.grippers import checked_gripper_names

    if value is None:
        return DEFAULT_GRIPPERS
    if isinstance(value, str) and any(not part.strip() for part in value.split(",")):
        raise InputError(f"gripper {value!r}: an empty gripper name")
    names = _names(value, "gripper")
    if not names:
        raise InputError(f"gripper {value!r}: an empty gripper name")
    return checked_gripper_names(names)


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
    grippers = resolve_grippers(settings.get("gripper"))
    views = ViewSettings.from_settings(settings)
    common = {"actions": actions, "uniform_share": share, "seed": seed, "chunk_size": chunk,
              "config": config, "grippers": grippers, "views": views}  # fmt: skip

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
                   grasps_sha256=grasps_sha256(given), **common)  # fmt: skip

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
