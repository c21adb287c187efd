"""Importing real meshes: read, validate, repair to watertight, move into the object frame.

Real meshes are rarely clean. :func:`make_watertight` first tries pymeshfix (which fills holes of
any size and removes self-intersections); when that fails or changes the shape beyond recognition
it falls back to a voxel remesh, as ACRONYM made ShapeNet watertight: voxelise the surface at
``resolution`` cells along the longest side, fill the inside, and take the marching-cubes surface.
Either way the volume before and after is reported, so a user sees what the repair did.
"""

from __future__ import annotations

import contextlib
import os
import sys
import warnings
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import trimesh
from scipy.spatial.transform import Rotation

from graspsim.errors import MeshError

SUPPORTED_SUFFIXES = (".obj", ".stl", ".ply", ".glb", ".gltf", ".off")

# Rotation that takes the named mesh axis to +z (the object frame's up).
_UP_ROTATIONS = {
    "z": Rotation.identity(),
    "y": Rotation.from_euler("x", 90, degrees=True),  # +y -> +z
    "x": Rotation.from_euler("y", -90, degrees=True),  # +x -> +z
}


@dataclass(frozen=True)
class RepairReport:
    """What :func:`make_watertight` did. Volumes in m^3; ``None`` where undefined (open input)."""

    method: str  # "none" (already watertight), "pymeshfix" or "voxel"
    volume_before_m3: float | None
    volume_after_m3: float

    @property
    def volume_change(self) -> float | None:
        """Relative change ``(after - before) / before``; ``None`` if the input had no volume."""
        if not self.volume_before_m3:
            return None
        return (self.volume_after_m3 - self.volume_before_m3) / self.volume_before_m3

    def to_dict(self) -> dict:
        change = self.volume_change
        return {
            "method": self.method,
            "volume_before_m3": _round(self.volume_before_m3),
            "volume_after_m3": _round(self.volume_after_m3),
            "volume_change": None if change is None else round(change, 4),
        }


def _round(value: float | None) -> float | None:
    return None if value is None else float(f"{value:.6g}")


def load_mesh(path: str | Path) -> trimesh.Trimesh:
    """Read OBJ, STL, PLY, OFF or GLB/GLTF into one triangle mesh (scene graphs are flattened).

    Raises :class:`MeshError` for a missing file, an unsupported suffix, a file that is not a
    mesh, an empty mesh or non-finite vertices.
    """
    path = Path(path)
    if not path.is_file():
        raise MeshError(f"mesh file not found: {path}")
    if path.suffix.lower() not in SUPPORTED_SUFFIXES:
        raise MeshError(f"unsupported mesh format {path.suffix!r} (use OBJ, STL, PLY or GLB/GLTF)")
    if path.stat().st_size == 0:
        raise MeshError(f"mesh file is empty: {path}")
    try:
        loaded = trimesh.load(path, force="mesh", process=False)
    except Exception as exc:  # trimesh raises many types for unreadable files
        raise MeshError(f"cannot read {path.name} as a mesh: {_first_line(exc)}") from None
    if not isinstance(loaded, trimesh.Trimesh):
        raise MeshError(f"{path.name} holds no triangle mesh")
    return validate_mesh(loaded, path.name)


def _first_line(exc: Exception) -> str:
    text = str(exc).strip().splitlines()
    return text[0] if text else type(exc).__name__


def validate_mesh(mesh: trimesh.Trimesh, label: str = "mesh") -> trimesh.Trimesh:
    """Refuse empty, non-finite and flat (zero-volume) meshes."""
    if len(mesh.vertices) == 0 or len(mesh.faces) == 0:
        raise MeshError(f"{label} is empty (no faces)")
    if not np.all(np.isfinite(mesh.vertices)):
        raise MeshError(f"{label} has NaN or inf vertex coordinates")
    extents = mesh.vertices.max(axis=0) - mesh.vertices.min(axis=0)
    # Coplanar or collinear vertices: no 3-D extent in some direction, so no volume to hold.
    centred = mesh.vertices - mesh.vertices.mean(axis=0)
    singular = np.linalg.svd(centred, compute_uv=False)
    if extents.max() <= 0 or singular[-1] <= 1e-9 * singular[0]:
        raise MeshError(f"{label} has zero volume (all vertices lie in a plane or a line)")
    return mesh


def orient_and_scale(mesh: trimesh.Trimesh, scale: float = 1.0, up: str = "z") -> trimesh.Trimesh:
    """Scale uniformly, then rotate so that the mesh's ``up`` axis becomes +z."""
    if not np.isfinite(scale) or scale <= 0:
        raise MeshError(f"scale must be a positive number, got {scale}")
    if up not in _UP_ROTATIONS:
        raise MeshError(f"--up must be x, y or z, got {up!r}")
    transform = np.eye(4)
    transform[:3, :3] = _UP_ROTATIONS[up].as_matrix() * scale
    out = mesh.copy()
    out.apply_transform(transform)
    return out


def check_size(mesh: trimesh.Trimesh, min_extent_m: float, max_extent_m: float) -> None:
    """Refuse meshes whose largest extent is outside ``[min_extent_m, max_extent_m]``."""
    largest = float(mesh.extents.max())
    if largest > max_extent_m:
        raise MeshError(
            f"mesh is {largest:.3g} m across, larger than {max_extent_m} m "
            "(wrong units? use --scale, e.g. --scale 0.001 for millimetres)"
        )
    if largest < min_extent_m:
        raise MeshError(
            f"mesh is {largest:.3g} m across, smaller than {min_extent_m} m "
            "(wrong units? use --scale)"
        )


def make_watertight(
    mesh: trimesh.Trimesh, voxel_resolution: int = 128
) -> tuple[trimesh.Trimesh, RepairReport]:
    """Return a watertight, consistently wound copy of ``mesh`` and what the repair did."""
    mesh = mesh.copy()
    mesh.merge_vertices()
    mesh.update_faces(mesh.nondegenerate_faces())
    mesh.remove_unreferenced_vertices()
    if _is_solid(mesh):
        trimesh.repair.fix_normals(mesh)
        return mesh, RepairReport("none", float(mesh.volume), float(mesh.volume))

    with np.errstate(all="ignore"):
        # An open surface has no true volume; the divergence-theorem value is an estimate.
        before = abs(float(mesh.volume)) or None
    fixed = _pymeshfix(mesh)
    if fixed is not None and _plausible(fixed, mesh):
        return fixed, RepairReport("pymeshfix", before, float(fixed.volume))
    remeshed = _voxel_remesh(mesh, voxel_resolution)
    if remeshed is not None:
        return remeshed, RepairReport("voxel", before, float(remeshed.volume))
    raise MeshError("mesh cannot be made watertight (pymeshfix and voxel remesh both failed)")


def _is_solid(mesh: trimesh.Trimesh) -> bool:
    with warnings.catch_warnings(), np.errstate(all="ignore"):
        warnings.simplefilter("ignore")
        return bool(mesh.is_watertight and mesh.is_winding_consistent and mesh.volume > 0)


@contextlib.contextmanager
def silence_native_output() -> Iterator[None]:
    """Mute C/C++ libraries that print to the process's stdout/stderr (pymeshfix, CoACD)."""
    sys.stdout.flush()
    sys.stderr.flush()
    saved = [os.dup(1), os.dup(2)]
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, 1)
        os.dup2(devnull, 2)
        yield
    finally:
        os.dup2(saved[0], 1)
        os.dup2(saved[1], 2)
        for fd in (*saved, devnull):
            os.close(fd)


def _pymeshfix(mesh: trimesh.Trimesh) -> trimesh.Trimesh | None:
    import pymeshfix

    try:
        with silence_native_output():
            vertices, faces = pymeshfix.clean_from_arrays(
                np.asarray(mesh.vertices, dtype=float), np.asarray(mesh.faces, dtype=np.int32)
            )
    except Exception:
        return None
    if len(faces) == 0:
        return None
    fixed = trimesh.Trimesh(vertices, faces, process=True)
    trimesh.repair.fix_normals(fixed)
    return fixed if _is_solid(fixed) else None


def _plausible(fixed: trimesh.Trimesh, original: trimesh.Trimesh) -> bool:
    """pymeshfix may drop disconnected parts: keep its result only if the bounds survive."""
    return bool(np.allclose(fixed.extents, original.extents, rtol=0.05, atol=1e-4))


def _voxel_remesh(mesh: trimesh.Trimesh, resolution: int) -> trimesh.Trimesh | None:
    pitch = float(mesh.extents.max()) / resolution
    try:
        surface = mesh.voxelized(pitch)
        grid = surface.fill()
        # A sheet or a polygon soup encloses nothing: filling adds no inside voxels.
        if grid.filled_count < 1.2 * surface.filled_count:
            return None
        remeshed = grid.marching_cubes
    except Exception:
        return None
    # marching_cubes works in voxel indices; map back to metres.
    remeshed.apply_transform(grid.transform)
    remeshed.merge_vertices()
    trimesh.repair.fix_normals(remeshed)
    return remeshed if _is_solid(remeshed) else None


def to_object_frame(mesh: trimesh.Trimesh) -> tuple[trimesh.Trimesh, np.ndarray]:
    """Translate so the origin is the centre of the bottom face of the AABB.

    Returns the moved mesh and the translation ``t`` applied (``p_object = p_mesh + t``).
    """
    lower, upper = mesh.bounds
    translation = -np.array([(lower[0] + upper[0]) / 2, (lower[1] + upper[1]) / 2, lower[2]])
    out = mesh.copy()
    out.apply_translation(translation)
    return out, translation


@dataclass(frozen=True)
class MassProperties:
    """Rigid-body properties from the true (watertight) mesh at a uniform density.

    ``inertia_kg_m2`` is the 3x3 inertia tensor about the centre of mass, in object-frame axes.
    """

    volume_m3: float
    mass_kg: float
    com_m: np.ndarray
    inertia_kg_m2: np.ndarray


def mass_properties(mesh: trimesh.Trimesh, density_kg_m3: float) -> MassProperties:
    """Mass = density x volume of the true mesh (never of its hulls: they overfill thin walls)."""
    if density_kg_m3 <= 0:
        raise MeshError(f"density must be positive, got {density_kg_m3}")
    solid = mesh.copy()
    solid.density = density_kg_m3
    return MassProperties(
        volume_m3=float(solid.volume),
        mass_kg=float(solid.mass),
        com_m=np.asarray(solid.center_mass, dtype=float),
        inertia_kg_m2=np.asarray(solid.moment_inertia, dtype=float),
    )
