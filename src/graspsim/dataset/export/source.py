"""What an export reads from a graspsim dataset: checked once, then one group per (object, hand).

A file is refused (:class:`~graspsim.errors.InputError`) when it is not a graspsim dataset, is
damaged, or lacks an object's mesh (``objects/geometry/<i>/vertices`` and ``faces``), which the
exports write beside the grasps.
"""

from __future__ import annotations

import re
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from graspsim.dataset import reader, schema
from graspsim.errors import InputError

# ACRONYM's own name for the Franka hand (``gripper/type`` in its files).
ACRONYM_HAND_NAMES = {"panda": "panda"}
# GraspGen's gripper names (config/grippers/<name>.yaml) for the built-in hands it ships.
GRASPGEN_HAND_NAMES = {"panda": "franka_panda", "robotiq_2f85": "robotiq_2f_85"}


@dataclass(frozen=True)
class Group:
    """The grasps of one object made by one hand."""

    object_index: int
    gripper_index: int
    rows: np.ndarray  # (n,) rows into the dataset
    poses: np.ndarray  # (n, 7)
    labels: dict[str, np.ndarray]  # action -> (n,) bool, lift first


def safe_name(name: str) -> str:
    """A file name from an object's or hand's name (anything but [A-Za-z0-9._-] becomes _)."""
    cleaned = re.sub(r"[^A-Za-z0-9._-]", "_", name).strip(".")
    return cleaned or "_"


def check_meshes(path: Path) -> None:
    """Refuse a file that is not a graspsim dataset or lacks an object's mesh."""
    with reader.open_hdf5(path) as f:
        if f.attrs.get("format") != schema.FORMAT:
            raise InputError(f"{path}: not a graspsim dataset (no format attribute)")
        if schema.OBJECT_NAME not in f:
            raise InputError(f"{path}: damaged graspsim dataset (no {schema.OBJECT_NAME})")
        names = f[schema.OBJECT_NAME].asstr()[:]
        for i, name in enumerate(names):
            shape = f"{schema.OBJECTS}/{schema.geometry_path(i)}"
            if f"{shape}/vertices" not in f or f"{shape}/faces" not in f:
                raise InputError(
                    f"{path}: object {name!r} has no stored mesh ({shape}); export writes "
                    "each object's mesh, regenerate the file with this graspsim"
                )
            if f[f"{shape}/vertices"].shape[0] < 3 or f[f"{shape}/faces"].shape[0] < 1:
                raise InputError(f"{path}: object {name!r} has an empty stored mesh")


def open_source(path: Path) -> reader.Dataset:
    """The dataset, checked for everything an export needs."""
    path = Path(path)
    check_meshes(path)
    try:
        return reader.open(path)
    except (KeyError, ValueError, OSError) as exc:
        raise InputError(f"{path}: damaged graspsim dataset ({exc})") from None


def groups(dataset: reader.Dataset) -> Iterator[Group]:
    """One group per (object, hand), objects in table order, hands in table order within each;
    a pair without grasps is a group of none."""
    try:
        poses, objects, hands = dataset.poses, dataset.object_index, dataset.gripper_index
        labels = dataset.labels
    except (KeyError, ValueError, OSError) as exc:
        raise InputError(f"{dataset.path}: damaged graspsim dataset ({exc})") from None
    if not np.all(np.isfinite(poses)):
        raise InputError(f"{dataset.path}: damaged graspsim dataset (a pose is not finite)")
    for i in range(len(dataset.objects)):
        for h in range(len(dataset.grippers)):
            rows = np.flatnonzero((objects == i) & (hands == h))
            yield Group(
                object_index=i,
                gripper_index=h,
                rows=rows,
                poses=poses[rows],
                labels={a: labels[a][rows] for a in dataset.actions},
            )
