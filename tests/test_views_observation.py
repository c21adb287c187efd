"""One depth view checked at the boundary (graspsim.views.observation): its cloud lies on the
object, its normals face out, and each kind of bad view is refused with what is wrong."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from graspsim.assets.objects import get_object
from graspsim.errors import InputError
from graspsim.views.cloud import estimate_normals, voxel_downsample
from graspsim.views.observation import VOXEL_M, Observation, load_observation
from graspsim.views.observe import observe, save_view


@pytest.fixture(scope="module")
def view():
    return observe(get_object("mug_classic"), camera="head", seed=0, depth_noise="default")


def test_the_cloud_lies_on_the_object_and_its_normals_face_out(view):
    record = get_object("mug_classic")
    observation = Observation.from_arrays(view)
    assert observation.object_name == "mug_classic"
    mesh = record.mesh.copy()
    mesh.apply_transform(view["T_world_object"])
    _, distance, faces = trimesh.proximity.closest_point(mesh, observation.points_world)
    # The default noise is about 1.5 mm at this range; the cloud is averaged over 3 mm cubes.
    assert np.median(distance) < 0.002 and np.percentile(distance, 95) < 0.006
    facing = np.einsum("ij,ij->i", observation.normals_world, mesh.face_normals[faces])
    assert np.median(facing) > 0.9
    to_camera = observation.camera_position_world - observation.points_world
    assert np.all(np.einsum("ij,ij->i", observation.normals_world, to_camera) >= 0)


def test_voxels_make_a_near_and_a_far_cloud_alike():
    rng = np.random.default_rng(0)
    plane = np.column_stack([rng.uniform(0, 0.1, (40000, 2)), np.zeros(40000)])
    dense, sparse = voxel_downsample(plane, VOXEL_M), voxel_downsample(plane[:8000], VOXEL_M)
    assert abs(len(dense) - len(sparse)) < 0.1 * len(dense)
    normals = estimate_normals(dense, np.array([0.05, 0.05, 1.0]))
    assert np.all(normals[:, 2] > 0.99)


def broken(view, **changes):
    arrays = dict(view)
    for key, value in changes.items():
        if value is None:
            arrays.pop(key)
        else:
            arrays[key] = value
    return arrays


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"segmentation": "empty"}, "mask is empty"),
        ({"depth": "zeros"}, "zero or NaN everywhere"),
        ({"depth": "nans"}, "zero or NaN everywhere"),
        ({"intrinsics": "off image"}, "do not match the image"),
        ({"table_height_m": np.float64(0.55)}, "no table below the object"),
        ({"table_height_m": np.float64(0.85)}, "under the table plane"),
        ({"T_world_camera": "sheared"}, "not a rigid transform"),
        ({"intrinsics": None}, "lacks intrinsics"),
    ],
)
def test_a_bad_view_is_refused_saying_why(view, change, message):
    ((key, value),) = change.items()
    if value == "empty":
        value = np.zeros_like(view["segmentation"])
    elif value == "zeros":
        value = np.zeros_like(view["depth"])
    elif value == "nans":
        value = np.full_like(view["depth"], np.nan)
    elif value == "off image":
        value = view["intrinsics"].copy()
        value[0, 2] = 2.5 * view["depth"].shape[1]
    elif value == "sheared":
        value = view["T_world_camera"].copy()
        value[:3, 0] *= 1.5
    with pytest.raises(InputError, match=message):
        Observation.from_arrays(broken(view, **{key: value}))


def test_a_mask_stands_for_the_segmentation_and_a_file_round_trips(view, tmp_path):
    ids_object = 1
    arrays = broken(view, segmentation=None, segmentation_ids=None, meta=None)
    arrays["mask"] = view["segmentation"] == ids_object
    path = save_view(tmp_path / "masked.npz", arrays)
    observation = load_observation(path)
    reference = Observation.from_arrays(view)
    assert observation.object_name is None
    assert np.allclose(observation.points_world, reference.points_world)


def test_a_file_that_is_no_npz_is_refused(tmp_path):
    bad = tmp_path / "view.npz"
    bad.write_text("not a zip")
    with pytest.raises(InputError, match="not a readable npz"):
        load_observation(bad)
    with pytest.raises(InputError, match="no observation file"):
        load_observation(tmp_path / "missing.npz")
