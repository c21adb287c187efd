"""Reading datasets: :func:`open` checks a file once and returns a :class:`Dataset`.

The arrays are read when first used and kept; the file is not held open in between. A file that
is not HDF5, truncated, foreign (not written by graspsim) or of a newer format raises
:class:`~graspsim.errors.InputError` at :func:`open`.
"""

from __future__ import annotations

import builtins
import hashlib
import json
from collections.abc import Iterator, Mapping
from functools import cached_property
from pathlib import Path
from typing import TYPE_CHECKING, Any

import h5py
import numpy as np

from graspsim.assets.objects import ObjectRecord
from graspsim.config import Config
from graspsim.dataset import schema
from graspsim.dataset.grippers import StoredGripper
from graspsim.dataset.objects import StoredObject
from graspsim.errors import InputError

if TYPE_CHECKING:
    from graspsim.assets.grippers import GripperSpec

FRAME_COLUMNS = (
    "grasp_index", "x", "y", "z", "qx", "qy", "qz", "qw",
    "object", "family", "action", "label", "reason",
)  # fmt: skip
# to_frame()'s extra columns for a dataset with robust labels (``generate --perturb K``).
ROBUST_FRAME_COLUMNS = ("robust_trials", "robust_successes", "robust_rate", "robust_valid")


def open_hdf5(path: Path) -> h5py.File:
    """The file opened read-only; any failure to open it as HDF5 is an InputError."""
    if not path.is_file():
        raise InputError(f"no such dataset file: {path}")
    try:
        return h5py.File(path, "r")
    except OSError as exc:
        text = str(exc)
        if "truncated" in text:
            why = "truncated HDF5 file (an interrupted copy or write?)"
        elif "signature" in text:
            why = "not an HDF5 file"
        else:
            why = f"unreadable HDF5 file ({text})"
        raise InputError(f"{path}: {why}") from None


class _LazyMetrics(Mapping):
    """``action -> {metric: (N,) float32}``, each action read from the file on first use."""

    def __init__(self, dataset: Dataset) -> None:
        self._dataset = dataset
        self._cache: dict[str, dict[str, np.ndarray]] = {}

    def __getitem__(self, action: str) -> dict[str, np.ndarray]:
        if action not in self._dataset.actions:
            raise KeyError(action)
        if action not in self._cache:
            with self._dataset._file() as f:
                group = f.get(schema.metrics_path(action))
                names = [] if group is None else sorted(group)
                self._cache[action] = {name: group[name][:] for name in names}
        return self._cache[action]

    def __iter__(self) -> Iterator[str]:
        return iter(self._dataset.actions)

    def __len__(self) -> int:
        return len(self._dataset.actions)


class Dataset:
    """A labelled grasp dataset (see ``docs/dataset.md``). Arrays have one row per grasp."""

    def __init__(self, path: Path) -> None:
        self.path = Path(path)
        with open_hdf5(self.path) as f:
            self._check(f)
            attrs = f.attrs
            self.format_version = int(attrs["format_version"])
            self.graspsim_version = str(attrs.get("graspsim_version", ""))
            self.created_utc = str(attrs.get("created_utc", ""))
            self.seed = int(attrs["seed"])
            self.config: dict[str, Any] = json.loads(attrs["config"])
            self.actions: list[str] = [str(a) for a in attrs["actions"]]
            self.objects: list[StoredObject] = self._read_objects(f)
            self.grippers: list[StoredGripper] = self._read_grippers(f)
            self._stores_hands = schema.GRIPPER_INDEX in f
            self._n = int(f[schema.POSE].shape[0])
        self.metrics: Mapping[str, dict[str, np.ndarray]] = _LazyMetrics(self)

    # ------------------------------------------------------------------ checks

    def _check(self, f: h5py.File) -> None:
        where = str(self.path)
        if f.attrs.get("format") != schema.FORMAT or "format_version" not in f.attrs:
            raise InputError(f"{where}: not a graspsim dataset (no format attribute)")
        version = int(f.attrs["format_version"])
        if version > schema.FORMAT_VERSION:
            raise InputError(
                f"{where}: written in dataset format {version}, newer than this graspsim reads "
                f"({schema.FORMAT_VERSION}); upgrade graspsim"
            )
        try:
            actions = [str(a) for a in f.attrs["actions"]]
            json.loads(f.attrs["config"])
            n = f[schema.POSE].shape[0]
            names = list(schema.GRASP_COLUMNS[1:])
            names += [schema.label_path(a) for a in actions]
            names += [schema.reason_path(a) for a in actions]
            for name in names:
                if f[name].shape[0] != n:
                    raise InputError(f"{where}: {name} has {f[name].shape[0]} rows, not {n}")
            for a in actions:
                f[schema.reason_path(a)].attrs[schema.CODES]  # noqa: B018  (must exist)
            n_objects = f[schema.OBJECT_NAME].shape[0]
            index = f[schema.OBJECT_INDEX][:]
        except (KeyError, ValueError, OSError) as exc:
            raise InputError(f"{where}: damaged graspsim dataset ({exc})") from None
        if len(index) and (index.min() < 0 or index.max() >= n_objects):
            raise InputError(f"{where}: damaged graspsim dataset (object_index out of range)")
        if (schema.GRIPPER_INDEX in f) != (schema.GRIPPERS in f):
            raise InputError(f"{where}: damaged graspsim dataset (gripper_index without grippers)")
        if schema.GRIPPER_INDEX in f:
            try:
                hands = f[schema.GRIPPER_INDEX][:]
                n_hands = f[f"{schema.GRIPPERS}/name"].shape[0]
            except (KeyError, ValueError, OSError) as exc:
                raise InputError(f"{where}: damaged graspsim dataset ({exc})") from None
            if len(hands) != n:
                raise InputError(f"{where}: {schema.GRIPPER_INDEX} has {len(hands)} rows, not {n}")
            if len(hands) and (hands.min() < 0 or hands.max() >= n_hands):
                raise InputError(f"{where}: damaged graspsim dataset (gripper_index out of range)")

    def _file(self) -> h5py.File:
        return open_hdf5(self.path)

    def _read_objects(self, f: h5py.File) -> list[StoredObject]:
        group = f[schema.OBJECTS]
        records = [json.loads(text) for text in group["record"].asstr()[:]]
        sources = group["source"].asstr()[:]
        keys = group["hulls_key"].asstr()[:]
        objects = []
        for i, record in enumerate(records):
            shape = group[schema.geometry_path(i)]
            hulls = shape["hulls"]
            objects.append(
                StoredObject(
                    record=record,
                    source=str(sources[i]),
                    vertices=shape["vertices"][:],
                    faces=shape["faces"][:],
                    hulls=tuple(hulls[h][:].astype(np.float64) for h in sorted(hulls)),
                    hulls_key=str(keys[i]),
                )
            )
        return objects

    def _read_grippers(self, f: h5py.File) -> list[StoredGripper]:
        """The hand table; a file made before hands were stored holds TIAGo's alone."""
        if schema.GRIPPERS not in f:
            return [StoredGripper.default()]
        group = f[schema.GRIPPERS]
        specs = [json.loads(text) for text in group["spec"].asstr()[:]]
        figures = [json.loads(text) for text in group["figures"].asstr()[:]]
        hands = []
        for i, (spec, measured) in enumerate(zip(specs, figures, strict=True)):
            files: dict[str, bytes] = {}
            model = group[schema.gripper_model_path(i)]

            def collect(name: str, item: Any, files: dict[str, bytes] = files) -> None:
                if isinstance(item, h5py.Dataset):
                    files[name] = item[:].tobytes()

            model.visititems(collect)
            hands.append(StoredGripper(spec, measured, files))
        return hands

    # ------------------------------------------------------------------ arrays

    def __len__(self) -> int:
        return self._n

    def _read(self, name: str) -> np.ndarray:
        with self._file() as f:
            try:
                return f[name][:]
            except OSError as exc:
                raise InputError(f"{self.path}: cannot read {name} ({exc})") from None

    @cached_property
    def poses(self) -> np.ndarray:
        """(N, 7) float64: x, y, z, qx, qy, qz, qw of the grasp frame in the object frame."""
        return self._read(schema.POSE)

    @cached_property
    def object_index(self) -> np.ndarray:
        """(N,) int: index into :attr:`objects`."""
        return self._read(schema.OBJECT_INDEX).astype(np.int64)

    @cached_property
    def gripper_index(self) -> np.ndarray:
        """(N,) int: index into :attr:`grippers` (all 0, TIAGo's, in a file made before hands
        were stored)."""
        if not self._stores_hands:
            return np.zeros(len(self), dtype=np.int64)
        return self._read(schema.GRIPPER_INDEX).astype(np.int64)

    @property
    def gripper_names(self) -> list[str]:
        return [g.name for g in self.grippers]

    def gripper(self, key: int | str) -> GripperSpec:
        """A stored hand (index into :attr:`grippers` or name) as a :class:`GripperSpec`,
        rebuilt from the file alone (``StoredGripper.materialize``)."""
        names = self.gripper_names
        if isinstance(key, str):
            if key not in names:
                raise InputError(
                    f"gripper {key!r} is not in {self.path} (it has {', '.join(names)})"
                )
            key = names.index(key)
        if not 0 <= int(key) < len(self.grippers):
            raise InputError(f"gripper index {key} out of range (0..{len(self.grippers) - 1})")
        return self.grippers[int(key)].materialize()

    @cached_property
    def width_m(self) -> np.ndarray:
        """(N,) float64: the sampler's contact width (NaN where unknown, e.g. uniform)."""
        return self._read(schema.WIDTH)

    @cached_property
    def sampler(self) -> np.ndarray:
        """(N,) str: ``antipodal``, ``uniform`` or ``given``."""
        return self._read(schema.SAMPLER).astype(str)

    @cached_property
    def labels(self) -> dict[str, np.ndarray]:
        """``action -> (N,) bool``."""
        return {a: self._read(schema.label_path(a)).astype(bool) for a in self.actions}

    @cached_property
    def reason_codes(self) -> dict[str, tuple[str, ...]]:
        """``action -> code table`` (code -> reason name), as stored."""
        with self._file() as f:
            return {
                a: tuple(str(c) for c in f[schema.reason_path(a)].attrs[schema.CODES])
                for a in self.actions
            }

    @cached_property
    def reasons(self) -> dict[str, np.ndarray]:
        """``action -> (N,) str``: ``ok`` for a valid label, else why not."""
        decoded = {}
        for action in self.actions:
            table = np.array(self.reason_codes[action], dtype=str)
            decoded[action] = table[self._read(schema.reason_path(action))]
        return decoded

    @cached_property
    def robust(self) -> dict[str, dict[str, np.ndarray]]:
        """``action -> {"trials", "successes", "valid", "outcomes", "rolled"}``
        (``schema.ROBUST_COLUMNS``) of a dataset generated with ``--perturb K``; empty otherwise.
        ``labels`` stays the nominal label. A file made before adaptive K has no ``rolled``:
        its worlds k < trials were rolled out."""
        with self._file() as f:
            present = [a for a in self.actions if schema.robust_path(a) in f]
            stored = {a: schema.robust_path(a, "rolled") in f for a in present}
        robust = {}
        for a in present:
            columns = {
                c: self._read(schema.robust_path(a, c))
                for c in schema.ROBUST_COLUMNS
                if c != "rolled" or stored[a]
            }
            if not stored[a]:
                columns["rolled"] = schema.rolled_prefix(
                    columns["trials"], columns["outcomes"].shape[1]
                )
            robust[a] = columns
        return robust

    @property
    def object_names(self) -> list[str]:
        return [o.name for o in self.objects]

    @property
    def job(self) -> dict[str, Any]:
        """The job that made the file (objects, grasps per object, sampler, seed, ...)."""
        return self.config.get("job", {})

    @property
    def sim_config(self) -> Config:
        """The physics :class:`~graspsim.config.Config` the labels were simulated with."""
        return Config.from_dict(self.config.get("sim", {}))

    @cached_property
    def sha256(self) -> str:
        """sha256 of the file's bytes (identifies the exact file, e.g. in a model card)."""
        digest = hashlib.sha256()
        with builtins.open(self.path, "rb") as handle:
            for block in iter(lambda: handle.read(1 << 20), b""):
                digest.update(block)
        return digest.hexdigest()

    # ------------------------------------------------------------------ objects

    def object_of(self, key: int | str) -> StoredObject:
        """A stored object by index into :attr:`objects` or by name."""
        if isinstance(key, str):
            names = self.object_names
            if key not in names:
                raise InputError(f"{key!r} is not in {self.path} (it has {', '.join(names)})")
            return self.objects[names.index(key)]
        if not 0 <= int(key) < len(self.objects):
            raise InputError(f"object index {key} out of range (0..{len(self.objects) - 1})")
        return self.objects[int(key)]

    @cached_property
    def stagings(self) -> list[dict[str, Any] | None]:
        """Where each object stood when its labels were simulated (``objects/staging``:
        ``{"spot", "overhang_m", "position_m"}``); None for a file made before staging (the
        table's centre)."""
        with self._file() as f:
            if schema.OBJECT_STAGING not in f:
                return [None] * len(self.objects)
            return [json.loads(text) for text in f[schema.OBJECT_STAGING].asstr()[:]]

    def object_config(self, key: int | str) -> Config:
        """:attr:`sim_config` with the object's staging (index or name): the config its
        labels' world was built from."""
        from graspsim.scene.staging import staged_config

        return staged_config(self.sim_config, self.stagings[self._object_index(key)])

    def record(self, key: int | str) -> ObjectRecord:
        """The stored object (index or name) rebuilt as a library :class:`ObjectRecord` from the
        file alone (its record, mesh and hulls; written once into the graspsim cache), ready for
        ``TrialWorld.build`` on a machine that never had the object."""
        return self.object_of(key).materialize()

    # ------------------------------------------------------------------ views

    @property
    def has_views(self) -> bool:
        """Whether the file holds RGB-D views (a job with ``views = K``)."""
        with self._file() as f:
            return schema.VIEWS in f

    def view_count(self, key: int | str) -> int:
        """How many views the file holds of an object (0 without views)."""
        index = self._object_index(key)
        with self._file() as f:
            path = schema.view_path(index, "depth")
            return int(f[path].shape[0]) if path in f else 0

    def _object_index(self, key: int | str) -> int:
        return self.objects.index(self.object_of(key))

    def view(self, key: int | str, view: int) -> dict[str, Any]:
        """View ``view`` of an object (index or name) with the keys of an ``observe`` npz:
        ``rgb``, ``depth``, ``segmentation``, ``segmentation_ids`` (JSON), ``intrinsics``,
        ``T_world_camera``, ``T_world_object``, ``table_height_m``, ``camera``."""
        index = self._object_index(key)
        count = self.view_count(index)
        if count == 0:
            raise InputError(
                f"{self.path} has no views of {self.objects[index].name!r}: generate it with "
                "views = K (--views K)"
            )
        if not 0 <= int(view) < count:
            raise InputError(f"view {view} out of range (0..{count - 1})")
        with self._file() as f:
            group = f[schema.view_path(index)]
            arrays: dict[str, Any] = {name: group[name][int(view)] for name in schema.VIEW_ARRAYS}
            arrays["segmentation_ids"] = str(group["segmentation"].attrs[schema.SEGMENT_IDS_ATTR])
            arrays["T_world_object"] = group["T_world_object"][()]
            arrays["table_height_m"] = float(group.attrs["table_height_m"])
            arrays["camera"] = json.loads(group.attrs["cameras"])[int(view)]
        return arrays

    def point_cloud(
        self, key: int | str, view: int, frame: str = "camera", segment: str | None = "object"
    ) -> np.ndarray:
        """View ``view`` of an object back-projected into points (N, 3) in ``frame`` ("camera",
        "world" or "object"), only ``segment``'s pixels ("object", "table", ...; None: all)."""
        from graspsim.views.cloud import view_point_cloud

        try:
            return view_point_cloud(self.view(key, view), frame=frame, segment=segment)
        except ValueError as exc:
            raise InputError(str(exc)) from None

    def grasps_in_camera(self, key: int | str, view: int) -> tuple[np.ndarray, np.ndarray]:
        """``(rows, T_camera_grasp)``: the object's grasps (their rows in the file) as (N, 4, 4)
        frames in view ``view``'s camera frame (OpenCV axes)."""
        from graspsim.views.cloud import grasps_in_camera

        arrays = self.view(key, view)
        rows = np.flatnonzero(self.object_index == self._object_index(key))
        frames = grasps_in_camera(
            self.poses[rows], arrays["T_world_object"], arrays["T_world_camera"]
        )
        return rows, frames

    def views_summary(self) -> dict[str, Any] | None:
        """None without views; else ``{"count": {object: K}, "image_size": [W, H],
        "depth_noise", "props", "randomize"}`` (as the job asked, the counts as stored)."""
        if not self.has_views:
            return None
        asked = self.job.get("views", {})
        counts = {stored.name: self.view_count(i) for i, stored in enumerate(self.objects)}
        size = asked.get("image_size")
        if size is None:  # not in the manifest: read it off a stored view
            with self._file() as f:
                shapes = [f[schema.view_path(i, "depth")].shape for i in range(len(self.objects))
                          if schema.view_path(i, "depth") in f]  # fmt: skip
            size = [int(shapes[0][2]), int(shapes[0][1])] if shapes else None
        return {
            "count": counts,
            "image_size": None if size is None else [int(v) for v in size],
            "depth_noise": asked.get("depth_noise", "none"),
            "props": bool(asked.get("props", True)),
            "randomize": bool(asked.get("randomize", False)),
        }

    # ------------------------------------------------------------------ tables

    def to_frame(self) -> Any:  # a pandas DataFrame (pandas is imported on use)
        """The feature table: one row per grasp x action, with the columns
        :data:`FRAME_COLUMNS` (pose, object, family, action, label, reason), grasp-major; a file
        from ``generate --perturb K`` adds :data:`ROBUST_FRAME_COLUMNS` (``robust_rate`` =
        successes / trials, NaN where no trial ran). ``label`` stays the nominal label."""
        import pandas as pd

        n, actions = len(self), list(self.actions)
        repeat = len(actions)
        names = np.array(self.object_names, dtype=object)
        families = np.array([o.family for o in self.objects], dtype=object)
        columns: dict[str, Any] = {"grasp_index": np.repeat(np.arange(n), repeat)}
        for k, axis in enumerate(("x", "y", "z", "qx", "qy", "qz", "qw")):
            columns[axis] = np.repeat(self.poses[:, k], repeat)
        columns["object"] = pd.Categorical(np.repeat(names[self.object_index], repeat),
                                           categories=self.object_names)  # fmt: skip
        columns["family"] = pd.Categorical(np.repeat(families[self.object_index], repeat))
        columns["action"] = pd.Categorical(np.tile(np.array(actions, dtype=object), n),
                                           categories=actions)  # fmt: skip
        columns["label"] = (
            np.stack([self.labels[a] for a in actions], axis=1).reshape(-1).astype(bool)
        )
        reasons = np.stack([self.reasons[a] for a in actions], axis=1).reshape(-1).astype(object)
        columns["reason"] = pd.Categorical(reasons)
        frame_columns = list(FRAME_COLUMNS)
        if self.robust and all(a in self.robust for a in actions):
            for name in ("trials", "successes", "valid"):
                stacked = np.stack([self.robust[a][name] for a in actions], axis=1)
                columns[f"robust_{name}"] = stacked.reshape(-1)
            trials = columns["robust_trials"].astype(float)
            with np.errstate(invalid="ignore", divide="ignore"):
                columns["robust_rate"] = np.where(
                    trials > 0, columns["robust_successes"] / trials, np.nan
                )
            frame_columns += list(ROBUST_FRAME_COLUMNS)
        return pd.DataFrame(columns, columns=frame_columns)

    def _gripper_summary(self) -> dict[str, Any] | list[dict[str, Any]]:
        """``{"name", figures..., "n_grasps", "n_valid"}`` of the one hand, or a list of them
        (several): the hand's measured figures and its grasps' counts per action."""
        hands = []
        for i, stored in enumerate(self.grippers):
            rows = self.gripper_index == i
            hands.append({
                **stored.figures,
                "name": stored.name,
                "n_grasps": int(rows.sum()),
                "n_valid": {a: int(self.labels[a][rows].sum()) for a in self.actions},
            })  # fmt: skip
        return hands[0] if len(hands) == 1 else hands

    def summary(self) -> dict[str, Any]:
        """What ``graspsim inspect --json`` prints: counts per object and action, valid
        fractions, reason histograms."""
        n = len(self)
        samplers, sampler_counts = np.unique(self.sampler, return_counts=True)
        summary: dict[str, Any] = {
            "path": str(self.path),
            "format_version": self.format_version,
            "graspsim_version": self.graspsim_version,
            "created_utc": self.created_utc,
            "seed": self.seed,
            "fidelity": self.config.get("sim", {}).get("fidelity"),
            "n_grasps": n,
            "n_objects": len(self.objects),
            "samplers": {str(s): int(c) for s, c in zip(samplers, sampler_counts, strict=True)},
            "gripper": self._gripper_summary(),
            "objects": {},
            "actions": {},
            "views": self.views_summary(),  # None: made without views
        }
        for i, stored in enumerate(self.objects):
            rows = self.object_index == i
            count = int(rows.sum())
            summary["objects"][stored.name] = {
                "family": stored.family,
                "source": stored.source,
                "staging": self.stagings[i],
                "n_grasps": count,
                "n_valid": {a: int(self.labels[a][rows].sum()) for a in self.actions},
                "valid_fraction": {
                    a: _fraction(self.labels[a][rows].sum(), count) for a in self.actions
                },
            }
            if self.robust:
                summary["objects"][stored.name]["robust_valid_fraction"] = {
                    a: _fraction(columns["valid"][rows].sum(), count)
                    for a, columns in self.robust.items()
                }
        for action in self.actions:
            reasons, counts = np.unique(self.reasons[action], return_counts=True)
            order = np.argsort(-counts, kind="stable")
            n_valid = int(self.labels[action].sum())
            summary["actions"][action] = {
                "n_valid": n_valid,
                "valid_fraction": _fraction(n_valid, n),
                "reasons": {str(reasons[i]): int(counts[i]) for i in order},
            }
            if action in self.robust:
                columns = self.robust[action]
                n_robust = int(columns["valid"].sum())
                summary["actions"][action]["robust"] = {
                    "trials": int(columns["outcomes"].shape[1]),
                    "n_valid": n_robust,
                    "valid_fraction": _fraction(n_robust, n),
                    "success_rate": _fraction(columns["successes"].sum(), columns["trials"].sum()),
                }
        return summary


def _fraction(part: float, whole: int) -> float | None:
    return None if whole == 0 else round(float(part) / whole, 4)


def open(path: str | Path) -> Dataset:  # noqa: A001  (graspsim.dataset.open, like h5py.File)
    """Open a graspsim dataset file; :class:`InputError` if truncated, foreign or newer."""
    return Dataset(Path(path))


def differences(a: Dataset, b: Dataset) -> list[str]:
    """What differs between two datasets' contents (objects, grasps, labels, reasons, metrics;
    NaN equals NaN). Empty when they hold the same results; timestamps are not compared."""
    found = []
    if a.object_names != b.object_names:
        found.append(f"objects: {a.object_names} != {b.object_names}")
    elif [o.content_sha256 for o in a.objects] != [o.content_sha256 for o in b.objects]:
        found.append("objects: the stored records, meshes or hulls differ")
    if a.gripper_names != b.gripper_names:
        found.append(f"grippers: {a.gripper_names} != {b.gripper_names}")
    elif [g.model_sha256 for g in a.grippers] != [g.model_sha256 for g in b.grippers] or [
        g.spec for g in a.grippers
    ] != [g.spec for g in b.grippers]:
        found.append("grippers: the stored specs or models differ")
    if a.actions != b.actions:
        found.append(f"actions: {a.actions} != {b.actions}")
        return found
    if len(a) != len(b):
        found.append(f"n_grasps: {len(a)} != {len(b)}")
        return found
    columns = zip(
        ("poses", "object_index", "width_m", "sampler"), schema.GRASP_COLUMNS, strict=True
    )
    for name, path in columns:
        if not np.array_equal(getattr(a, name), getattr(b, name), equal_nan=name == "width_m"):
            found.append(path)
    if not np.array_equal(a.gripper_index, b.gripper_index):
        found.append(schema.GRIPPER_INDEX)
    for action in a.actions:
        if not np.array_equal(a.labels[action], b.labels[action]):
            found.append(schema.label_path(action))
        if not np.array_equal(a.reasons[action], b.reasons[action]):
            found.append(schema.reason_path(action))
        ma, mb = a.metrics[action], b.metrics[action]
        if sorted(ma) != sorted(mb):
            found.append(f"{schema.metrics_path(action)}: names {sorted(set(ma) ^ set(mb))}")
            continue
        for name in ma:
            if not np.array_equal(ma[name], mb[name], equal_nan=True):
                found.append(schema.metrics_path(action, name))
    if sorted(a.robust) != sorted(b.robust):
        found.append(f"robust: actions {sorted(a.robust)} != {sorted(b.robust)}")
        return found
    for action, robust in a.robust.items():
        for name, values in robust.items():
            if not np.array_equal(values, b.robust[action][name]):
                found.append(schema.robust_path(action, name))
    return found
