"""Importing a user's mesh (``graspsim objects add``): read, orient, repair, place in the object
frame, find or cut the opening, decompose, write, with nothing written unless every step works.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import trimesh

from graspsim import paths
from graspsim.assets import decomposition, families, mesh_repair, meshes
from graspsim.assets.hollow import hollow
from graspsim.assets.objects import (
    CONTAINER_FAMILIES,
    NAME_PATTERN,
    USER_FAMILIES,
    ObjectRecord,
    builtin_dir,
    write_object_folder,
)
from graspsim.assets.opening import Opening, detect_cavity_opening, top_face_opening
from graspsim.config import DEFAULT, Config
from graspsim.errors import InputError, MeshError


@dataclass(frozen=True)
class ImportRequest:
    """Arguments of ``graspsim objects add``."""

    mesh_path: Path
    name: str
    family: str
    scale: float = 1.0
    up: str = "z"
    opening: str = "auto"  # auto | top | none | "X,Y,Z,R"
    wall_m: float | None = None
    density_kg_m3: float | None = None
    overwrite: bool = False


def _check_request(request: ImportRequest) -> None:
    if not NAME_PATTERN.match(request.name):
        raise InputError(
            f"invalid name {request.name!r}: use lower-case letters, digits, '_' and '-'"
        )
    if (builtin_dir() / request.name).exists():
        raise InputError(f"{request.name!r} is a built-in object; choose another name")
    if request.family not in USER_FAMILIES:
        raise InputError(
            f"unknown family {request.family!r} (choose from {', '.join(sorted(USER_FAMILIES))})"
        )
    target = paths.user_objects_dir() / request.name
    if target.exists() and not request.overwrite:
        raise InputError(f"object {request.name!r} exists (use --overwrite to replace it)")
    if request.density_kg_m3 is not None and not request.density_kg_m3 > 0:
        raise InputError(f"--density must be positive, got {request.density_kg_m3}")


def _explicit_opening(text: str, mesh: trimesh.Trimesh) -> Opening:
    """Parse ``X,Y,Z,R`` and check the rim centre lies on the object's top."""
    try:
        x, y, z, radius = (float(v) for v in text.split(","))
    except ValueError:
        raise InputError(f"--opening must be auto, top, none or X,Y,Z,R; got {text!r}") from None
    center = np.array([x, y, z])
    if not (np.all(np.isfinite(center)) and np.isfinite(radius) and radius > 0):
        raise InputError("--opening X,Y,Z,R needs finite values and R > 0")
    if not _on_top(mesh, center, radius):
        top = _top_centre(mesh)
        if top is not None and _on_top(mesh, top, 0.0):
            hint = f" (its top centre is at {_csv(top)})"
        elif detect_cavity_opening(mesh) is not None:
            hint = " (or --opening auto: it has a cavity open at the top)"
        else:
            hint = ""
        raise InputError(
            f"the opening cannot be placed at ({x}, {y}, {z}) with radius {radius}: the rim centre "
            "must lie on the object's upper surface (within 1 cm) and the rim inside its "
            f"footprint; pass --opening X,Y,Z,R with such a centre{hint}"
        )
    lower, upper = mesh.bounds
    outer = float(
        min(center[0] - lower[0], upper[0] - center[0], center[1] - lower[1], upper[1] - center[1])
    )
    return Opening(
        center_m=(x, y, z), normal=(0.0, 0.0, 1.0), inner_radius_m=radius,
        outer_radius_m=max(outer, radius),
    )  # fmt: skip


def _on_top(mesh: trimesh.Trimesh, center: np.ndarray, radius: float) -> bool:
    """Within 1 cm of the surface, in the upper half, the rim inside the footprint."""
    lower, upper = mesh.bounds
    inside_footprint = np.all(center[:2] - radius >= lower[:2] - 1e-3) and np.all(
        center[:2] + radius <= upper[:2] + 1e-3
    )
    distance = abs(float(trimesh.proximity.signed_distance(mesh, center[None])[0]))
    return bool(inside_footprint and distance <= 0.01 and center[2] >= 0.5 * upper[2])


def _has_cavity_at(mesh: trimesh.Trimesh, opening: Opening, min_depth_m: float = 0.01) -> bool:
    """Does a ray straight down through the rim centre travel ``min_depth_m`` before a hit?"""
    origin = np.asarray(opening.center_m) + [0.0, 0.0, 1e-3]
    hits, _, _ = mesh.ray.intersects_location(origin[None], np.array([[0.0, 0.0, -1.0]]))
    if len(hits) == 0:
        return False
    first = hits[np.argmax(hits[:, 2])]
    return bool(origin[2] - first[2] > min_depth_m)


def _place_opening(
    mesh: trimesh.Trimesh, request: ImportRequest, wall_m: float
) -> tuple[trimesh.Trimesh, Opening | None, str]:
    """Find or declare the opening; hollow a solid container. Returns (mesh, opening, how)."""
    mode = request.opening
    if mode == "none" or (mode == "auto" and request.family not in CONTAINER_FAMILIES):
        return mesh, None, "none"
    if mode == "auto":
        found = detect_cavity_opening(mesh)
        if found is not None:
            return mesh, found, "cavity"
        opening = top_face_opening(mesh)
    elif mode == "top":
        opening = top_face_opening(mesh)
    else:
        opening = _explicit_opening(mode, mesh)
    if _has_cavity_at(mesh, opening):
        return mesh, opening, "declared"
    try:
        hollowed, opening = hollow(mesh, opening, wall_m)
    except MeshError as exc:
        ways = _ways_past(mesh, opening, wall_m)
        raise MeshError(f"the container's opening cannot be placed: {exc}; {ways}") from None
    return hollowed, opening, "hollowed"


def _ways_past(mesh: trimesh.Trimesh, opening: Opening, wall_m: float) -> str:
    """The options that would get this mesh past hollowing, each one tried on it."""
    ways = ["--opening none to keep it solid (nothing is poured from it)"]
    thinner = [round(wall_m * f, 4) for f in (0.75, 0.5, 0.33) if wall_m * f >= 0.001]
    wall = next((w for w in thinner if _hollows(mesh, opening, w)), None)
    if wall is not None:
        ways.append(f"--wall {wall:g} (a thinner wall)")
    top = _top_centre(mesh)
    if top is not None:
        half_width = float(mesh.extents[:2].min()) / 2
        radius = np.floor(1000 * 0.5 * (half_width - wall_m)) / 1000  # whole millimetres
        mouth = Opening(tuple(top), (0.0, 0.0, 1.0), radius, half_width) if radius > 0 else None
        if mouth is not None and _hollows(mesh, mouth, wall_m):
            ways.append(
                f"--opening {_csv([*top, radius])} (a {1000 * radius:.0f} mm mouth at the top "
                "centre)"
            )
    return "pass " + (", ".join(ways[:-1]) + " or " + ways[-1] if len(ways) > 1 else ways[0])


def _hollows(mesh: trimesh.Trimesh, opening: Opening, wall_m: float) -> bool:
    try:
        hollow(mesh, opening, wall_m)
    except MeshError:
        return False
    return True


def _top_centre(mesh: trimesh.Trimesh) -> np.ndarray | None:
    """Where a vertical ray down the middle of the footprint first meets the mesh."""
    lower, upper = mesh.bounds
    origin = np.array([(lower[0] + upper[0]) / 2, (lower[1] + upper[1]) / 2, upper[2] + 0.01])
    hits, _, _ = mesh.ray.intersects_location(origin[None], np.array([[0.0, 0.0, -1.0]]))
    if len(hits) == 0:
        return None
    return np.round(hits[np.argmax(hits[:, 2])], 4)


def _csv(values: Iterable[float]) -> str:
    """``0,0,0.16``: how an --opening value is typed (metres, 4 significant digits)."""
    return ",".join(f"{float(v) + 0.0:.4g}" for v in values)


def add_user_object(request: ImportRequest, config: Config = DEFAULT) -> tuple[ObjectRecord, dict]:
    """Import a user mesh into the user library. Nothing is written unless every step succeeds.

    Steps: read and validate; scale and rotate ``up`` to +z; check the size; make watertight;
    translate into the object frame; find, declare or cut the opening (hollowing a solid
    container); decompose; write the folder atomically. Returns the record and a report.
    """
    _check_request(request)
    settings = config.mesh_import
    raw = meshes.load_mesh(request.mesh_path)
    oriented = meshes.orient_and_scale(raw, request.scale, request.up)
    meshes.check_size(oriented, settings.min_extent_m, settings.max_extent_m)
    solid, repair = mesh_repair.make_watertight(oriented, settings.voxel_resolution)
    placed, translation = meshes.to_object_frame(solid)
    wall = settings.wall_m if request.wall_m is None else request.wall_m
    final, opening, how = _place_opening(placed, request, wall)
    final, _ = meshes.to_object_frame(final)  # hollowing keeps bounds; re-centre against drift
    hulls, key = decomposition.cached_decomposition(final, config.decomposition)
    density = request.density_kg_m3 or families.FAMILY_DENSITY.get(
        request.family, settings.default_density_kg_m3
    )
    report = {
        "repair": repair.to_dict(),
        "translation_m": [round(float(v), 6) for v in translation],
        "scale": request.scale,
        "up": request.up,
        "opening": how,
        "wall_m": wall if how == "hollowed" else None,
        "source_file": request.mesh_path.name,
    }
    folder = write_object_folder(
        paths.user_objects_dir() / request.name, request.name, request.family, final, hulls,
        key, density, opening, {"import": report}, overwrite=request.overwrite,
    )  # fmt: skip
    return ObjectRecord.from_folder(folder, "user"), report
