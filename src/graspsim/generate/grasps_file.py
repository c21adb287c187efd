"""The user's grasps (``generate --grasps FILE``): a JSON mapping of object names to poses, or
the .npz of ``graspsim grasps sample -o``; every pose checked, quaternions normalised.
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from graspsim.errors import InputError
from graspsim.frames import normalize_pose7


@dataclass(frozen=True, eq=False)
class GivenGrasps:
    """Grasps the user brought for one object (``--grasps``): checked, quaternions normalised."""

    poses: np.ndarray  # (n, 7)
    width_m: np.ndarray  # (n,), NaN where the file gives none
    sampler: tuple[str, ...]  # per grasp: "given", or the sampler a graspsim .npz records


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


def grasps_sha256(given: Mapping[str, GivenGrasps]) -> str:
    digest = hashlib.sha256()
    for name, grasps in given.items():
        digest.update(name.encode() + b"\0")
        digest.update(np.ascontiguousarray(grasps.poses, dtype="<f8").tobytes())
        digest.update(np.ascontiguousarray(grasps.width_m, dtype="<f8").tobytes())
        digest.update(",".join(grasps.sampler).encode())
    return digest.hexdigest()
