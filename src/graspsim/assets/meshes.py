"""Real meshes: read (OBJ, STL, PLY, OFF, GLB/GLTF), validate, orient and scale, move into the
object frame, and their mass properties from the true surface. Making a mesh watertight is
:mod:`graspsim.assets.mesh_repair`'s.
"""

from __future__ import annotations

import contextlib
import os
import sys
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
        loaded = trimesh.load(path, process=False)
        if isinstance(loaded, trimesh.PointCloud):
            raise MeshError(
                f"{path.name} is a point cloud ({len(loaded.vertices)} points, no faces): "
                "graspsim needs a surface mesh; reconstruct one first (e.g. Poisson surface "
                "reconstruction in Open3D or MeshLab)"
            )
        if not isinstance(loaded, trimesh.Trimesh):
            loaded = trimesh.load(path, force="mesh", process=False)
    except MeshError:
        raise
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
        raise MeshError(
            f"{label} has zero volume (all vertices lie in a plane or a line): a flat sheet "
            "cannot be closed without inventing its thickness; model it as a solid"
        )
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
