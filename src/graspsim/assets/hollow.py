"""Hollowing solid containers so that they can hold contents.

Scanned and CAD cans and bottles are usually solid. :func:`hollow` keeps the outer surface exactly
and subtracts a cavity:

1. voxelise the solid at ``pitch`` (half the wall, coarser only for objects over 200 cells)
   and compute, for each inside voxel, its distance to the surface (Euclidean distance
   transform);
2. the cavity is every voxel deeper than ``wall_m``, meshed by marching cubes, smoothed
   (Taubin) and decimated to ``cavity_faces`` (CoACD time grows with faces; pymeshfix closes
   it again where decimation opened it);
3. a vertical cylinder of the opening's radius (capped at ``outer - wall``) cuts from the cavity
   up through the rim, so the cavity opens where the opening was declared;
4. ``mesh - (cavity U cylinder)`` by a manifold boolean.
"""

from __future__ import annotations

import numpy as np
import trimesh
from scipy import ndimage

from graspsim.assets.mesh_repair import decimate
from graspsim.assets.opening import Opening
from graspsim.errors import MeshError


def hollow(
    mesh: trimesh.Trimesh,
    opening: Opening,
    wall_m: float,
    max_cells: int = 200,
    cavity_faces: int = 1200,
) -> tuple[trimesh.Trimesh, Opening]:
    """Return the hollowed mesh and the opening as cut (its inner radius may shrink)."""
    if wall_m <= 0:
        raise MeshError(f"--wall must be positive, got {wall_m}")
    narrowest = float(mesh.extents[:2].min())
    if 2.5 * wall_m >= narrowest:
        raise MeshError(f"a {_mm(wall_m)} wall does not fit in an object {_mm(narrowest)} across")
    pitch = max(wall_m / 2.0, float(mesh.extents.max()) / max_cells)
    center = np.asarray(opening.center_m, dtype=float)
    radius = min(opening.inner_radius_m, opening.outer_radius_m - wall_m)
    if radius <= pitch:
        raise MeshError(
            f"the opening (radius {_mm(opening.inner_radius_m)}, rim out to "
            f"{_mm(opening.outer_radius_m)}) is too small to cut through a {_mm(wall_m)} wall"
        )
    grid = mesh.voxelized(pitch).fill()
    occupancy = np.pad(grid.matrix, 1)
    depth = ndimage.distance_transform_edt(occupancy) * pitch
    cavity_cells = depth > wall_m + pitch
    if not cavity_cells.any():
        raise MeshError(f"the object is too thin to hollow with a {_mm(wall_m)} wall")
    cavity = trimesh.voxel.VoxelGrid(cavity_cells).marching_cubes
    # Padding shifted indices by one cell; then map indices to metres.
    cavity.apply_translation([-1.0, -1.0, -1.0])
    cavity.apply_transform(grid.transform)
    # The voxel staircase has ~10^5 faces; CoACD time grows with faces, the cavity needs few.
    trimesh.smoothing.filter_taubin(cavity, iterations=10)
    cavity = decimate(cavity, cavity_faces)
    if cavity is None:
        raise MeshError("hollowing failed: the cavity could not be meshed")

    top = float(mesh.bounds[1][2])
    cavity_top = float(cavity.bounds[1][2])
    height = top - cavity_top + 0.02 + 2 * pitch
    cutter = trimesh.creation.cylinder(radius=radius, height=height, sections=48)
    cutter.apply_translation([center[0], center[1], cavity_top - 2 * pitch + height / 2])
    try:
        cut = trimesh.boolean.union([cavity, cutter], engine="manifold")
        hollowed = trimesh.boolean.difference([mesh, cut], engine="manifold")
    except Exception as exc:
        raise MeshError(f"hollowing failed: {exc}") from None
    if not (hollowed.is_watertight and hollowed.volume > 0):
        raise MeshError("hollowing did not give a watertight mesh")
    opened = Opening(
        center_m=(float(center[0]), float(center[1]), float(center[2])),
        normal=opening.normal,
        inner_radius_m=float(radius),
        outer_radius_m=opening.outer_radius_m,
    )
    return hollowed, opened


def _mm(metres: float) -> str:
    return f"{1000 * metres:.3g} mm"
