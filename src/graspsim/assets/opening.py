"""Openings of containers: the round mouth through which contents go in and out.

An :class:`Opening` is a disc on the rim plane of a container, in the object frame (metres,
origin at the centre of the bottom face of the AABB, +z up): its centre, its outward normal
(``(0, 0, 1)`` for an upright container), the inner radius (the mouth) and the outer radius (out
to the outer edge of the rim).

Two ways to get one for a mesh that has no recorded opening:

* :func:`detect_cavity_opening` looks down on the mesh and finds a cavity open to the top;
* :func:`top_face_opening` declares the flat top face of the mesh to be the opening.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import trimesh
from scipy import ndimage

from graspsim.errors import InputError

_DICT_KEYS = ("center_m", "normal", "inner_radius_m", "outer_radius_m")
_CROSS = ndimage.generate_binary_structure(2, 1)
_SQUARE = ndimage.generate_binary_structure(2, 2)


@dataclass(frozen=True)
class Opening:
    """A round opening: a disc of ``outer_radius_m`` with a hole of ``inner_radius_m``.

    ``center_m`` is the centre of the mouth on the rim plane and ``normal`` the unit vector out
    of the container through the mouth. The constructor checks the values and normalises
    ``normal``; it raises :class:`InputError` on non-finite values, a zero normal, negative
    radii or ``inner_radius_m > outer_radius_m``.
    """

    center_m: tuple[float, float, float]
    normal: tuple[float, float, float]
    inner_radius_m: float
    outer_radius_m: float

    def __post_init__(self) -> None:
        center = _vector3(self.center_m, "center_m")
        normal = np.asarray(_vector3(self.normal, "normal"))
        length = float(np.linalg.norm(normal))
        if length < 1e-9:
            raise InputError("opening normal is zero")
        inner = _finite(self.inner_radius_m, "inner_radius_m")
        outer = _finite(self.outer_radius_m, "outer_radius_m")
        if inner < 0 or outer < 0:
            raise InputError(f"opening radii must be >= 0, got {inner} and {outer}")
        if inner > outer:
            raise InputError(f"opening inner radius {inner} exceeds outer radius {outer}")
        object.__setattr__(self, "center_m", center)
        object.__setattr__(self, "normal", tuple(float(v) for v in normal / length))
        object.__setattr__(self, "inner_radius_m", inner)
        object.__setattr__(self, "outer_radius_m", outer)

    def to_dict(self) -> dict[str, list[float] | float]:
        """Plain-float form, rounded to 0.1 mm (and 1e-4 for the normal), for JSON files."""
        return {
            "center_m": [_round(v) for v in self.center_m],
            "normal": [_round(v) for v in self.normal],
            "inner_radius_m": _round(self.inner_radius_m),
            "outer_radius_m": _round(self.outer_radius_m),
        }

    @classmethod
    def from_dict(cls, data: Mapping[str, object]) -> Opening:
        """Inverse of :meth:`to_dict`; raises :class:`InputError` on missing or extra keys."""
        if not isinstance(data, Mapping):
            raise InputError(f"an opening must be a mapping, got {type(data).__name__}")
        missing = [key for key in _DICT_KEYS if key not in data]
        extra = sorted(set(data) - set(_DICT_KEYS))
        if missing or extra:
            raise InputError(f"opening keys: missing {missing}, unexpected {extra}")
        return cls(
            center_m=_vector3(data["center_m"], "center_m"),
            normal=_vector3(data["normal"], "normal"),
            inner_radius_m=_finite(data["inner_radius_m"], "inner_radius_m"),
            outer_radius_m=_finite(data["outer_radius_m"], "outer_radius_m"),
        )

    def translated(self, offset: Sequence[float] | np.ndarray) -> Opening:
        """The same opening moved by ``offset`` (metres); the normal is unchanged."""
        shift = _vector3(offset, "offset")
        center = _vector3([c + s for c, s in zip(self.center_m, shift, strict=True)], "center")
        return Opening(center, self.normal, self.inner_radius_m, self.outer_radius_m)


def detect_cavity_opening(
    mesh: trimesh.Trimesh, *, min_depth_m: float = 0.01, resolution_m: float | None = None
) -> Opening | None:
    """Find the rim of a cavity that opens upwards, or ``None`` when there is none.

    The mesh is looked at from straight above: a height map of the first surface hit by a
    vertical ray through each cell of a grid over the AABB footprint (``resolution_m`` per cell,
    by default 1/160 of the smaller footprint extent, clamped to 0.4-2 mm). A cavity is a
    region of the map that water poured from above would fill: the height map is flooded from
    the outside (the grid border and every cell where the ray misses the mesh), and each cell's
    depth is its flood level minus its height. Connected cells with a depth above 0.1 mm form
    basins; the largest basin whose deepest cell lies at least ``min_depth_m`` below its flood
    level is the cavity. Basins never touch the outside, so a through-hole (a ring lying flat)
    is no cavity.

    The returned opening has its centre at the cavity's centroid, at the rim height (the median
    height of the cells bordering the cavity), normal ``(0, 0, 1)``, an inner radius of
    ``sqrt(cavity area / pi)`` and an outer radius out to the outer edge of the rim: the cells
    connected to the cavity's border whose height is within ``max(1 mm, one cell)`` of the rim
    height, measured as the median over 5-degree sectors of their farthest distance from the
    centre, so that a spout or a handle at rim height does not inflate it.
    """
    min_depth_m = _finite(min_depth_m, "min_depth_m")
    heights, hit, xs, ys, cell = _height_map(mesh, resolution_m)
    outside = ~hit
    outside[[0, -1], :] = True
    outside[:, [0, -1]] = True
    depth = _flood_level(heights, outside) - heights
    basin = _deepest_basin(depth, outside, min_depth_m)
    if basin is None:
        return None
    border = ndimage.binary_dilation(basin, structure=_SQUARE) & ~basin
    rim_height = float(np.median(heights[border]))
    grid_x, grid_y = np.meshgrid(xs, ys, indexing="ij")
    center_xy = np.array([grid_x[basin].mean(), grid_y[basin].mean()])
    inner = math.sqrt(basin.sum() * cell**2 / math.pi)
    rim_tol = max(1e-3, cell)
    rim = _regions_touching(hit & (np.abs(heights - rim_height) <= rim_tol), border)
    offsets = np.column_stack([grid_x[rim] - center_xy[0], grid_y[rim] - center_xy[1]])
    outer = _sector_median_reach(offsets) + 0.5 * cell
    center = (float(center_xy[0]), float(center_xy[1]), rim_height)
    return Opening(center, (0.0, 0.0, 1.0), inner, max(outer, inner))


def top_face_opening(mesh: trimesh.Trimesh, *, tolerance_m: float | None = None) -> Opening:
    """Declare the flat top face of ``mesh`` to be its opening (for meshes without a cavity).

    The top face is the set of faces within ``tolerance_m`` (default: the larger of 1 mm and 1 %
    of the height) of the AABB top whose normals point up (within 10 degrees). The opening's
    centre is the area-weighted centroid of that face, lifted to the AABB top; the normal is
    ``+z``; the outer radius is half the smaller x/y extent of the face; the inner radius is the
    radius of a disc of the face's area, ``sqrt(area / pi)``, capped at the outer radius (a round
    top face has inner == outer, a square one inner ~ 1.13 x outer, capped). A mesh with a
    pointed top (no upward faces there) gets a zero-radius opening at its highest vertex.
    """
    z_top = float(mesh.bounds[1][2])
    height = float(mesh.extents[2])
    tol = max(1e-3, 0.01 * height) if tolerance_m is None else _finite(tolerance_m, "tolerance_m")
    triangles = mesh.triangles
    upward = mesh.face_normals[:, 2] >= math.cos(math.radians(10.0))
    near_top = triangles[:, :, 2].min(axis=1) >= z_top - tol
    faces = upward & near_top
    if not faces.any():
        apex = mesh.vertices[np.argmax(mesh.vertices[:, 2])]
        return Opening((float(apex[0]), float(apex[1]), z_top), (0.0, 0.0, 1.0), 0.0, 0.0)
    areas = mesh.area_faces[faces]
    centroids = triangles[faces].mean(axis=1)
    center_xy = (centroids[:, :2] * areas[:, None]).sum(axis=0) / areas.sum()
    corners = triangles[faces].reshape(-1, 3)[:, :2]
    outer = 0.5 * float((corners.max(axis=0) - corners.min(axis=0)).min())
    inner = min(math.sqrt(float(areas.sum()) / math.pi), outer)
    center = (float(center_xy[0]), float(center_xy[1]), z_top)
    return Opening(center, (0.0, 0.0, 1.0), inner, outer)


def _height_map(
    mesh: trimesh.Trimesh, resolution_m: float | None
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, float]:
    """Highest surface point over each grid cell centre: ``(heights, hit, xs, ys, cell)``.

    ``heights[i, j]`` belongs to ``(xs[i], ys[j])``; cells no triangle covers have ``hit``
    False and the height of the AABB bottom. Two cells of padding surround the footprint.
    """
    if not isinstance(mesh, trimesh.Trimesh) or len(mesh.faces) == 0:
        raise InputError("detect_cavity_opening needs a non-empty trimesh.Trimesh")
    lower, upper = np.asarray(mesh.bounds, dtype=float)
    extent = upper[:2] - lower[:2]
    if resolution_m is None:
        cell = float(np.clip(extent.min() / 160.0, 4e-4, 2e-3))
    else:
        cell = _finite(resolution_m, "resolution_m")
        if cell <= 0:
            raise InputError(f"resolution_m must be > 0, got {cell}")
    counts = np.ceil(extent / cell).astype(int) + 4
    origin = 0.5 * (lower[:2] + upper[:2]) - 0.5 * counts * cell
    xs = origin[0] + (np.arange(counts[0]) + 0.5) * cell
    ys = origin[1] + (np.arange(counts[1]) + 0.5) * cell
    flat = np.full(counts[0] * counts[1], -np.inf)
    for chunk in _triangle_chunks(np.asarray(mesh.triangles, dtype=float), cell):
        cells, z = _rasterize(chunk, origin, cell, counts)
        np.maximum.at(flat, cells, z)
    heights = flat.reshape(counts)
    hit = np.isfinite(heights)
    heights[~hit] = lower[2]
    return heights, hit, xs, ys, cell


def _triangle_chunks(triangles: np.ndarray, cell: float) -> list[np.ndarray]:
    """Non-degenerate (in x/y) triangles in chunks of at most ~2 million candidate cells."""
    xy = triangles[:, :, :2]
    doubled_area = np.abs(
        (xy[:, 1, 0] - xy[:, 0, 0]) * (xy[:, 2, 1] - xy[:, 0, 1])
        - (xy[:, 2, 0] - xy[:, 0, 0]) * (xy[:, 1, 1] - xy[:, 0, 1])
    )
    triangles = triangles[doubled_area > 1e-14]
    spans = (triangles[:, :, :2].max(axis=1) - triangles[:, :, :2].min(axis=1)) / cell + 2
    cost = np.cumsum(spans[:, 0] * spans[:, 1])
    if len(cost) == 0:
        return []
    splits = np.searchsorted(cost, np.arange(2e6, cost[-1], 2e6))
    return [chunk for chunk in np.split(triangles, splits) if len(chunk)]


def _rasterize(
    triangles: np.ndarray, origin: np.ndarray, cell: float, counts: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Flat cell indices whose centres the triangles cover, and the triangles' z there."""
    lo = np.ceil((triangles[:, :, :2].min(axis=1) - origin) / cell - 0.5).astype(int)
    hi = np.floor((triangles[:, :, :2].max(axis=1) - origin) / cell - 0.5).astype(int)
    lo = np.maximum(lo, 0)
    hi = np.minimum(hi, counts - 1)
    size = np.maximum(hi - lo + 1, 0)
    per_triangle = size[:, 0] * size[:, 1]
    owner = np.repeat(np.arange(len(triangles)), per_triangle)
    if owner.size == 0:
        return np.zeros(0, dtype=int), np.zeros(0)
    local = np.arange(owner.size) - np.repeat(np.cumsum(per_triangle) - per_triangle, per_triangle)
    ix = lo[owner, 0] + local // size[owner, 1]
    iy = lo[owner, 1] + local % size[owner, 1]
    px = origin[0] + (ix + 0.5) * cell
    py = origin[1] + (iy + 0.5) * cell
    a, b, c = (triangles[owner, k] for k in range(3))
    det = (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (c[:, 0] - a[:, 0]) * (b[:, 1] - a[:, 1])
    u = ((px - a[:, 0]) * (c[:, 1] - a[:, 1]) - (c[:, 0] - a[:, 0]) * (py - a[:, 1])) / det
    v = ((b[:, 0] - a[:, 0]) * (py - a[:, 1]) - (px - a[:, 0]) * (b[:, 1] - a[:, 1])) / det
    # Inclusive edges: a cell centre on an edge shared by two triangles must not be lost.
    inside = (u >= -1e-9) & (v >= -1e-9) & (u + v <= 1 + 1e-9)
    z = a[:, 2] + u * (b[:, 2] - a[:, 2]) + v * (c[:, 2] - a[:, 2])
    return (ix * counts[1] + iy)[inside], z[inside]


def _flood_level(heights: np.ndarray, outside: np.ndarray) -> np.ndarray:
    """Level water poured from above settles at: grey reconstruction by erosion from outside.

    Water spreads to the 4 edge neighbours only, so a one-cell rim touching diagonally holds it.
    """
    level = np.where(outside, heights, np.inf)
    for _ in range(20 * sum(heights.shape)):
        lowered = np.maximum(ndimage.grey_erosion(level, footprint=_CROSS, mode="nearest"), heights)
        if np.array_equal(lowered, level):
            break
        level = lowered
    return level


def _deepest_basin(depth: np.ndarray, outside: np.ndarray, min_depth_m: float) -> np.ndarray | None:
    """Mask of the largest basin at least ``min_depth_m`` deep that does not touch the outside."""
    labels, count = ndimage.label(depth > 1e-4, structure=_SQUARE)
    if count == 0:
        return None
    index = np.arange(1, count + 1)
    deepest = ndimage.maximum(depth, labels, index)
    areas = ndimage.sum(np.ones_like(depth), labels, index)
    # Water moves to edge neighbours only (see _flood_level); so does touching the outside.
    touches = ndimage.maximum(ndimage.binary_dilation(outside, structure=_CROSS), labels, index)
    valid = (np.asarray(deepest) >= min_depth_m) & (np.asarray(touches) == 0)
    if not valid.any():
        return None
    best = index[valid][np.argmax(np.asarray(areas)[valid])]
    return labels == best


def _regions_touching(mask: np.ndarray, seeds: np.ndarray) -> np.ndarray:
    """Connected regions of ``mask`` that contain at least one ``seeds`` cell."""
    labels, _ = ndimage.label(mask, structure=_SQUARE)
    keep = np.unique(labels[seeds & mask])
    return np.isin(labels, keep[keep > 0])


def _sector_median_reach(offsets: np.ndarray, sectors: int = 72) -> float:
    """Median over angular sectors of the farthest offset in each non-empty sector."""
    if len(offsets) == 0:
        return 0.0
    angle = np.arctan2(offsets[:, 1], offsets[:, 0])
    sector = np.minimum(((angle + np.pi) / (2 * np.pi) * sectors).astype(int), sectors - 1)
    reach = np.zeros(sectors)
    np.maximum.at(reach, sector, np.hypot(offsets[:, 0], offsets[:, 1]))
    return float(np.median(reach[np.bincount(sector, minlength=sectors) > 0]))


def _vector3(values: Any, name: str) -> tuple[float, float, float]:
    try:
        array = np.asarray(values, dtype=float).reshape(-1)
    except (TypeError, ValueError) as error:
        raise InputError(f"{name} must be 3 numbers, got {values!r}") from error
    if array.shape != (3,) or not np.all(np.isfinite(array)):
        raise InputError(f"{name} must be 3 finite numbers, got {values!r}")
    return (float(array[0]), float(array[1]), float(array[2]))


def _finite(value: Any, name: str) -> float:
    if isinstance(value, bool):
        raise InputError(f"{name} must be a number, got {value!r}")
    try:
        number = float(value)
    except (TypeError, ValueError) as error:
        raise InputError(f"{name} must be a number, got {value!r}") from error
    if not math.isfinite(number):
        raise InputError(f"{name} must be finite, got {value!r}")
    return number


def _round(value: float) -> float:
    # round(-0.0) stays -0.0 and reads oddly in JSON; adding 0.0 turns it into 0.0.
    return round(float(value), 4) + 0.0
