"""Merging a run's committed unit files into the final HDF5 file, in the job's order.

The file is written beside ``<out>`` under a temporary name, flushed (fsync) and renamed over
``<out>`` last, so a crash during the merge leaves the old file (or none) and the unit files
(:mod:`graspsim.dataset.shards`) intact. Merging streams unit by unit, so memory stays bounded
for any number of grasps. Every path in the file is named in :mod:`graspsim.dataset.schema`.
"""

from __future__ import annotations

import json
import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import h5py
import numpy as np

from graspsim.dataset import schema
from graspsim.dataset.grippers import StoredGripper
from graspsim.dataset.objects import StoredObject
from graspsim.dataset.shards import UnitResult, fsync
from graspsim.errors import GraspsimError

# --------------------------------------------------------------------------- the final file


def _string_column(values: Sequence[str]) -> np.ndarray:
    """Short ASCII strings (names, samplers) as fixed-length bytes: compact, ``.asstr()`` reads."""
    width = max([1, *(len(v) for v in values)])
    return np.array([v.encode("ascii") for v in values], dtype=f"S{width}")


def _create(group: h5py.Group, name: str, shape: tuple[int, ...], dtype: Any, **kwargs):
    rows = max(1, min(shape[0], schema.CHUNK_ROWS))
    return group.create_dataset(
        name, shape=shape, dtype=dtype, chunks=(rows, *shape[1:]),
        maxshape=(None, *shape[1:]), **schema.COMPRESSION, **kwargs,
    )  # fmt: skip


def _write_objects(
    f: h5py.File,
    objects: Sequence[StoredObject],
    stagings: Mapping[int, dict[str, Any] | None],
) -> None:
    group = f.create_group(schema.OBJECTS)
    text = h5py.string_dtype("utf-8")
    group["name"] = _string_column([o.name for o in objects])
    group["family"] = _string_column([o.family for o in objects])
    group["source"] = _string_column([o.source for o in objects])
    group["mesh_sha256"] = _string_column([o.mesh_sha256 for o in objects])
    group["mass_kg"] = np.array([o.mass_kg for o in objects], dtype=np.float64)
    group["extents_m"] = np.array([o.extents_m for o in objects], dtype=np.float64).reshape(-1, 3)
    group.create_dataset(
        "opening", data=[json.dumps(o.opening) for o in objects], dtype=text
    )  # JSON text: {"center_m", "normal", "inner_radius_m", "outer_radius_m"} or null
    group.create_dataset(
        "record", data=[json.dumps(o.record, sort_keys=True) for o in objects], dtype=text
    )  # the full object.json (density, inertia, provenance, ...)
    group["hulls_key"] = _string_column([o.hulls_key for o in objects])
    group.create_dataset(
        "staging", data=[json.dumps(stagings.get(i)) for i in range(len(objects))], dtype=text
    )  # JSON text: {"spot", "overhang_m", "position_m"} where its labels were simulated, or null
    for index, stored in enumerate(objects):
        shape = group.create_group(schema.geometry_path(index))
        shape.create_dataset("vertices", data=stored.vertices, **schema.COMPRESSION)
        shape.create_dataset("faces", data=stored.faces, **schema.COMPRESSION)
        hulls = shape.create_group("hulls")
        for h, hull in enumerate(stored.hulls):
            hulls.create_dataset(f"{h:03d}", data=np.asarray(hull, dtype=np.float32))


def _write_grippers(f: h5py.File, grippers: Sequence[StoredGripper]) -> None:
    group = f.create_group(schema.GRIPPERS)
    text = h5py.string_dtype("utf-8")
    group["name"] = _string_column([g.name for g in grippers])
    group.create_dataset(
        "spec", data=[json.dumps(g.spec, sort_keys=True) for g in grippers], dtype=text
    )  # the GripperSpec: names in the MJCF, ctrl range, figures it was written with
    group.create_dataset(
        "figures", data=[json.dumps(g.figures, sort_keys=True) for g in grippers], dtype=text
    )  # measure_gripper's figures, as measured when the file was made
    for name in schema.GRIPPER_FIGURES:
        group[name] = np.array([float(g.figures.get(name, np.nan)) for g in grippers])
    group["pad_size_m"] = np.array(
        [g.figures.get("pad_size_m", [np.nan] * 3) for g in grippers], dtype=np.float64
    ).reshape(-1, 3)
    group["model_sha256"] = _string_column([g.model_sha256 for g in grippers])
    for index, stored in enumerate(grippers):
        model = group.create_group(schema.gripper_model_path(index))
        for path, data in stored.files.items():
            model.create_dataset(
                path, data=np.frombuffer(data, dtype=np.uint8), **schema.COMPRESSION
            )


class _Block:
    """Rows gathered from unit files and written to their datasets every ``CHUNK_ROWS`` rows:
    whole-chunk writes, memory bounded by one chunk of every column."""

    def __init__(self, datasets: Mapping[str, h5py.Dataset]) -> None:
        self.datasets = datasets
        self.pending: dict[str, list[np.ndarray]] = {name: [] for name in datasets}
        self.start = 0
        self.rows = 0

    def add(self, columns: Mapping[str, np.ndarray], rows: int) -> None:
        for name, values in columns.items():
            self.pending[name].append(values)
        self.rows += rows
        if self.rows >= schema.CHUNK_ROWS:
            self.flush()

    def flush(self) -> None:
        if self.rows:
            for name, parts in self.pending.items():
                self.datasets[name][self.start : self.start + self.rows] = np.concatenate(parts)
                parts.clear()
        self.start += self.rows
        self.rows = 0


def _write_views(f: h5py.File, views: Sequence[tuple[int, Path]]) -> None:
    """Each object's committed views npz (``graspsim.generate.views``) under ``views/<i>``:
    one chunk per image, compressed."""
    for index, path in views:
        with np.load(path, allow_pickle=False) as stored:
            group = f.create_group(schema.view_path(index))
            for name in schema.VIEW_ARRAYS:
                data = stored[name]
                group.create_dataset(
                    name, data=data, chunks=(1, *data.shape[1:]), **schema.COMPRESSION
                )
            group["T_world_object"] = stored["T_world_object"]
            group["segmentation"].attrs[schema.SEGMENT_IDS_ATTR] = str(stored["segmentation_ids"])
            group.attrs["cameras"] = str(stored["cameras"])
            group.attrs["table_height_m"] = float(stored["table_height_m"])
            group.attrs["depth_noise"] = str(stored["depth_noise"])


def _triple(unit: tuple[int, Path] | tuple[int, int, Path]) -> tuple[int, int, Path]:
    """``(object index, gripper index, path)``; a pair is the default hand's (index 0)."""
    *indices, path = unit
    return int(indices[0]), int(indices[1]) if len(indices) > 1 else 0, Path(path)


def write_dataset(
    out: Path,
    *,
    attrs: Mapping[str, Any],
    actions: Sequence[str],
    objects: Sequence[StoredObject],
    units: Sequence[tuple[int, Path] | tuple[int, int, Path]],
    grippers: Sequence[StoredGripper] | None = None,
    views: Sequence[tuple[int, Path]] | None = None,
) -> int:
    """Merge unit files ``(object index, path)`` or ``(object index, gripper index, path)``, in
    the given order, into the HDF5 file ``out``. ``grippers``: the file's hand table, and each
    grasp's row in it (``grasps/gripper_index``); None writes neither (a file of TIAGo's alone,
    as before hands were stored). ``views``: ``(object index, npz)`` of each object's committed
    views, stored under ``views/<object index>`` (None: a file without views).

    The file is written beside ``out`` under a temporary name, fsynced and renamed over ``out``:
    a crash during the merge leaves the old ``out`` (or none) and the unit files intact. Returns
    the number of grasps.
    """
    # First pass (cheap: unit files are small): sizes, the union of metric names, reasons seen.
    merged = [_triple(unit) for unit in units]
    total = 0
    metric_names: dict[str, set[str]] = {a: set() for a in actions}
    occurred: set[str] = set()
    robust_worlds = 0  # K, the perturbed worlds per grasp (0: no robust labels)
    stagings: dict[int, dict[str, Any] | None] = {}  # per object, as its units recorded it
    for index, _, path in merged:
        unit = UnitResult.load(path)
        total += len(unit)
        if stagings.setdefault(index, unit.staging) != unit.staging:
            raise GraspsimError(f"the units of object {index} disagree on its staging")
        for columns in unit.robust.values():
            robust_worlds = max(robust_worlds, columns["outcomes"].shape[1])
        for action in actions:
            metric_names[action].update(unit.metrics.get(action, {}))
            occurred.update(unit.reasons[action].tolist())
    codes = schema.reason_table(occurred)
    code_of = {reason: i for i, reason in enumerate(codes)}
    code_dtype = np.int8 if len(codes) < 128 else np.int16

    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_name(f".{out.name}.tmp-{os.getpid()}")
    try:
        with h5py.File(tmp, "w") as f:
            f.attrs["format"] = schema.FORMAT
            for key, value in attrs.items():
                f.attrs[key] = value
            f.attrs["actions"] = list(actions)
            _write_objects(f, objects, stagings)
            if grippers is not None:
                _write_grippers(f, grippers)
            if views:
                _write_views(f, views)
            sampler_dtype = f"S{max(len(s) for s in schema.SAMPLERS)}"
            columns = {
                schema.POSE: _create(f, schema.POSE, (total, 7), np.float64),
                schema.OBJECT_INDEX: _create(f, schema.OBJECT_INDEX, (total,), np.int32),
                schema.WIDTH: _create(f, schema.WIDTH, (total,), np.float64),
                schema.SAMPLER: _create(f, schema.SAMPLER, (total,), sampler_dtype),
            }
            if grippers is not None:
                columns[schema.GRIPPER_INDEX] = _create(f, schema.GRIPPER_INDEX, (total,), np.int32)
            for action in actions:
                label, reason = schema.label_path(action), schema.reason_path(action)
                columns[label] = _create(f, label, (total,), bool)
                reasons = _create(f, reason, (total,), code_dtype)
                reasons.attrs[schema.CODES] = list(codes)
                columns[reason] = reasons
                for name in sorted(metric_names[action]):
                    key = schema.metrics_path(action, name)
                    columns[key] = _create(f, key, (total,), np.float32, fillvalue=np.nan)
                if robust_worlds:
                    for part, shape, dtype in (
                        ("trials", (total,), np.int16),
                        ("successes", (total,), np.int16),
                        ("valid", (total,), bool),
                        ("outcomes", (total, robust_worlds), bool),
                        ("rolled", (total, robust_worlds), bool),
                    ):
                        key = schema.robust_path(action, part)
                        columns[key] = _create(f, key, shape, dtype)
            block = _Block(columns)
            for index, hand, path in merged:
                unit = UnitResult.load(path)
                n = len(unit)
                rows = {
                    schema.POSE: unit.poses,
                    schema.OBJECT_INDEX: np.full(n, index, dtype=np.int32),
                    schema.WIDTH: unit.width_m,
                    schema.SAMPLER: np.char.encode(unit.sampler.astype(str), "ascii"),
                }
                if grippers is not None:
                    rows[schema.GRIPPER_INDEX] = np.full(n, hand, dtype=np.int32)
                for action in actions:
                    rows[schema.label_path(action)] = unit.labels[action]
                    rows[schema.reason_path(action)] = np.array(
                        [code_of[r] for r in unit.reasons[action].tolist()], dtype=code_dtype
                    )
                    for name in metric_names[action]:
                        column = unit.metrics[action].get(name)
                        rows[schema.metrics_path(action, name)] = (
                            np.full(n, np.nan, dtype=np.float32) if column is None else column
                        )
                    if robust_worlds:
                        robust = unit.robust[action]
                        for name in schema.ROBUST_COLUMNS:
                            rows[schema.robust_path(action, name)] = robust[name]
                block.add(rows, n)
            block.flush()
        fsync(tmp)
        os.replace(tmp, out)
        fsync(out.parent)
    finally:
        tmp.unlink(missing_ok=True)
    return total
