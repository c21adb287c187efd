"""The dataset's names, format version and reason code table: what a file promises its readers.

One HDF5 file per dataset (``docs/dataset.md`` shows the layout and how to read it with plain
h5py). Everything a reader can rely on is named here once, so the writer, the reader and the
documentation cannot drift apart.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from typing import Any

import numpy as np

# The file's kind and layout version. Readers refuse newer versions; bump on any change that an
# old reader would misread. Version 2 adds the hands (GRIPPER_INDEX, GRIPPERS); a file whose
# every grasp is the default hand's (TIAGo's) is still written as version 1, which an older
# reader reads right (it knows no other hand), so only a file with another hand is refused there.
FORMAT = "graspsim-dataset"
FORMAT_VERSION = 2

# Every reason a label can carry, in code order (``/reasons/<action>`` stores the index).
# Lift reasons (graspsim.sim.judge.LIFT_REASONS) first, then those the actions add
# (graspsim.sim.actions); tests/test_dataset_schema.py checks this list against the code. A
# reason the physics gives that is not listed here is appended to the file's own table rather
# than refused, so the table stored with each file (the ``codes`` attribute) is authoritative.
REASONS = (
    "ok",
    "collision",
    "approach_collision",
    "missed",
    "dropped",
    "slipped",
    "rotated",
    "lift_failed",
    "no_opening",
    "spilled",
    "blocked_opening",
    "toppled",
    "missed_target",
    "lifted_off",
    "dragged",
    "not_released",
)

# Paths in the file (docs/dataset.md shows the layout). Per-grasp columns, N rows each:
POSE = "grasps/pose"  # (N, 7) x y z qx qy qz qw, the grasp frame in the object frame
OBJECT_INDEX = "grasps/object_index"  # (N,) row into OBJECTS
WIDTH = "grasps/width_m"  # (N,) the sampler's contact width, NaN where none
SAMPLER = "grasps/sampler"  # (N,) antipodal | uniform | given
GRASP_COLUMNS = (POSE, OBJECT_INDEX, WIDTH, SAMPLER)
GRIPPER_INDEX = "grasps/gripper_index"  # (N,) row into GRIPPERS; absent: every grasp TIAGo's
OBJECTS = "objects"  # one row per object: the columns below, and GEOMETRY/<i>
OBJECT_NAME = f"{OBJECTS}/name"
OBJECT_STAGING = f"{OBJECTS}/staging"  # JSON text per object: where its labels were simulated
# One row per hand: name, spec (JSON), figures (JSON, as measured), the measured figures as
# columns (GRIPPER_FIGURES), model_sha256, and model/<h>/<file> (the hand's model folder, bytes).
GRIPPERS = "grippers"
GRIPPER_FIGURES = ("max_opening_m", "finger_force_n", "finger_length_m", "pad_travel_m")


def format_version_for(grippers: Iterable[str], default: str = "tiago") -> int:
    """The version a file is written in: 1 while every hand is ``default`` (TIAGo's)."""
    return 1 if set(grippers) <= {default} else FORMAT_VERSION


def gripper_model_path(index: int) -> str:
    """Hand ``index``'s model folder (``<file path>``: uint8 bytes), under GRIPPERS."""
    return f"model/{index}"


CODES = "codes"  # the attribute of a reasons dataset: its code table


def label_path(action: str) -> str:
    """``(N,) bool``: valid for ``action``."""
    return f"labels/{action}"


def reason_path(action: str) -> str:
    """``(N,) int``: the reason code (attribute ``codes``: the table)."""
    return f"reasons/{action}"


def metrics_path(action: str, metric: str | None = None) -> str:
    """The group of ``action``'s metrics, or one ``(N,) float32`` metric in it."""
    return f"metrics/{action}" if metric is None else f"metrics/{action}/{metric}"


# Robust labels (``generate --perturb K``), beside the nominal ``labels/<action>``: each grasp
# labelled in K perturbed worlds (graspsim.sim.perturb; the settings are the file's
# config ``sim.perturbation``). Per action: ``trials`` and ``successes`` (N,) int16 (of the
# worlds rolled out: adaptive K stops an action once its verdict is decided), ``valid`` (N,)
# bool (successes / trials >= perturbation.valid_threshold), ``outcomes`` (N, K) bool (world
# k's label; False where not rolled out) and ``rolled`` (N, K) bool (world k rolled out; a file
# without it, made before adaptive K, rolled out worlds k < trials).
ROBUST_COLUMNS = ("trials", "successes", "valid", "outcomes", "rolled")


def rolled_prefix(trials: np.ndarray, worlds: int) -> np.ndarray:
    """``(N, K)`` bool: worlds ``k < trials[i]``, the ``rolled`` of a file made before it."""
    return np.arange(worlds)[None, :] < np.asarray(trials)[:, None]


def robust_path(action: str, column: str | None = None) -> str:
    """The group of ``action``'s robust labels, or one of its :data:`ROBUST_COLUMNS`."""
    return f"robust/{action}" if column is None else f"robust/{action}/{column}"


def geometry_path(index: int) -> str:
    """Object ``index``'s mesh (``vertices``, ``faces``) and ``hulls/<j>``, under OBJECTS."""
    return f"geometry/{index}"


# Sampler names a grasp can carry in /grasps/sampler ("given": from the user's --grasps file).
SAMPLERS = ("antipodal", "uniform", "given")

# Storage: rows per HDF5 chunk of the per-grasp datasets, and their filter.
CHUNK_ROWS = 4096
COMPRESSION: dict[str, Any] = {"compression": "gzip", "compression_opts": 4, "shuffle": True}


def reason_table(occurred: Iterable[str]) -> tuple[str, ...]:
    """The code table of a file: :data:`REASONS`, then any other reason that occurred, sorted."""
    extra = sorted(set(occurred) - set(REASONS))
    return (*REASONS, *extra)


def flatten_metrics(metrics: Mapping[str, Any]) -> dict[str, float]:
    """An action's metrics as float columns: numbers and bools as they are (bools 0/1), a list
    ``name`` as ``name_0``, ``name_1``, ...; ``None`` becomes NaN; anything else is left out."""
    flat: dict[str, float] = {}
    for name, value in metrics.items():
        if isinstance(value, list | tuple):
            for i, item in enumerate(value):
                flat[f"{name}_{i}"] = _number(item)
        elif value is None or isinstance(value, bool | int | float):
            flat[name] = _number(value)
    return flat


def _number(value: Any) -> float:
    if value is None or not isinstance(value, bool | int | float):
        return math.nan
    return float(value)


# Views (``generate`` with ``views = K``): RGB-D renders of each object where its labels were
# simulated (graspsim.views; docs/dataset.md, docs/views.md). Under ``views/<object index>``:
# ``rgb`` (K, H, W, 3) uint8, ``depth`` (K, H, W) float32 metres along the optical axis (0:
# nothing seen), ``segmentation`` (K, H, W) int16 (attribute ``ids``: JSON class ids),
# ``intrinsics`` (K, 3, 3), ``T_world_camera`` (K, 4, 4, OpenCV axes), ``T_world_object`` (4, 4);
# attributes ``cameras`` (JSON list: head, shell, ...), ``table_height_m``, ``depth_noise``.
# A file without views has no ``views`` group (older readers ignore it: no version bump).
VIEWS = "views"
VIEW_ARRAYS = ("rgb", "depth", "segmentation", "intrinsics", "T_world_camera")
SEGMENT_IDS_ATTR = "ids"


def view_path(object_index: int, array: str | None = None) -> str:
    """Object ``object_index``'s views group, or one of its arrays."""
    base = f"{VIEWS}/{object_index}"
    return base if array is None else f"{base}/{array}"
