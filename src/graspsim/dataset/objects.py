"""Objects as a dataset stores them: the record, the mesh and the hulls, rebuildable anywhere.

A :class:`StoredObject` holds everything that decides an object's physics (its ``object.json``
record: mass, inertia, opening, ...; the watertight mesh; the CoACD hulls), so that a dataset
file is self-contained: :meth:`StoredObject.materialize` writes the library folder layout
(``object.json``, ``mesh.stl``, ``hulls.npz``, ``hulls.key``) into a content-addressed cache and
returns an :class:`~graspsim.assets.objects.ObjectRecord`, on a machine that never had the
object. Generation labels on materialized records too, so that replay builds exactly the world
the labels came from.
"""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from graspsim import paths
from graspsim.assets.objects import ObjectRecord
from graspsim.errors import InputError


def mesh_sha256(vertices: np.ndarray, faces: np.ndarray) -> str:
    """sha256 of the mesh: its vertices as little-endian float64, then faces as int64 (C order)."""
    digest = hashlib.sha256()
    digest.update(np.ascontiguousarray(vertices, dtype="<f8").tobytes())
    digest.update(np.ascontiguousarray(faces, dtype="<i8").tobytes())
    return digest.hexdigest()


@dataclass(frozen=True, eq=False)
class StoredObject:
    """One object of a dataset. Lengths in metres; ``hulls`` are (n, 3) vertex arrays."""

    record: dict[str, Any]  # the object.json of the library entry
    source: str  # "builtin" or "user", where it came from when the dataset was made
    vertices: np.ndarray  # (V, 3) float64
    faces: np.ndarray  # (F, 3) int64
    hulls: tuple[np.ndarray, ...]  # float64 holding float32 values (as hulls.npz stores them)
    hulls_key: str

    @property
    def name(self) -> str:
        return self.record["name"]

    @property
    def family(self) -> str:
        return self.record["family"]

    @property
    def mass_kg(self) -> float:
        return float(self.record["mass_kg"])

    @property
    def extents_m(self) -> np.ndarray:
        return np.asarray(self.record["extents_m"], dtype=float)

    @property
    def opening(self) -> dict[str, Any] | None:
        return self.record.get("opening")

    @property
    def mesh_sha256(self) -> str:
        return mesh_sha256(self.vertices, self.faces)

    @property
    def content_sha256(self) -> str:
        """sha256 of everything that decides the physics: record, mesh and hulls."""
        digest = hashlib.sha256(json.dumps(self.record, sort_keys=True).encode())
        digest.update(self.mesh_sha256.encode())
        for hull in self.hulls:
            digest.update(np.ascontiguousarray(hull, dtype="<f4").tobytes())
        return digest.hexdigest()

    @classmethod
    def from_record(cls, record: ObjectRecord) -> StoredObject:
        """The stored form of a library object (read from its folder)."""
        mesh = record.mesh
        key_file = record.folder / "hulls.key"
        return cls(
            record=json.loads((record.folder / "object.json").read_text()),
            source=record.source,
            vertices=np.asarray(mesh.vertices, dtype=np.float64),
            faces=np.asarray(mesh.faces, dtype=np.int64),
            hulls=tuple(np.asarray(h, dtype=np.float64) for h in record.hulls),
            hulls_key=key_file.read_text().strip() if key_file.is_file() else "",
        )

    def materialize(self, root: Path | None = None) -> ObjectRecord:
        """The object as a library record, written once into ``root`` (default: the graspsim
        cache) under a folder named by its content, so that every process reuses it."""
        root = root or paths.cache_dir() / "dataset_objects"
        folder = root / f"{self.name}-{self.content_sha256[:16]}"
        if not (folder / "object.json").is_file():
            self._write(folder)
        record = ObjectRecord.from_folder(folder, self.source)
        if mesh_sha256(record.mesh.vertices, record.mesh.faces) != self.mesh_sha256:
            raise InputError(f"the stored mesh of {self.name!r} does not rebuild (sha256 differs)")
        return record

    def _write(self, folder: Path) -> None:
        """Write the folder under a temporary name and rename it into place (atomic; a racing
        process that wrote the same content first wins, which is as good)."""
        import trimesh

        from graspsim.assets.decomposition import save_hulls

        folder.parent.mkdir(parents=True, exist_ok=True)
        staging = Path(tempfile.mkdtemp(prefix=f".tmp-{self.name}-", dir=folder.parent))
        try:
            mesh = trimesh.Trimesh(self.vertices, self.faces, process=False)
            mesh.export(staging / "mesh.stl")
            save_hulls(staging / "hulls.npz", list(self.hulls))
            (staging / "hulls.key").write_text(self.hulls_key + "\n")
            (staging / "object.json").write_text(json.dumps(self.record, indent=2) + "\n")
            try:
                os.replace(staging, folder)
            except OSError:
                if not (folder / "object.json").is_file():
                    raise
        finally:
            if staging.exists():
                shutil.rmtree(staging, ignore_errors=True)
