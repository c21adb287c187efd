"""Each object's stored watertight mesh, written once as ``meshes/<object>.obj`` beside the
grasps (object frame, metres: both formats' ``scale`` is 1.0)."""

from __future__ import annotations

from pathlib import Path

from graspsim.dataset.objects import StoredObject

MESH_FOLDER = "meshes"


def write_mesh(root: Path, stored: StoredObject, stem: str) -> str:
    """Write the object's mesh (vertices and faces as stored, in order) as
    ``meshes/<stem>.obj`` under ``root``; return that path relative to ``root`` (ACRONYM's mesh
    root, GraspGen's object root)."""
    import trimesh

    relative = f"{MESH_FOLDER}/{stem}.obj"
    target = root / relative
    target.parent.mkdir(parents=True, exist_ok=True)
    mesh = trimesh.Trimesh(stored.vertices, stored.faces, process=False)
    target.write_text(trimesh.exchange.obj.export_obj(mesh, include_normals=False, digits=10))
    return relative
