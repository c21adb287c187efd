"""Work-unit files that a crash cannot corrupt: what a generate run commits as it goes.

A generate run keeps its work in ``<out>.parts/``: ``job.json`` (the job's config, written before
any unit runs) and one ``<object>-<chunk>.npz`` per finished work unit (:class:`UnitResult`). A
unit's file is written under a temporary name, flushed to disk (fsync) and renamed into place:
rename is atomic on POSIX, so a ``kill -9`` at any moment leaves complete unit files and, at
worst, a temporary one that the next run deletes (:class:`ShardStore`). The merge into the final
HDF5 file is :mod:`graspsim.dataset.writer`'s.
"""

from __future__ import annotations

import contextlib
import json
import os
import shutil
import tempfile
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from graspsim.dataset import schema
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
    # action -> {"trials", "successes": (n,) int16, "valid": (n,) bool, "outcomes", "rolled":
    # (n, K) bool}
    # (schema.ROBUST_COLUMNS); empty without perturbed worlds.
    robust: dict[str, dict[str, np.ndarray]] = field(default_factory=dict)
    # Where the object stood (graspsim.scene.staging.staging_record); None: at the centre (a
    # unit written before staging existed).
    staging: dict[str, Any] | None = None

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
        robust: Mapping[str, Mapping[str, np.ndarray]] | None = None,
        staging: Mapping[str, Any] | None = None,
    ) -> UnitResult:
        """Columns from ``label_in_world`` results, one per grasp. Metrics are flattened
        (:func:`~graspsim.dataset.schema.flatten_metrics`); a metric absent for a grasp is NaN.
        ``robust``: the perturbed worlds' columns per action (:attr:`robust`)."""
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
            robust={a: dict(columns) for a, columns in (robust or {}).items()},
            staging=dict(staging) if staging is not None else None,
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
            **self._robust_arrays(),
            **({"staging": np.array(json.dumps(self.staging))} if self.staging else {}),
        }

    def _robust_arrays(self) -> dict[str, np.ndarray]:
        """``robust_actions`` and, per column, one array stacked over those actions (axis 1)."""
        if not self.robust:
            return {}
        actions = list(self.robust)
        packed = {"robust_actions": np.array(actions, dtype=str)}
        for column in schema.ROBUST_COLUMNS:
            packed[f"robust_{column}"] = np.stack([self.robust[a][column] for a in actions], 1)
        return packed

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
            robust={
                a: _robust_of(members, i)
                for i, a in enumerate(members.get("robust_actions", np.zeros(0, str)).tolist())
            },
            staging=json.loads(str(members["staging"])) if "staging" in members else None,
        )


def _robust_of(members: Mapping[str, np.ndarray], i: int) -> dict[str, np.ndarray]:
    """Robust action ``i``'s columns of a unit file; ``rolled`` derived (worlds k < trials) in a
    unit file written before adaptive K."""
    columns = {c: members[f"robust_{c}"][:, i] for c in schema.ROBUST_COLUMNS if c != "rolled"}
    if "robust_rolled" in members:
        columns["rolled"] = members["robust_rolled"][:, i]
    else:
        columns["rolled"] = schema.rolled_prefix(columns["trials"], columns["outcomes"].shape[1])
    return columns


def fsync(path: Path) -> None:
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
            fsync(staging / self.MANIFEST)
            os.replace(staging, self.dir)
            fsync(self.dir.parent)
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
            arrays: dict[str, Any] = result._arrays()
            np.savez(handle, **arrays)
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(tmp, final)
        fsync(self.dir)
        return final

    def remove(self) -> None:
        shutil.rmtree(self.dir, ignore_errors=True)
