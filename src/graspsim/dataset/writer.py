"""Writing datasets that a crash cannot corrupt: one committed file per work unit, then a merge.

A generate run keeps its work in ``<out>.parts/``: ``job.json`` (the job's config, written before
any unit runs) and one ``<object>-<chunk>.npz`` per finished work unit. A unit's file is written
under a temporary name, flushed to disk (fsync) and renamed into place: rename is atomic on
POSIX, so a ``kill -9`` at any moment leaves complete unit files and, at worst, a temporary one
that the next run deletes. When every unit is in, :func:`write_dataset` merges them, in the job's
order, into the final HDF5 file, again under a temporary name, renamed over ``<out>`` last.
Merging streams unit by unit, so memory stays bounded for any number of grasps.
"""

from __future__ import annotations

import contextlib
import json
import os
import shutil
import tempfile
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import h5py
import numpy as np

from graspsim.dataset import schema
from graspsim.dataset.objects import StoredObject
from graspsim.errors import InputError


@dataclass(eq=False)
class UnitResult:
    """The labelled grasps of one work unit, as columns (n grasps)."""

    key: str  # "<object>-<chunk>", the unit's file name
    object_name: str
    poses: np.ndarray  # (n, 7) float64
    width_m: np.ndarray  # (n,) float64
    sampler: np.ndarray  # (n,) str
    labels: dict[str, np.ndarray]  # action -> (n,) bool
    reasons: dict[str, np.ndarray]  # action -> (n,) str
    metrics: dict[str, dict[str, np.ndarray]]  # action -> metric -> (n,) float32

    def __len__(self) -> int:
        return len(self.poses)

    @classmethod
    def from_outcomes(
        cls,
        key: str,
        object_name: str,
        poses: np.ndarray,
        width_m: np.ndarray,
        sampler: Sequence[str],
        actions: Sequence[str],
        outcomes: Sequence[Mapping[str, Mapping[str, Any]]],
    ) -> UnitResult:
        """Columns from ``label_in_world`` results, one per grasp. Metrics are flattened
        (:func:`~graspsim.dataset.schema.flatten_metrics`); a metric absent for a grasp is NaN."""
        n = len(outcomes)
        labels, reasons, metrics = {}, {}, {}
        for action in actions:
            labels[action] = np.array([bool(o[action]["valid"]) for o in outcomes], dtype=bool)
            reasons[action] = np.array([str(o[action]["reason"]) for o in outcomes], dtype=str)
            columns: dict[str, np.ndarray] = {}
            for row, outcome in enumerate(outcomes):
                for name, value in schema.flatten_metrics(outcome[action]["metrics"]).items():
                    if name not in columns:
                        columns[name] = np.full(n, np.nan, dtype=np.float32)
                    columns[name][row] = value
            metrics[action] = dict(sorted(columns.items()))
        return cls(
            key=key,
            object_name=object_name,
            poses=np.asarray(poses, dtype=np.float64).reshape(n, 7),
            width_m=np.asarray(width_m, dtype=np.float64).reshape(n),
            sampler=np.asarray(sampler, dtype=str).reshape(n),
            labels=labels,
            reasons=reasons,
            metrics=metrics,
        )

    # A unit file is an .npz of a few packed arrays (one read per kind, not per column):
    # labels and reasons (n, actions); metrics (n, K) with their "<action>/<metric>" names.
    def _arrays(self) -> dict[str, np.ndarray]:
        actions = list(self.labels)
        n = len(self)
        names = [f"{a}/{m}" for a in actions for m in self.metrics[a]]
        columns = [self.metrics[a][m] for a in actions for m in self.metrics[a]]
        return {
            "object": np.array(self.object_name),
            "pose": self.poses,
            "width_m": self.width_m,
            "sampler": self.sampler,
            "actions": np.array(actions, dtype=str),
            "labels": np.stack([self.labels[a] for a in actions], axis=1).reshape(n, len(actions)),
            "reasons": np.stack([self.reasons[a] for a in actions], axis=1).reshape(
                n, len(actions)
            ),
            "metric_names": np.array(names, dtype=str),
            "metrics": np.stack(columns, axis=1) if columns else np.zeros((n, 0), np.float32),
        }

    @classmethod
    def load(cls, path: Path) -> UnitResult:
        with np.load(path, allow_pickle=False) as data:
            members = {name: data[name] for name in data.files}
        actions = members["actions"].tolist()
        metrics: dict[str, dict[str, np.ndarray]] = {a: {} for a in actions}
        for k, name in enumerate(members["metric_names"].tolist()):
            action, _, metric = name.partition("/")
            metrics[action][metric] = members["metrics"][:, k]
        return cls(
            key=path.stem,
            object_name=str(members["object"]),
            poses=members["pose"],
            width_m=members["width_m"],
            sampler=members["sampler"],
            labels={a: members["labels"][:, i] for i, a in enumerate(actions)},
            reasons={a: members["reasons"][:, i] for i, a in enumerate(actions)},
            metrics=metrics,
        )


def _fsync(path: Path) -> None:
    """Flush a file's data, or a folder's entries (a rename in it), to disk."""
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


class ShardStore:
    """``<out>.parts/``: the committed work units of a generate run that has not merged yet."""

    MANIFEST = "job.json"
    LOCK = ".lock"

    def __init__(self, out: Path) -> None:
        self.out = Path(out)
        self.dir = self.out.with_name(self.out.name + ".parts")
        self._lock_fd: int | None = None

    def exists(self) -> bool:
        return self.dir.is_dir()

    def create(self, manifest: Mapping[str, Any]) -> None:
        """Create the folder with its ``job.json`` in one atomic rename."""
        self.dir.parent.mkdir(parents=True, exist_ok=True)
        staging = Path(tempfile.mkdtemp(prefix=f".{self.dir.name}.tmp-", dir=self.dir.parent))
        try:
            (staging / self.MANIFEST).write_text(json.dumps(manifest, indent=1, sort_keys=True))
            (staging / self.LOCK).touch()
            _fsync(staging / self.MANIFEST)
            os.replace(staging, self.dir)
            _fsync(self.dir.parent)
        finally:
            if staging.exists():
                shutil.rmtree(staging, ignore_errors=True)

    def manifest(self) -> dict[str, Any]:
        try:
            return json.loads((self.dir / self.MANIFEST).read_text())
        except (OSError, ValueError) as exc:
            raise InputError(
                f"{self.dir} is damaged ({exc}); remove it or use --overwrite to start again"
            ) from None

    @contextlib.contextmanager
    def locked(self) -> Iterator[None]:
        """Hold an exclusive lock on the folder: two runs never write the same dataset."""
        import fcntl

        (self.dir / self.LOCK).touch()
        fd = os.open(self.dir / self.LOCK, os.O_RDWR)
        try:
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                raise InputError(f"another graspsim generate is writing {self.out}") from None
            yield
        finally:
            os.close(fd)

    def done(self) -> set[str]:
        """Keys of the committed units."""
        return {p.stem for p in self.dir.glob("*.npz") if not p.name.startswith(".")}

    def path(self, key: str) -> Path:
        return self.dir / f"{key}.npz"

    def clean_temporaries(self) -> None:
        """Delete unit files a killed run left half-written (never renamed into place)."""
        for leftover in self.dir.glob(".tmp-*"):
            leftover.unlink(missing_ok=True)

    def commit(self, result: UnitResult) -> Path:
        """Write one unit's file: temporary name, fsync, atomic rename, fsync the folder."""
        final = self.path(result.key)
        tmp = self.dir / f".tmp-{result.key}-{os.getpid()}.npz"
        with open(tmp, "wb") as handle:
            np.savez(handle, **result._arrays())
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(tmp, final)
        _fsync(self.dir)
        return final

    def remove(self) -> None:
        shutil.rmtree(self.dir, ignore_errors=True)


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


def _write_objects(f: h5py.File, objects: Sequence[StoredObject]) -> None:
    group = f.create_group("objects")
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
    for index, stored in enumerate(objects):
        shape = group.create_group(f"geometry/{index}")
        shape.create_dataset("vertices", data=stored.vertices, **schema.COMPRESSION)
        shape.create_dataset("faces", data=stored.faces, **schema.COMPRESSION)
        hulls = shape.create_group("hulls")
        for h, hull in enumerate(stored.hulls):
            hulls.create_dataset(f"{h:03d}", data=np.asarray(hull, dtype=np.float32))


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


def write_dataset(
    out: Path,
    *,
    attrs: Mapping[str, Any],
    actions: Sequence[str],
    objects: Sequence[StoredObject],
    units: Sequence[tuple[int, Path]],
) -> int:
    """Merge unit files ``(object index, path)``, in the given order, into the HDF5 file ``out``.

    The file is written beside ``out`` under a temporary name, fsynced and renamed over ``out``:
    a crash during the merge leaves the old ``out`` (or none) and the unit files intact. Returns
    the number of grasps.
    """
    # First pass (cheap: unit files are small): sizes, the union of metric names, reasons seen.
    total = 0
    metric_names: dict[str, set[str]] = {a: set() for a in actions}
    occurred: set[str] = set()
    for _, path in units:
        unit = UnitResult.load(path)
        total += len(unit)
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
            _write_objects(f, objects)
            sampler_dtype = f"S{max(len(s) for s in schema.SAMPLERS)}"
            columns = {
                "grasps/pose": _create(f, "grasps/pose", (total, 7), np.float64),
                "grasps/object_index": _create(f, "grasps/object_index", (total,), np.int32),
                "grasps/width_m": _create(f, "grasps/width_m", (total,), np.float64),
                "grasps/sampler": _create(f, "grasps/sampler", (total,), sampler_dtype),
            }
            for action in actions:
                columns[f"labels/{action}"] = _create(f, f"labels/{action}", (total,), bool)
                reasons = _create(f, f"reasons/{action}", (total,), code_dtype)
                reasons.attrs["codes"] = list(codes)
                columns[f"reasons/{action}"] = reasons
                for name in sorted(metric_names[action]):
                    key = f"metrics/{action}/{name}"
                    columns[key] = _create(f, key, (total,), np.float32, fillvalue=np.nan)
            block = _Block(columns)
            for index, path in units:
                unit = UnitResult.load(path)
                n = len(unit)
                rows = {
                    "grasps/pose": unit.poses,
                    "grasps/object_index": np.full(n, index, dtype=np.int32),
                    "grasps/width_m": unit.width_m,
                    "grasps/sampler": np.char.encode(unit.sampler.astype(str), "ascii"),
                }
                for action in actions:
                    rows[f"labels/{action}"] = unit.labels[action]
                    rows[f"reasons/{action}"] = np.array(
                        [code_of[r] for r in unit.reasons[action].tolist()], dtype=code_dtype
                    )
                    for name in metric_names[action]:
                        column = unit.metrics[action].get(name)
                        rows[f"metrics/{action}/{name}"] = (
                            np.full(n, np.nan, dtype=np.float32) if column is None else column
                        )
                block.add(rows, n)
            block.flush()
        _fsync(tmp)
        os.replace(tmp, out)
        _fsync(out.parent)
    finally:
        tmp.unlink(missing_ok=True)
    return total
