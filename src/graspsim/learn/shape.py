"""What the learned F knows of an object: a few numbers and a cheap description of its shape.

Kitchen objects are, nearly all, a body of revolution about a vertical axis with something
sticking out of it (a handle, a spout, a pan's long grip). :class:`ObjectShape` describes that
from the mesh alone, so it works for user meshes as well as for generated ones:

- **axis**: the body's vertical axis passes through the centre of the footprint, i.e. the
  centre of the xy-bounding box of the surface within the bottom 10 % of the height (handles
  and spouts do not reach the table);
- **body radius** ``r_body(z)``: in each of :data:`N_BANDS` height bands, the median over
  :data:`N_SECTORS` azimuth sectors of the farthest surface point of that sector from the axis
  (0 for an empty sector). A handle fills a few sectors, so the median ignores it;
- **protrusion**: the surface points farther than ``r_body(z) + max(3 mm, 8 % r_body)`` from
  the axis (a handle, a spout); the features measure a grasp's distance to the nearest one.

Everything is computed once per object from an even sample of its surface (seeded, so the same
mesh always gives the same shape).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import trimesh
from scipy.spatial import cKDTree

N_SURFACE_POINTS = 4000
N_BANDS = 16
N_SECTORS = 24
FOOT_FRACTION = 0.1


@dataclass(frozen=True)
class OpeningDisc:
    """A container's mouth (object frame, metres): rim centre, outward normal, radii."""

    center_m: np.ndarray
    normal: np.ndarray
    inner_radius_m: float
    outer_radius_m: float

    @classmethod
    def from_any(cls, opening) -> OpeningDisc | None:
        """From an :class:`~graspsim.assets.opening.Opening`, a dict of its fields, or None."""
        if opening is None:
            return None
        fields = opening if isinstance(opening, dict) else opening.to_dict()
        get = fields.__getitem__
        return cls(
            center_m=np.asarray(get("center_m"), dtype=float),
            normal=np.asarray(get("normal"), dtype=float),
            inner_radius_m=float(get("inner_radius_m")),
            outer_radius_m=float(get("outer_radius_m")),
        )


@dataclass(frozen=True)
class ObjectShape:
    """An object as the features see it, in the object frame (+z up)."""

    name: str
    family: str
    mass_kg: float
    extents_m: np.ndarray  # (3,)
    opening: OpeningDisc | None
    mesh: trimesh.Trimesh = field(repr=False)
    com_m: np.ndarray  # centre of mass of the solid mesh (uniform density)
    axis_xy: np.ndarray  # (2,) where the body's vertical axis crosses the table
    band_edges_m: np.ndarray = field(repr=False)  # (N_BANDS + 1,) heights
    band_radius_m: np.ndarray = field(repr=False)  # (N_BANDS,) body radius per band
    protrusion: cKDTree | None = field(repr=False)  # surface points outside the body

    @classmethod
    def from_mesh(
        cls,
        name: str,
        family: str,
        mass_kg: float,
        extents_m,
        opening,
        vertices: np.ndarray,
        faces: np.ndarray,
    ) -> ObjectShape:
        mesh = trimesh.Trimesh(np.asarray(vertices, float), np.asarray(faces, int), process=False)
        points, _ = trimesh.sample.sample_surface(mesh, N_SURFACE_POINTS, seed=0)
        points = np.vstack([points, mesh.vertices])
        height = float(np.ptp(points[:, 2]))
        bottom = float(points[:, 2].min())
        foot = points[points[:, 2] <= bottom + max(FOOT_FRACTION * height, 3e-3)]
        axis_xy = (foot[:, :2].min(axis=0) + foot[:, :2].max(axis=0)) / 2

        offsets = points[:, :2] - axis_xy
        radius = np.hypot(offsets[:, 0], offsets[:, 1])
        sector = (np.arctan2(offsets[:, 1], offsets[:, 0]) + np.pi) / (2 * np.pi) * N_SECTORS
        sector = np.minimum(sector.astype(int), N_SECTORS - 1)
        edges = np.linspace(bottom, bottom + max(height, 1e-6), N_BANDS + 1)
        band = np.clip(np.searchsorted(edges, points[:, 2], side="right") - 1, 0, N_BANDS - 1)
        band_radius = np.zeros(N_BANDS)
        for b in range(N_BANDS):
            # An empty sector reaches 0: above a pan's rim only its handle is left, no body.
            reach = [radius[(band == b) & (sector == s)] for s in range(N_SECTORS)]
            band_radius[b] = np.median([r.max() if r.size else 0.0 for r in reach])
        body = band_radius[band]
        outside = radius > body + np.maximum(3e-3, 0.08 * body)
        # A few stray points (facets at a band edge) are no handle.
        protrusion = cKDTree(points[outside]) if outside.sum() >= 10 else None
        com = mesh.center_mass if mesh.is_volume else points.mean(axis=0)
        return cls(
            name=name,
            family=family,
            mass_kg=float(mass_kg),
            extents_m=np.asarray(extents_m, dtype=float),
            opening=OpeningDisc.from_any(opening),
            mesh=mesh,
            com_m=np.asarray(com, dtype=float),
            axis_xy=axis_xy,
            band_edges_m=edges,
            band_radius_m=band_radius,
            protrusion=protrusion,
        )

    @classmethod
    def from_record(cls, record) -> ObjectShape:
        """From a library :class:`~graspsim.assets.objects.ObjectRecord` (built-in or user)."""
        mesh = record.mesh
        return cls.from_mesh(
            record.name, record.family, record.mass_kg, record.extents_m, record.opening,
            mesh.vertices, mesh.faces,
        )  # fmt: skip

    @classmethod
    def from_dataset_object(cls, obj) -> ObjectShape:
        """From an object record of a dataset file (``graspsim.dataset.open(...).objects[i]``)."""
        return cls.from_mesh(
            obj.name, obj.family, obj.mass_kg, obj.extents_m, obj.opening, obj.vertices, obj.faces
        )

    def body_radius_at(self, z: np.ndarray) -> np.ndarray:
        """``r_body(z)``: the body's radius at heights ``z`` (clamped to the object's height)."""
        band = np.searchsorted(self.band_edges_m, np.asarray(z), side="right") - 1
        return self.band_radius_m[np.clip(band, 0, N_BANDS - 1)]

    def protrusion_distance(self, points: np.ndarray, cap_m: float) -> np.ndarray:
        """Distance from each point to the nearest handle/spout point (``cap_m`` if none)."""
        if self.protrusion is None:
            return np.full(len(points), cap_m)
        distance, _ = self.protrusion.query(points, distance_upper_bound=cap_m)
        return np.minimum(distance, cap_m)

    @property
    def has_protrusion(self) -> bool:
        return self.protrusion is not None
