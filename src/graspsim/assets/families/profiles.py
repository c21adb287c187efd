"""Profile geometry of the parametric objects: vessels of revolution, handles, spouts.

Bodies are solids of revolution (``trimesh.creation.revolve`` of a closed half-section in the
(r, z) plane, 64 sections) whose section already holds the wall: the outer profile and an inner
profile offset from it perpendicular to each segment (by ``base`` under the floor, by ``wall``
inside vertical walls, blended by slope in between). So a container is a true thin-walled solid
with a cavity open at the top and a flat rim at ``z = height``. Handles (tori, rods) and spouts
(a convex beak with a groove) are cut back to the middle of the wall and boolean-unioned into
the body with manifold3d, so the result is one solid and no face of an attachment coincides
with a wall surface. Walls are at least 2.5 mm.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
import trimesh
from scipy.spatial import Delaunay, QhullError

from graspsim.assets.families.spec import FAMILY_DENSITY, FAMILY_MATERIAL, GeneratedObject
from graspsim.assets.opening import Opening
from graspsim.errors import InputError

_SECTIONS = 64

UP = (0.0, 0.0, 1.0)


def rests_upright(mesh: trimesh.Trimesh, tolerance_m: float = 1e-6) -> bool:
    """Does the centre of mass (uniform density) lie over the base the mesh stands on?

    The base is the convex hull of the vertices within ``tolerance_m`` of the AABB bottom.
    """
    z_min = mesh.bounds[0][2]
    contact = mesh.vertices[mesh.vertices[:, 2] <= z_min + tolerance_m][:, :2]
    if len(contact) < 3:
        return False
    try:
        hull = Delaunay(contact)
    except QhullError:  # all contact points on a line
        return False
    return bool(hull.find_simplex(mesh.center_mass[:2]) >= 0)


def taper_path(bottom_radius: float, top_radius: float, height: float) -> np.ndarray:
    """Outer half-section path of a truncated cone: axis foot, bottom corner, rim corner."""
    return np.array([(0.0, 0.0), (bottom_radius, 0.0), (top_radius, height)])


def shell_profile(outer: np.ndarray, wall: float, base: float) -> tuple[np.ndarray, float]:
    """Closed half-section of a thin-walled vessel, and its inner rim radius.

    ``outer`` runs from ``(0, 0)`` along the bottom and up the outside to the rim corner
    ``(r_top, height)``. The inner path is offset ``base`` above the floor and ``wall`` inside
    the vertical walls (see :func:`_offset_path`) and ends on the rim plane, which makes the rim
    a flat ring.
    """
    inner = _offset_path(outer, wall, base)
    if np.any(inner[1:, 0] <= 1e-3) or np.any(np.diff(inner[:, 1]) < -1e-12):
        raise InputError("the wall or floor is too thick for the vessel's size")
    if inner[-1, 0] >= outer[-1, 0] - 0.5 * wall:
        raise InputError("the rim is thinner than the wall")
    return np.vstack([outer, inner[::-1]]), float(inner[-1, 0])


def mid_wall_solid(outer: np.ndarray, wall: float, base: float) -> trimesh.Trimesh:
    """Solid bounded by the middle of the wall and floor, extended 10 cm above the rim.

    Attachments are cut back to it, so they end inside the wall and no face of theirs
    coincides with a wall surface (coplanar faces make booleans fragile).
    """
    inner = _offset_path(outer, 0.5 * wall, 0.5 * base)
    top = outer[-1, 1] + 0.1
    profile = np.vstack([inner, [(inner[-1, 0], top), (0.0, top)]])
    return revolve(profile)


def _offset_path(outer: np.ndarray, wall: float, base: float) -> np.ndarray:
    """Path offset inwards by ``base`` on level segments, ``wall`` on vertical ones.

    A segment at slope angle a (from the horizontal) is offset by ``base + (wall - base) sin a``,
    so every segment is at least ``min(wall, base)`` thick.
    Each vertex is where consecutive offset segments meet (a mitre). The path starts on the
    axis and ends on the rim plane ``z = outer[-1, 1]``.
    """
    starts, ends = outer[:-1], outer[1:]
    directions = ends - starts
    directions /= np.linalg.norm(directions, axis=1, keepdims=True)
    # Left normals point into the wall because the section is walked anticlockwise.
    normals = np.column_stack([-directions[:, 1], directions[:, 0]])
    # Blend from the floor thickness on level segments to the wall on vertical ones: a jump
    # between two nearly parallel segments would throw their mitre far off.
    distances = base + (wall - base) * np.abs(directions[:, 1])
    anchors = starts + normals * distances[:, None]
    points = [_intersect(anchors[0], directions[0], np.zeros(2), np.array([0.0, 1.0]))]
    for i in range(len(anchors) - 1):
        points.append(_intersect(anchors[i], directions[i], anchors[i + 1], directions[i + 1]))
    rim = np.array([0.0, outer[-1, 1]])
    points.append(_intersect(anchors[-1], directions[-1], rim, np.array([1.0, 0.0])))
    return np.array(points)


def _intersect(p: np.ndarray, u: np.ndarray, q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Intersection of the lines ``p + t u`` and ``q + s v``; ``q`` when they are parallel."""
    cross = u[0] * v[1] - u[1] * v[0]
    if abs(cross) < 1e-12:
        return q.copy()
    t = ((q[0] - p[0]) * v[1] - (q[1] - p[1]) * v[0]) / cross
    return p + t * u


def revolve(profile: np.ndarray) -> trimesh.Trimesh:
    """Solid of revolution about +z of a closed (r, z) polygon, outward-facing."""
    profile = np.asarray(profile, dtype=float)
    if not np.allclose(profile[0], profile[-1]):
        profile = np.vstack([profile, profile[:1]])
    r, z = profile[:, 0], profile[:, 1]
    if np.sum(r[:-1] * z[1:] - r[1:] * z[:-1]) < 0:
        # revolve() faces outwards only for anticlockwise sections.
        profile = profile[::-1]
    return trimesh.creation.revolve(profile, sections=_SECTIONS)


def torus(
    radius: float, tube: float, center: tuple[float, float, float], *, vertical: bool
) -> trimesh.Trimesh:
    """A torus of centre-line ``radius`` and tube ``tube``; vertical: in the x-z plane."""
    transform = trimesh.transformations.translation_matrix(center)
    if vertical:
        transform = transform @ trimesh.transformations.rotation_matrix(np.pi / 2, [1, 0, 0])
    return trimesh.creation.torus(radius, tube, 32, 12, transform=transform)


def side_handle(family: str, p: Mapping[str, float]) -> trimesh.Trimesh:
    """Vertical loop handle on +x: a ring in the x-z plane centred on the tapered outer wall."""
    height, z_ring = p["height"], p["handle_z"]
    reach = p["handle_radius"] + p["handle_tube"]
    if z_ring - reach < 0 or z_ring + reach > height:
        raise InputError(f"{family} handle ring must lie between the floor and the rim")
    x_ring = p["bottom_radius"] + (p["top_radius"] - p["bottom_radius"]) * z_ring / height
    return torus(p["handle_radius"], p["handle_tube"], (x_ring, 0.0, z_ring), vertical=True)


def spout_solid(p: Mapping[str, float], inner_top: float) -> trimesh.Trimesh:
    """Pouring beak on the rim at -x: a convex wedge minus a round groove along its axis.

    Along ``u = -x`` the groove floor climbs from 1 mm above the rim at the inner rim edge by
    ``spout_rise`` to the tip at ``top_radius + spout_length``; the side walls stand 5 mm above
    the floor; the underside runs from 20 mm below the rim at the outer wall to 5 mm below the
    floor at the tip. Parts inside the wall are cut off later (see :func:`attach`).
    """
    rim_z, top_r = p["height"], p["top_radius"]
    tip = top_r + p["spout_length"]
    width = p["spout_width"]

    def floor(u: float) -> float:
        return rim_z + 1e-3 + p["spout_rise"] * (u - inner_top) / (tip - inner_top)

    def underside(u: float) -> float:
        return rim_z - 0.02 + (floor(tip) - 5e-3 - rim_z + 0.02) * (u - top_r) / (tip - top_r)

    def half_width(u: float) -> float:
        return 0.5 * width * (1.0 - 0.25 * (u - top_r) / (tip - top_r))

    corners = [
        (-u, side * half_width(u), z)
        for u in (0.5 * inner_top, tip)
        for side in (1.0, -1.0)
        for z in (underside(u), floor(u) + 5e-3)
    ]
    beak = trimesh.convex.convex_hull(np.array(corners))
    groove_r = 0.3 * width
    start, stop = 0.3 * inner_top, tip + 0.01
    groove = trimesh.creation.cylinder(
        groove_r,
        segment=[(-start, 0.0, floor(start) + groove_r), (-stop, 0.0, floor(stop) + groove_r)],
        sections=24,
    )
    return trimesh.boolean.difference([beak, groove], engine="manifold")


def attach(
    body: trimesh.Trimesh, parts: list[trimesh.Trimesh], mid_wall: trimesh.Trimesh
) -> trimesh.Trimesh:
    """Union of ``body`` and ``parts``, each part first cut back to the middle of the wall."""
    trimmed = [trimesh.boolean.difference([part, mid_wall], engine="manifold") for part in parts]
    return trimesh.boolean.union([body, *trimmed], engine="manifold")


def finish(
    family: str, mesh: trimesh.Trimesh, opening: Opening | None, params: dict[str, float]
) -> GeneratedObject:
    """Check the solid, move it into the object frame (and the opening with it), package it."""
    if not (mesh.is_watertight and mesh.is_winding_consistent and mesh.is_volume):
        raise InputError(f"these {family} parameters do not give a valid solid")
    lower, upper = mesh.bounds
    offset = np.array([-0.5 * (lower[0] + upper[0]), -0.5 * (lower[1] + upper[1]), -lower[2]])
    mesh.apply_translation(offset)
    if not rests_upright(mesh):
        raise InputError(f"this {family} would tip over: its centre of mass is off its base")
    return GeneratedObject(
        mesh=mesh,
        family=family,
        opening=None if opening is None else opening.translated(offset),
        density_kg_m3=FAMILY_DENSITY[family],
        material=FAMILY_MATERIAL[family],
        params=params,
    )
