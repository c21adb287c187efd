"""Views in a dataset (``generate`` with ``views = K``): the layout, read with plain h5py, and
back-projected object pixels on the object's own mesh, from the file alone."""

from __future__ import annotations

import json
import shutil

import h5py
import numpy as np
import pytest
import trimesh

from graspsim.dataset import open as open_dataset
from graspsim.errors import InputError
from graspsim.generate import RunOptions, job_from_settings, run
from graspsim.views.cameras import project

SETTINGS = {
    "objects": "coke_can", "grasps_per_object": 2, "actions": "lift", "views": 3,
    "image_size": "96x72",
}  # fmt: skip


@pytest.fixture(scope="module")
def made(tmp_path_factory):
    out = tmp_path_factory.mktemp("views") / "data.h5"
    job = job_from_settings(SETTINGS)
    run(job, RunOptions(out=out, workers=1), progress=False)
    return out, job


def test_the_layout_reads_with_plain_h5py(made):
    out, _ = made
    with h5py.File(out, "r") as f:
        group = f["views/0"]
        assert group["rgb"].shape == (3, 72, 96, 3) and group["rgb"].dtype == np.uint8
        assert group["depth"].shape == (3, 72, 96) and group["depth"].dtype == np.float32
        assert group["segmentation"].dtype == np.int16
        assert group["intrinsics"].shape == (3, 3, 3)
        assert group["T_world_camera"].shape == (3, 4, 4)
        assert group["T_world_object"].shape == (4, 4)
        for name in ("rgb", "depth", "segmentation"):
            assert group[name].chunks[0] == 1 and group[name].compression == "gzip"
        ids = json.loads(group["segmentation"].attrs["ids"])
        assert ids["object"] == 1 and ids["table"] == 2
        assert json.loads(group.attrs["cameras"]) == ["head", "shell", "shell"]
        assert json.loads(f.attrs["config"])["job"]["views"]["count"] == 3


def assert_object_pixels_on_the_stored_mesh(path, views: int) -> None:
    """From the file alone (plain h5py and trimesh): object 0's pixels of each of its ``views``
    views, back-projected with the file's intrinsics and extrinsics, lie on its stored mesh
    placed by ``T_world_object`` (median under 1 mm)."""
    with h5py.File(path, "r") as f:
        group = f["views/0"]
        depth, seg = group["depth"][:], group["segmentation"][:]
        K, T_wc, T_wo = (
            group["intrinsics"][:],
            group["T_world_camera"][:],
            group["T_world_object"][:],
        )
        mesh = trimesh.Trimesh(
            f["objects/geometry/0/vertices"][:], f["objects/geometry/0/faces"][:]
        )
    assert len(depth) == views
    mesh.apply_transform(T_wo)
    for k in range(views):
        v, u = np.nonzero((seg[k] == 1) & (depth[k] > 0))
        z = depth[k][v, u]
        camera = np.column_stack(
            [(u - K[k, 0, 2]) * z / K[k, 0, 0], (v - K[k, 1, 2]) * z / K[k, 1, 1], z]
        )
        world = camera @ T_wc[k, :3, :3].T + T_wc[k, :3, 3]
        assert len(world) > 20
        _, distance, _ = trimesh.proximity.closest_point(mesh, world)
        assert np.median(distance) < 1e-3, (k, np.median(distance))


def test_back_projected_object_pixels_lie_on_the_stored_mesh(made):
    out, _ = made
    assert_object_pixels_on_the_stored_mesh(out, 3)


def test_the_reader_gives_point_clouds_and_grasps_in_the_camera_frame(made):
    out, _ = made
    dataset = open_dataset(out)
    assert dataset.has_views and dataset.view_count("coke_can") == 3
    points = dataset.point_cloud("coke_can", 1, frame="object")
    lower, upper = dataset.record("coke_can").mesh.bounds
    assert len(points) > 20
    assert np.all(points >= lower - 2e-3) and np.all(points <= upper + 2e-3)
    view = dataset.view(0, 0)
    assert view["camera"] == "head"
    rows, frames = dataset.grasps_in_camera("coke_can", 0)
    assert len(rows) == len(dataset) and frames.shape == (len(rows), 4, 4)
    # A grasp centre near the object: in front of the camera, inside the image.
    uv = project(frames[:, :3, 3], view["intrinsics"])
    assert np.all(frames[:, 2, 3] > 0.3)
    assert np.all((uv >= 0) & (uv < [96, 72]))
    with pytest.raises(InputError):
        dataset.view(0, 3)
    with pytest.raises(InputError):
        dataset.point_cloud(0, 0, frame="gripper")


def test_a_file_without_views_says_so(made, tmp_path):
    out, _ = made
    bare = tmp_path / "bare.h5"
    shutil.copy(out, bare)
    with h5py.File(bare, "a") as f:
        del f["views"]
    dataset = open_dataset(bare)
    assert not dataset.has_views and dataset.view_count(0) == 0
    with pytest.raises(InputError, match="no views"):
        dataset.point_cloud("coke_can", 0)


def test_a_job_without_views_records_none():
    job = job_from_settings({**SETTINGS, "views": 0})
    assert "views" not in job.to_dict()["job"]  # the manifest of a file made before views


@pytest.mark.parametrize(
    "change, message",
    [
        ({"views": -1}, "views must be"),
        ({"views": "3"}, "views must be an integer"),
        ({"image_size": "0x10"}, "image size"),
        ({"depth_noise": "kinect2"}, "unknown depth noise"),
        ({"view_randomize": "yes"}, "view_randomize"),
    ],
)
def test_bad_view_settings_are_refused(change, message):
    with pytest.raises(InputError, match=message):
        job_from_settings({**SETTINGS, **change})
