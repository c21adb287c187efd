"""The object library: built-in kitchen objects and the user's own, as plain records on disk.

Each object is a folder::

    <name>/object.json   the record (family, mass, inertia, extents, opening, provenance)
    <name>/mesh.stl      the watertight mesh in the object frame (mass and looks come from it)
    <name>/hulls.npz     its CoACD convex decomposition (collision), one vertex array per hull
    <name>/hulls.key     the content key of (mesh, decomposition parameters) that made the hulls

Built-ins live in the package's ``kitchen/`` asset folder (rebuilt from their generator specs by
:mod:`graspsim.assets.builtins`); user objects live under ``$GRASPSIM_HOME/objects``, added by
:mod:`graspsim.assets.mesh_import` (a user's mesh) and :mod:`graspsim.assets.generated`
(jittered instances of a family). This module reads and writes the folders.
"""

from __future__ import annotations

import difflib
import hashlib
import json
import re
import shutil
from dataclasses import asdict, dataclass
from functools import cached_property
from pathlib import Path
from typing import Any

import numpy as np
import trimesh

from graspsim import paths
from graspsim.assets import decomposition, families, meshes
from graspsim.assets.opening import Opening
from graspsim.errors import InputError, UnknownObjectError

CONTAINER_FAMILIES = frozenset(
    {"cup", "mug", "glass", "bottle", "jug", "can", "bowl", "pot", "pan"}
)

USER_FAMILIES = frozenset(families.FAMILIES) | {"other"}

NAME_PATTERN = re.compile(r"^[a-z0-9][a-z0-9_-]{0,63}$")


@dataclass(frozen=True)
class ObjectRecord:
    """One library object. Lengths in metres, mass in kg, inertia in kg m^2 about the COM."""

    name: str
    family: str
    source: str  # "builtin" or "user"
    folder: Path
    density_kg_m3: float
    mass_kg: float
    volume_m3: float
    com_m: tuple[float, float, float]
    inertia_kg_m2: tuple[tuple[float, float, float], ...]
    extents_m: tuple[float, float, float]
    watertight: bool
    n_hulls: int
    opening: Opening | None
    provenance: dict[str, Any]

    @property
    def mesh_path(self) -> Path:
        return self.folder / "mesh.stl"

    @property
    def hulls_path(self) -> Path:
        return self.folder / "hulls.npz"

    @cached_property
    def mesh(self) -> trimesh.Trimesh:
        mesh = trimesh.load(self.mesh_path, force="mesh")
        if not isinstance(mesh, trimesh.Trimesh):
            raise InputError(f"{self.mesh_path}: not a triangle mesh")
        return mesh

    @cached_property
    def outline_vertices(self) -> np.ndarray:
        """Vertices of the mesh's convex hull: the extreme points in any direction, fewer."""
        return np.asarray(self.mesh.convex_hull.vertices)

    @cached_property
    def hulls(self) -> list[np.ndarray]:
        return decomposition.load_hulls(self.hulls_path)

    @property
    def is_container(self) -> bool:
        return self.opening is not None

    @cached_property
    def content_sha256(self) -> str:
        """sha256 of the files that decide the physics: the record, the mesh and the hulls."""
        digest = hashlib.sha256()
        for path in (self.folder / "object.json", self.mesh_path, self.hulls_path):
            digest.update(path.read_bytes())
        return digest.hexdigest()

    def require_opening(self) -> Opening:
        """The opening; :class:`InputError` for an object without one (nothing to pour from)."""
        if self.opening is None:
            raise InputError(f"object {self.name!r} has no opening")
        return self.opening

    def to_row(self) -> dict[str, Any]:
        """The row of ``graspsim objects list --json``."""
        return {
            "name": self.name,
            "family": self.family,
            "source": self.source,
            "mass_kg": round(self.mass_kg, 5),
            "extents_m": [round(v, 5) for v in self.extents_m],
            "watertight": self.watertight,
            "n_hulls": self.n_hulls,
            "opening": None if self.opening is None else self.opening.to_dict(),
            "density_kg_m3": self.density_kg_m3,
        }

    def to_json(self) -> dict[str, Any]:
        data = asdict(self)
        data.pop("folder")
        data["opening"] = None if self.opening is None else self.opening.to_dict()
        return data

    @classmethod
    def from_folder(cls, folder: Path, source: str) -> ObjectRecord:
        data = json.loads((folder / "object.json").read_text())
        opening = data.get("opening")
        return cls(
            name=data["name"],
            family=data["family"],
            source=source,
            folder=folder,
            density_kg_m3=float(data["density_kg_m3"]),
            mass_kg=float(data["mass_kg"]),
            volume_m3=float(data["volume_m3"]),
            com_m=tuple(data["com_m"]),
            inertia_kg_m2=tuple(tuple(row) for row in data["inertia_kg_m2"]),
            extents_m=tuple(data["extents_m"]),
            watertight=bool(data["watertight"]),
            n_hulls=int(data["n_hulls"]),
            opening=None if opening is None else Opening.from_dict(opening),
            provenance=data.get("provenance", {}),
        )


def builtin_dir() -> Path:
    return paths.assets_dir() / "kitchen"


def _records_in(folder: Path, source: str) -> list[ObjectRecord]:
    if not folder.is_dir():
        return []
    return [
        ObjectRecord.from_folder(entry, source)
        for entry in sorted(folder.iterdir())
        if (entry / "object.json").is_file() and not entry.name.startswith(".")
    ]


def list_objects() -> list[ObjectRecord]:
    """Every object: built-ins first, then the user library, each sorted by name."""
    return _records_in(builtin_dir(), "builtin") + _records_in(paths.user_objects_dir(), "user")


def get_object(name: str) -> ObjectRecord:
    """The object called ``name``; :class:`UnknownObjectError` with suggestions otherwise."""
    for source, folder in (("builtin", builtin_dir()), ("user", paths.user_objects_dir())):
        if NAME_PATTERN.match(name) and (folder / name / "object.json").is_file():
            return ObjectRecord.from_folder(folder / name, source)
    names = [record.name for record in list_objects()]
    close = difflib.get_close_matches(name, names, n=3)
    hint = f" (did you mean {', '.join(close)}?)" if close else " (see `graspsim objects list`)"
    raise UnknownObjectError(f"unknown object {name!r}{hint}")


def write_object_folder(
    final: Path,
    name: str,
    family: str,
    mesh: trimesh.Trimesh,
    hulls: list[np.ndarray],
    key: str,
    density_kg_m3: float,
    opening: Opening | None,
    provenance: dict[str, Any],
    overwrite: bool,
) -> Path:
    """Write an object folder under a temporary name, then rename it into place (atomic)."""
    props = meshes.mass_properties(mesh, density_kg_m3)
    record = {
        "name": name,
        "family": family,
        "density_kg_m3": density_kg_m3,
        "mass_kg": props.mass_kg,
        "volume_m3": props.volume_m3,
        "com_m": props.com_m.tolist(),
        "inertia_kg_m2": props.inertia_kg_m2.tolist(),
        "extents_m": mesh.extents.tolist(),
        "watertight": bool(mesh.is_watertight),
        "n_hulls": len(hulls),
        "opening": None if opening is None else opening.to_dict(),
        "provenance": provenance,
    }
    with paths.staged_folder(final) as staging:
        mesh.export(staging / "mesh.stl")
        decomposition.save_hulls(staging / "hulls.npz", hulls)
        (staging / "hulls.key").write_text(key + "\n")
        (staging / "object.json").write_text(json.dumps(record, indent=2) + "\n")
        if final.exists() and not overwrite:
            raise InputError(f"object {name!r} exists (use --overwrite to replace it)")
    return final


def remove_user_object(name: str) -> None:
    folder = paths.user_objects_dir() / name
    if not (NAME_PATTERN.match(name) and (folder / "object.json").is_file()):
        raise UnknownObjectError(f"no user object named {name!r}")
    shutil.rmtree(folder)
