"""Mesh import primitives: reading, validation, repair, orientation, object frame, mass."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from graspsim.assets import mesh_repair, meshes
from graspsim.errors import MeshError


def test_load_refuses_empty_file(tmp_path):
    path = tmp_path / "empty.obj"
    path.write_bytes(b"")
    with pytest.raises(MeshError, match="empty"):
        meshes.load_mesh(path)


def test_load_refuses_text_that_is_not_a_mesh(tmp_path):
    path = tmp_path / "notes.stl"
    path.write_text("this is a shopping list, not a mesh\n")
    with pytest.raises(MeshError):
        meshes.load_mesh(path)


def test_load_refuses_non_finite_vertices(tmp_path):
    path = tmp_path / "nan.obj"
    path.write_text("v 0 0 0\nv nan 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1 3 4\nf 1 4 2\nf 2 4 3\n")
    with pytest.raises(MeshError, match="NaN or inf"):
        meshes.load_mesh(path)


def test_load_refuses_flat_mesh(tmp_path):
    path = tmp_path / "flat.stl"
    plane = trimesh.Trimesh(
        [[0, 0, 0], [0.1, 0, 0], [0.1, 0.1, 0], [0, 0.1, 0]], [[0, 1, 2], [0, 2, 3]]
    )
    plane.export(path)
    with pytest.raises(MeshError, match="zero volume"):
        meshes.load_mesh(path)


def test_load_refuses_unknown_suffix(tmp_path):
    path = tmp_path / "mesh.xyz"
    path.write_text("1 2 3\n")
    with pytest.raises(MeshError, match="unsupported"):
        meshes.load_mesh(path)


@pytest.mark.parametrize("suffix", [".obj", ".stl", ".ply", ".glb"])
def test_load_reads_every_supported_format(tmp_path, suffix):
    box = trimesh.creation.box([0.04, 0.05, 0.06])
    path = tmp_path / f"box{suffix}"
    box.export(path)
    loaded = meshes.load_mesh(path)
    assert np.allclose(sorted(loaded.extents), [0.04, 0.05, 0.06], atol=1e-6)


def test_repair_closes_missing_faces_and_reports_volume_change():
    box = trimesh.creation.box([0.05, 0.05, 0.05])
    box.update_faces(np.arange(len(box.faces))[2:])  # one side missing
    assert not box.is_watertight
    fixed, report = mesh_repair.make_watertight(box)
    assert fixed.is_watertight and fixed.is_winding_consistent
    assert report.method in ("pymeshfix", "voxel")
    assert fixed.volume == pytest.approx(0.05**3, rel=0.05)
    assert report.volume_change is not None


def test_repair_closes_an_open_tube():
    tube = trimesh.creation.cylinder(0.01, 0.08, sections=24)
    tube.update_faces(np.abs(tube.face_normals[:, 2]) < 0.5)  # drop the caps
    fixed, _ = mesh_repair.make_watertight(tube)
    assert fixed.is_watertight
    assert fixed.volume == pytest.approx(np.pi * 0.01**2 * 0.08, rel=0.1)


def test_repair_keeps_a_clean_mesh_unchanged():
    sphere = trimesh.creation.icosphere(2, 0.03)
    fixed, report = mesh_repair.make_watertight(sphere)
    assert report.method == "none"
    assert report.volume_change == 0


def test_repair_refuses_a_polygon_soup():
    rng = np.random.default_rng(0)
    soup = trimesh.Trimesh(
        rng.uniform(0, 0.1, (60, 3)), np.arange(60).reshape(20, 3), process=False
    )
    with pytest.raises(MeshError, match="watertight"):
        mesh_repair.make_watertight(soup)


@pytest.mark.parametrize(("up", "tall_axis"), [("x", 0), ("y", 1), ("z", 2)])
def test_up_axis_becomes_z(up, tall_axis):
    extents = [0.02, 0.02, 0.02]
    extents[tall_axis] = 0.1
    mesh = meshes.orient_and_scale(trimesh.creation.box(extents), scale=2.0, up=up)
    assert mesh.extents == pytest.approx([0.04, 0.04, 0.2])


def test_size_limits():
    with pytest.raises(MeshError, match="larger than"):
        meshes.check_size(trimesh.creation.box([3.0, 0.1, 0.1]), 0.01, 2.0)
    with pytest.raises(MeshError, match="smaller than"):
        meshes.check_size(trimesh.creation.box([0.005, 0.005, 0.005]), 0.01, 2.0)
    meshes.check_size(trimesh.creation.box([0.1, 0.1, 0.1]), 0.01, 2.0)


def test_object_frame_is_bottom_centre_of_the_bounding_box():
    mesh = trimesh.creation.box([0.1, 0.2, 0.3])
    mesh.apply_translation([1.0, -2.0, 0.5])
    moved, translation = meshes.to_object_frame(mesh)
    assert moved.bounds[0] == pytest.approx([-0.05, -0.1, 0.0])
    assert moved.bounds[1] == pytest.approx([0.05, 0.1, 0.3])
    assert translation == pytest.approx([-1.0, 2.0, -0.35])


def test_mass_is_density_times_true_volume():
    mesh = trimesh.creation.box([0.1, 0.1, 0.1])
    props = meshes.mass_properties(mesh, 1000.0)
    assert props.mass_kg == pytest.approx(1.0)
    # Solid cube: I = m a^2 / 6 about each axis through the centre.
    assert np.diag(props.inertia_kg_m2) == pytest.approx([0.1**2 / 6] * 3)
