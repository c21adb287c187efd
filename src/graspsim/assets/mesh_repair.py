"""Repairing real meshes into one watertight solid (:func:`make_watertight`).

Meshes from other simulators' asset packs are rarely one clean closed surface: a mug's handle is
an open tube pushed into the body, a can's lid a dish glued to the body along the rim, a
bottle's cap a shell over the neck with a disc between the two. :func:`make_watertight`:

1. **weld**: vertices closer than 1 um become one (files duplicate vertices along UV seams and
   between parts); a mesh that is now one closed, consistently wound surface is kept as it is;
2. **parts**: split into the pieces connected through manifold edges. A closed part stays; a
   flat part (a disc between two others, a stray triangle) encloses nothing and is dropped; an
   open part is closed by pymeshfix (which fills its holes), and that counts only if the part
   keeps its bounds (pymeshfix keeps the largest piece it finds and drops the rest);
3. **unite**: the closed parts are boolean-united with manifold3d into one solid;
4. **remesh**: a part that leaks (pymeshfix cannot close it within its bounds) is remeshed
   together with the parts that touch its open edges (a lid and the body it sits on may each
   leak, yet enclose a volume together), from their generalized winding number (Jacobson et
   al. 2013; libigl's fast version). w(x) is 1 inside a closed surface and 0 outside and
   degrades gracefully for open, overlapping and glued parts; its 0.5 level set, by marching
   cubes on a grid of at most 1 mm cells (so within half a cell of the input, and 2-3 mm
   walls, handles and openings survive), is decimated and kept only if nearly all of it lies
   on the input surface (else it would be invented). If manifold3d cannot unite the parts,
   the whole mesh is remeshed the same way.

Refused: what cannot be closed without inventing shape (a flat sheet, a point cloud, a soup of
flat triangles). The :class:`RepairReport` says what happened to each part and the volume
before and after, so a user sees what the repair did.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, replace

import numpy as np
import trimesh

from graspsim.assets.meshes import silence_native_output
from graspsim.errors import MeshError

_WELD_DIGITS = 6  # metres: vertices within ~1 um are one vertex


_FLAT_RATIO = 1e-4  # thickness / size below which a part is a sheet


_MAX_OPEN_PARTS = 100  # more open parts than this are not tried one by one: all remeshed


_MAX_REPORTED_PARTS = 24


_REMESH_MAX_CELL_M = 0.001  # keeps 2-3 mm walls


_REMESH_MAX_POINTS = 2_000_000  # winding numbers cost ~3-6 us each


_REMESH_MAX_FACES = 5000  # CoACD time grows with faces


_REMESH_SUPPORT = 0.9  # of the remeshed area must lie within 2 cells of the input surface


@dataclass(frozen=True)
class PartRepair:
    """One connected part of the input and what the repair did with it.

    ``method``: "kept" (a closed shell), "pymeshfix" (its holes filled), "dropped" (flat: it
    encloses no volume), "winding_number" (remeshed with the leaking parts it belongs with) or
    "empty" (it leaks, and its winding number encloses nothing: dropped).
    """

    faces: int
    closed: bool
    method: str
    volume_m3: float | None  # after its own repair; None if dropped or remeshed with others

    def to_dict(self) -> dict:
        return {
            "faces": self.faces,
            "closed": self.closed,
            "method": self.method,
            "volume_m3": _round(self.volume_m3),
        }


@dataclass(frozen=True)
class RepairReport:
    """What :func:`make_watertight` did. Volumes in m^3; ``None`` where undefined.

    ``method`` is the step that made the final mesh: "none" (closed as read, after welding),
    "pymeshfix" (one part, holes filled), "union" (several parts, each closed, united with
    manifold3d) or "winding_number" (remeshed from the generalized winding number at
    ``remesh_cell_m``). ``parts`` lists the largest parts (all of them up to 24; ``n_parts``
    counts every one).
    """

    method: str
    volume_before_m3: float | None
    volume_after_m3: float
    parts: tuple[PartRepair, ...] = ()
    n_parts: int = 1
    welded_vertices: int = 0
    remesh_cell_m: float | None = None

    @property
    def volume_change(self) -> float | None:
        """Relative change ``(after - before) / before``; ``None`` if the input had no volume."""
        if not self.volume_before_m3:
            return None
        return (self.volume_after_m3 - self.volume_before_m3) / self.volume_before_m3

    def summary(self) -> str:
        """One line for people: what was done, part by part."""
        counts: dict[str, int] = {}
        for part in self.parts:
            counts[part.method] = counts.get(part.method, 0) + 1
        listed = ", ".join(f"{n} {_PART_WORDS[m]}" for m, n in counts.items())
        shown = "" if self.n_parts == len(self.parts) else f" (largest {len(self.parts)} listed)"
        text = f"{self.n_parts} parts{shown}: {listed}; " if self.n_parts > 1 else ""
        if self.method == "winding_number" and self.remesh_cell_m is not None:
            text += f"remeshed from the winding number ({1000 * self.remesh_cell_m:.2g} mm cells)"
            if counts.keys() & {"kept", "pymeshfix"}:
                text += ", united with the rest (manifold3d)"
            return text
        return (
            text
            + {
                "none": "closed as read",
                "pymeshfix": "holes filled by pymeshfix",
                "union": "united (manifold3d)",
            }[self.method]
        )

    def to_dict(self) -> dict:
        change = self.volume_change
        return {
            "method": self.method,
            "volume_before_m3": _round(self.volume_before_m3),
            "volume_after_m3": _round(self.volume_after_m3),
            "volume_change": None if change is None else round(change, 4),
            "n_parts": self.n_parts,
            "parts": [part.to_dict() for part in self.parts],
            "welded_vertices": self.welded_vertices,
            "remesh_cell_m": _round(self.remesh_cell_m),
            "summary": self.summary(),
        }


_PART_WORDS = {
    "kept": "closed as read",
    "pymeshfix": "closed by pymeshfix",
    "dropped": "flat, dropped",
    "winding_number": "closed by the winding-number remesh",
    "empty": "open and enclosing nothing, dropped",
}


def _round(value: float | None) -> float | None:
    return None if value is None else float(f"{value:.6g}")


def make_watertight(
    mesh: trimesh.Trimesh, voxel_resolution: int = 128
) -> tuple[trimesh.Trimesh, RepairReport]:
    """Return a watertight, consistently wound copy of ``mesh`` and what the repair did.

    ``voxel_resolution`` is the least number of winding-number cells along the longest side
    when the mesh must be remeshed (cells are at most 1 mm). Raises :class:`MeshError` when
    nothing encloses a volume or the remesh would invent shape.
    """
    welded, n_welded = _welded(mesh)
    if _is_solid(welded):
        trimesh.repair.fix_normals(welded)
        volume = float(welded.volume)
        part = PartRepair(len(welded.faces), True, "kept", volume)
        return welded, RepairReport("none", volume, volume, (part,), 1, n_welded)

    welded.update_faces(welded.nondegenerate_faces())
    welded.update_faces(welded.unique_faces())
    welded.remove_unreferenced_vertices()
    with np.errstate(all="ignore"):
        # An open surface has no true volume; the divergence-theorem value is an estimate.
        before = abs(float(welded.volume)) or None
    parts = _parts(welded)
    repairs, closed = _close_parts(parts)
    cell = _remesh_cell(welded.extents, voxel_resolution)
    remeshed = _remesh_leaks(parts, repairs, closed, cell)
    solids = [solid for solid in closed if solid is not None]
    if not solids:
        flat = all(r.method == "dropped" for r in repairs)
        raise MeshError(
            f"mesh cannot be made watertight without inventing shape: its {len(parts)} part(s) "
            + ("are all flat (a sheet or a soup of triangles)" if flat else "are open")
            + " and enclose no volume"
        )
    result = _unite(solids)
    if result is None:  # manifold3d refused the union: close everything at once
        result = _winding_number_remesh(welded, cell)
        if result is None:
            raise MeshError("mesh cannot be made watertight: its parts cannot be united")
        remeshed = True
    if remeshed:
        method = "winding_number"
    elif len(solids) > 1:
        method = "union"
    else:
        method = "pymeshfix" if any(r.method == "pymeshfix" for r in repairs) else "none"
    report = RepairReport(
        method, before, float(result.volume), tuple(repairs[:_MAX_REPORTED_PARTS]), len(parts),
        n_welded, cell if remeshed else None,
    )  # fmt: skip
    return result, report


def _remesh_leaks(
    parts: list[trimesh.Trimesh],
    repairs: list[PartRepair],
    closed: list[trimesh.Trimesh | None],
    cell: float,
) -> bool:
    """Remesh the leaking parts with the parts they touch, in place; True if that made a solid.

    A lid and the body it sits on may each leak and still enclose a volume together, so the
    group is closed as one. ``repairs`` and ``closed`` are updated: the group's parts become
    "winding_number" (their solid is the one appended), or the leaking ones "empty".
    """
    if not any(r.method == "leaks" for r in repairs):
        return False
    group = _touching(parts, repairs, 2 * cell)
    joined = trimesh.util.concatenate([parts[i] for i in group])
    if not isinstance(joined, trimesh.Trimesh):
        return False
    patch = _winding_number_remesh(joined, cell)
    for i in group:
        if patch is not None:
            repairs[i], closed[i] = replace(repairs[i], method="winding_number"), None
        elif repairs[i].method == "leaks":
            repairs[i] = replace(repairs[i], method="empty")
    closed.append(patch)
    return patch is not None


def _welded(mesh: trimesh.Trimesh) -> tuple[trimesh.Trimesh, int]:
    """Geometry only (UVs and normals split vertices along seams), vertices within 1 um merged.

    Returns the welded mesh and how many referenced vertices were merged away.
    """
    faces = np.asarray(mesh.faces, dtype=np.int64)
    welded = trimesh.Trimesh(np.asarray(mesh.vertices, dtype=float), faces, process=False)
    welded.merge_vertices(digits_vertex=_WELD_DIGITS)
    return welded, int(len(np.unique(faces)) - len(welded.vertices))


def _parts(mesh: trimesh.Trimesh) -> list[trimesh.Trimesh]:
    """Pieces connected through manifold edges, largest first (not repaired, unlike split())."""
    components = trimesh.graph.connected_components(
        mesh.face_adjacency, nodes=np.arange(len(mesh.faces)), min_len=1
    )
    parts = mesh.submesh(components, only_watertight=False, repair=False)
    pieces = parts if isinstance(parts, list) else [parts]
    return sorted(pieces, key=lambda part: -len(part.faces))


def _close_parts(
    parts: list[trimesh.Trimesh],
) -> tuple[list[PartRepair], list[trimesh.Trimesh | None]]:
    """Close each part on its own: keep closed ones, drop flat ones, fill the others' holes.

    Returns what was done with each part and its closed version (``None``: dropped or leaks).
    """
    repairs: list[PartRepair] = []
    closed: list[trimesh.Trimesh | None] = []
    open_parts = sum(1 for part in parts if not _is_solid(part) and not _is_flat(part))
    for part in parts:
        faces = len(part.faces)
        if _is_solid(part):
            trimesh.repair.fix_normals(part)
            repairs.append(PartRepair(faces, True, "kept", float(part.volume)))
            closed.append(part)
        elif _is_flat(part):
            repairs.append(PartRepair(faces, False, "dropped", None))
            closed.append(None)
        elif open_parts <= _MAX_OPEN_PARTS and (fixed := _pymeshfix(part)) is not None:
            repairs.append(PartRepair(faces, False, "pymeshfix", float(fixed.volume)))
            closed.append(fixed)
        else:
            repairs.append(PartRepair(faces, False, "leaks", None))
            closed.append(None)
    return repairs, closed


def _touching(parts: list[trimesh.Trimesh], repairs: list[PartRepair], gap_m: float) -> list[int]:
    """The leaking parts and every other non-flat part within ``gap_m`` of their open edges."""
    import igl

    group = [i for i, r in enumerate(repairs) if r.method == "leaks"]
    edges = [parts[i].edges_sorted for i in group]
    rims = [
        parts[i].vertices[np.unique(e[trimesh.grouping.group_rows(e, require_count=1)])]
        for i, e in zip(group, edges, strict=True)
    ]
    rim = np.concatenate(rims) if rims else np.zeros((0, 3))
    for j, part in enumerate(parts):
        if j in group or repairs[j].method == "dropped" or len(rim) == 0:
            continue
        squared, _, _ = igl.point_mesh_squared_distance(
            rim, np.asarray(part.vertices, dtype=float), np.asarray(part.faces, dtype=np.int64)
        )
        if squared.min() <= gap_m**2:
            group.append(j)
    return sorted(group)


def _is_flat(part: trimesh.Trimesh) -> bool:
    """Coplanar (or collinear) vertices: a disc, a sheet, a stray triangle."""
    if len(part.vertices) < 4:
        return True
    singular = np.linalg.svd(part.vertices - part.vertices.mean(axis=0), compute_uv=False)
    return bool(singular[-1] <= _FLAT_RATIO * singular[0])


def _unite(solids: list[trimesh.Trimesh]) -> trimesh.Trimesh | None:
    """Boolean union with manifold3d; ``None`` if it fails or is not a solid."""
    if len(solids) == 1:
        return solids[0]
    try:
        united = trimesh.boolean.union(solids, engine="manifold")
    except Exception:  # manifold3d refuses some inputs; the remesh takes over
        return None
    trimesh.repair.fix_normals(united)
    return united if _is_solid(united) else None


def _is_solid(mesh: trimesh.Trimesh) -> bool:
    with warnings.catch_warnings(), np.errstate(all="ignore"):
        warnings.simplefilter("ignore")
        return bool(mesh.is_watertight and mesh.is_winding_consistent and mesh.volume > 0)


def _pymeshfix(part: trimesh.Trimesh) -> trimesh.Trimesh | None:
    """pymeshfix's closed version of ``part``, or ``None`` if it is not a solid of its bounds."""
    import pymeshfix

    try:
        with silence_native_output():
            vertices, faces = pymeshfix.clean_from_arrays(
                np.asarray(part.vertices, dtype=float), np.asarray(part.faces, dtype=np.int32)
            )
    except Exception:
        return None
    if len(faces) == 0:
        return None
    fixed = trimesh.Trimesh(vertices, faces, process=True)
    trimesh.repair.fix_normals(fixed)
    # pymeshfix keeps the largest piece it finds: the result counts only if the bounds survive.
    kept = np.allclose(fixed.extents, part.extents, rtol=0.05, atol=1e-4)
    return fixed if kept and _is_solid(fixed) else None


def decimate(mesh: trimesh.Trimesh, max_faces: int) -> trimesh.Trimesh | None:
    """Quadric decimation to at most ``max_faces`` faces; ``None`` if no solid results.

    Decimation can leave a non-manifold edge or a small hole: pymeshfix closes the result
    again when it is not a solid.
    """
    if len(mesh.faces) > max_faces:
        import fast_simplification

        vertices, faces = fast_simplification.simplify(
            np.asarray(mesh.vertices, dtype=float),
            np.asarray(mesh.faces, dtype=np.int64),
            1.0 - max_faces / len(mesh.faces),
        )
        mesh = trimesh.Trimesh(vertices, faces, process=True)
    return mesh if _is_solid(mesh) else _pymeshfix(mesh)


def _remesh_cell(extents: np.ndarray, resolution: int) -> float:
    """At least ``resolution`` cells along the longest side, at most 1 mm, at most 2 M points."""
    cell = min(float(extents.max()) / resolution, _REMESH_MAX_CELL_M)
    budget = (float(np.prod(extents + 4 * cell)) / _REMESH_MAX_POINTS) ** (1 / 3)
    return max(cell, budget)


def _winding_number_remesh(mesh: trimesh.Trimesh, cell: float) -> trimesh.Trimesh | None:
    """The 0.5 level set of the generalized winding number of ``mesh`` on a grid of ``cell``.

    w(x) = (1 / 4 pi) * sum over triangles of the solid angle they subtend at x: 1 inside a
    closed surface, 0 outside, and in between near holes and where open parts overlap.
    ``None`` when w stays below 1/2 (the parts enclose nothing); :class:`MeshError` when the
    surface found would lie where the input has none (it would be invented).
    """
    import igl
    from skimage import measure

    lower = mesh.bounds[0] - 2 * cell
    counts = np.ceil((mesh.extents + 4 * cell) / cell).astype(int) + 1
    axes = [lower[i] + cell * np.arange(counts[i]) for i in range(3)]
    points = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
    vertices = np.asarray(mesh.vertices, dtype=float)
    faces = np.asarray(mesh.faces, dtype=np.int64)
    winding = igl.fast_winding_number(vertices, faces, points).reshape(counts)
    if not winding.max() > 0.5:
        return None
    verts, tris, _, _ = measure.marching_cubes(winding, 0.5, spacing=(cell, cell, cell))
    surface = trimesh.Trimesh(verts + lower, tris, process=True)
    # Triangles about three cells across keep what the grid resolved, and CoACD stays quick.
    budget = int(min(_REMESH_MAX_FACES, max(500, surface.area / (4 * cell**2))))
    closed = decimate(surface, budget)
    if closed is None:
        return None
    squared, _, _ = igl.point_mesh_squared_distance(
        np.asarray(closed.triangles_center, dtype=float), vertices, faces
    )
    supported = float(closed.area_faces[squared <= (2 * cell) ** 2].sum() / closed.area)
    if supported < _REMESH_SUPPORT:
        raise MeshError(
            "mesh cannot be made watertight without inventing shape: closing its open parts "
            f"would put {100 * (1 - supported):.0f}% of the surface where the input has none"
        )
    return closed
