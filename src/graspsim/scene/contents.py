"""Contents of containers: a few dozen small spheres, so that pouring and spilling are physical.

Sizing: the sphere radius is ``clip(radius_fraction x opening inner radius, min, max)``, so that
several spheres pass the opening side by side (a can's 9 mm mouth gets 2.7 mm spheres).

Placement (object frame, before the grasp): a cubic lattice of pitch ``2 r + gap`` over the
bounding box, keeping the points that

1. lie below the rim by at least one radius;
2. are enclosed by the true mesh: rays along -z, +x, -x, +y and -y all hit it (a mug's handle
   loop is not a cavity);
3. clear every CoACD hull by ``r + gap``: for a convex hull with face planes ``n_i . p + d_i``,
   ``max_i (n_i . p + d_i)`` is a lower bound on the distance from ``p`` to the hull, so a point
   whose bound exceeds ``r + gap`` for every hull cannot start inside the collision geometry.

The lowest ``count`` points are filled. Spheres are frictionless (``condim 1``), like a liquid.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from dm_control import mjcf
from scipy.spatial import ConvexHull

from graspsim.assets.objects import ObjectRecord
from graspsim.config import ContentsConfig

_RAY_DIRECTIONS = np.array([[0, 0, -1], [1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0]], dtype=float)


@dataclass(frozen=True)
class Contents:
    """Sphere radius (m), mass (kg) and initial centres in the object frame, shape (n, 3)."""

    radius_m: float
    mass_kg: float
    positions: np.ndarray

    def __len__(self) -> int:
        return len(self.positions)


def particle_radius(record: ObjectRecord, config: ContentsConfig) -> float:
    radius = config.radius_fraction * record.require_opening().inner_radius_m
    return float(np.clip(radius, config.min_radius_m, config.max_radius_m))


def _hull_bounds(hulls: list[np.ndarray], points: np.ndarray) -> np.ndarray:
    """For each point, the smallest over hulls of the max face-plane distance (see docstring)."""
    nearest = np.full(len(points), np.inf)
    for vertices in hulls:
        try:
            equations = ConvexHull(vertices).equations  # rows (n, d): n . p + d <= 0 inside
        except Exception:  # a degenerate (flat) hull: treat its vertices' box as the hull
            lower, upper = vertices.min(axis=0), vertices.max(axis=0)
            gap = np.maximum(lower - points, points - upper).max(axis=1)
            nearest = np.minimum(nearest, gap)
            continue
        bound = (points @ equations[:, :3].T + equations[:, 3]).max(axis=1)
        nearest = np.minimum(nearest, bound)
    return nearest


def place_contents(
    record: ObjectRecord, config: ContentsConfig, count: int, *, seed: int | None = None
) -> Contents | None:
    """The spheres that fill ``record`` (None for an object without an opening or cavity).

    ``seed``: another placement of the same ``count`` spheres, for perturbed worlds: the
    lattice is shifted along x and y by ``U(0, pitch)`` each, drawn by
    ``numpy.random.default_rng(seed)``; a shift that fits fewer than ``count`` spheres falls
    back to the unshifted lattice, so every placement of an object has the same particles."""
    if seed is not None:
        shift = np.random.default_rng(seed).uniform(0.0, 1.0, 2)
        shifted = _place(record, config, count, shift)
        if shifted is not None and len(shifted) == count:
            return shifted
    return _place(record, config, count, np.zeros(2))


def _place(
    record: ObjectRecord, config: ContentsConfig, count: int, shift: np.ndarray
) -> Contents | None:
    """:func:`place_contents` on the lattice shifted by ``shift`` (in pitches) along x and y."""
    if record.opening is None or count <= 0:
        return None
    radius = particle_radius(record, config)
    pitch = 2 * radius + config.gap_m
    lower, upper = record.mesh.bounds
    rim_z = record.opening.center_m[2]
    axes = [
        np.arange(lower[i] + radius + shift[i] * pitch, upper[i] - radius + 1e-9, pitch)
        for i in range(2)
    ]
    heights = np.arange(radius + config.gap_m, rim_z - radius, pitch)
    if not all(len(a) for a in axes) or not len(heights):
        return None
    grid = np.stack(np.meshgrid(*axes, heights, indexing="ij"), axis=-1).reshape(-1, 3)
    grid = grid[_hull_bounds(record.hulls, grid) > radius + config.gap_m]
    if len(grid) == 0:
        return None
    enclosed = np.ones(len(grid), dtype=bool)
    ray = record.mesh.ray
    for direction in _RAY_DIRECTIONS:
        enclosed &= ray.intersects_any(grid, np.tile(direction, (len(grid), 1)))
    grid = grid[enclosed]
    if len(grid) == 0:
        return None
    # Lowest first; within a layer, nearest the opening's axis first.
    axis_xy = np.asarray(record.opening.center_m[:2])
    order = np.lexsort((np.linalg.norm(grid[:, :2] - axis_xy, axis=1), grid[:, 2]))
    chosen = grid[order[:count]]
    mass = config.density_kg_m3 * 4.0 / 3.0 * np.pi * radius**3
    return Contents(radius_m=radius, mass_kg=float(mass), positions=chosen)


def spill_tilt_deg(record: ObjectRecord, contents: Contents) -> float:
    """The tilt at which the fill's surface would reach the rim: ``atan((h_rim - h_fill) / R)``
    with ``h_fill`` the top of the highest particle and ``R`` the opening's inner radius."""
    opening = record.require_opening()
    fill_top = float(contents.positions[:, 2].max()) + contents.radius_m
    rim = float(opening.center_m[2])
    return float(np.degrees(np.arctan2(rim - fill_top, opening.inner_radius_m)))


def rigid_load(record: ObjectRecord, contents: Contents) -> tuple[float, np.ndarray, np.ndarray]:
    """``(mass, com, inertia about com)`` of the object with its contents frozen in place.

    The contents as point masses ``m_p`` at their fill positions ``p_i`` (object frame), rigidly
    attached: ``M = m_o + n m_p``, ``c = (m_o c_o + m_p sum p_i) / M`` and, by the parallel-axis
    theorem, ``I = I_o + m_o S(c_o - c) + m_p sum S(p_i - c)`` with
    ``S(r) = |r|^2 E - r r^T``. The fast fidelity carries this load where contents decide
    nothing (lift, clean, push, pull).
    """

    def shift(r: np.ndarray) -> np.ndarray:
        return float(r @ r) * np.eye(3) - np.outer(r, r)

    m_o, c_o = record.mass_kg, np.asarray(record.com_m, dtype=float)
    m_p, points = contents.mass_kg, contents.positions
    mass = m_o + m_p * len(points)
    com = (m_o * c_o + m_p * points.sum(axis=0)) / mass
    inertia = np.asarray(record.inertia_kg_m2, dtype=float) + m_o * shift(c_o - com)
    inertia = inertia + m_p * sum(shift(p - com) for p in points)
    return float(mass), com, inertia


def add_particles(
    arena: mjcf.RootElement,
    contents: Contents,
    offset: np.ndarray,
    rgba: tuple[float, ...] = (0.15, 0.45, 0.95, 1),
    *,
    joints: str = "free",
) -> list[str]:
    """Add one sphere body per particle to the arena, at ``offset + position``.

    Returns the body names (``particle_000``, ...). Particles are top-level bodies because their
    joints must hang from the world. ``joints="free"`` gives each a free joint (6 dofs);
    ``"slide"`` gives three world-axis slides (3 dofs): a frictionless sphere is pushed only
    through its centre, so its spin is never excited and the two move alike, with half the dofs
    for the solver.
    """
    if joints not in ("free", "slide"):
        raise ValueError(f"joints must be 'free' or 'slide', got {joints!r}")
    names = []
    for i, position in enumerate(contents.positions):
        name = f"particle_{i:03d}"
        body = arena.worldbody.add("body", name=name, pos=(offset + position).tolist())
        if joints == "free":
            body.add("freejoint", name=name)
        else:
            for axis, label in zip(np.eye(3), "xyz", strict=True):
                body.add("joint", name=f"{name}_{label}", type="slide", axis=axis.tolist())
        body.add(
            "geom", name=name, type="sphere", size=[contents.radius_m], mass=contents.mass_kg,
            rgba=list(rgba), condim=1, priority=1,
        )  # fmt: skip
        names.append(name)
    return names
