"""``graspsim observe``: one view written as an npz, and bad input refused before any work."""

from __future__ import annotations

import json

import numpy as np
import pytest
import trimesh

from graspsim.assets.objects import get_object
from graspsim.cli import main
from graspsim.views.cloud import segment_ids, view_point_cloud
from graspsim.views.observe import load_view

KEYS = {
    "rgb", "depth", "segmentation", "segmentation_ids", "intrinsics", "T_world_camera",
    "T_world_object", "table_height_m", "meta",
}  # fmt: skip


def test_observe_writes_a_view_whose_object_pixels_lie_on_the_mesh(tmp_path, capsys):
    out = tmp_path / "view.npz"
    argv = ["observe", "coke_can", "--camera", "shell", "--seed", "3", "--image-size", "96x72"]
    assert main([*argv, "-o", str(out)]) == 0
    assert "wrote" in capsys.readouterr().out
    assert sorted(p.name for p in tmp_path.iterdir()) == ["view.npz"]  # no temp file left
    view = load_view(out)
    assert set(view) == KEYS
    assert view["rgb"].shape == (72, 96, 3) and view["rgb"].dtype == np.uint8
    assert view["depth"].shape == (72, 96) and view["depth"].dtype == np.float32
    assert view["segmentation"].dtype == np.int16
    assert view["intrinsics"].shape == (3, 3) and view["T_world_camera"].shape == (4, 4)
    assert float(view["table_height_m"]) == pytest.approx(0.75)
    ids = segment_ids(view)
    assert ids["object"] == 1 and ids["table"] == 2 and ids["background"] == 0
    meta = json.loads(view["meta"].item())
    assert meta["camera"] == "shell" and meta["seed"] == 3 and meta["image_size"] == [96, 72]
    points = view_point_cloud(view, frame="object", segment="object")
    assert len(points) > 10
    _, distance, _ = trimesh.proximity.closest_point(get_object("coke_can").mesh, points)
    assert np.median(distance) < 1e-3
    # The same seed gives the same view.
    again = tmp_path / "again.npz"
    assert main([*argv, "-o", str(again)]) == 0
    np.testing.assert_array_equal(load_view(again)["T_world_camera"], view["T_world_camera"])


def test_observe_with_depth_noise_and_without_props(tmp_path):
    out = tmp_path / "noisy.npz"
    argv = ["observe", "coke_can", "--depth-noise", "default", "--no-props"]
    assert main([*argv, "--image-size", "128x96", "-o", str(out)]) == 0
    view = load_view(out)
    assert not {4, 5} & set(np.unique(view["segmentation"]).tolist())
    points = view_point_cloud(view, frame="world", segment="object")
    # Noise of a few millimetres at 0.8 m, not centimetres.
    mesh = get_object("coke_can").mesh.copy()
    mesh.apply_transform(view["T_world_object"])
    _, distance, _ = trimesh.proximity.closest_point(mesh, points)
    assert 0.3e-3 < np.median(distance) < 5e-3


@pytest.mark.parametrize(
    "argv, message",
    [
        (["coke_can", "--image-size", "0x10"], "image size"),
        (["coke_can", "--image-size", "640"], "image size"),
        (["no_such_object"], "unknown object"),
        (["coke_can", "--camera", "eye"], "unknown camera"),
        (["coke_can", "--depth-noise", "kinect2"], "unknown depth noise"),
        (["coke_can", "--seed", "-1"], "--seed"),
    ],
)
def test_bad_input_is_one_line_exit_2_and_writes_nothing(tmp_path, capfd, argv, message):
    out = tmp_path / "view.npz"
    assert main(["observe", *argv, "-o", str(out)]) == 2
    err = capfd.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and err.startswith("error: ") and message in err, err
    assert not list(tmp_path.iterdir())


def test_an_unwritable_output_is_one_line(tmp_path, capfd):
    blocker = tmp_path / "file"
    blocker.write_text("")
    argv = ["observe", "coke_can", "--image-size", "32x24", "-o", str(blocker / "view.npz")]
    assert main(argv) == 2
    err = capfd.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and err.startswith("error: cannot write"), err


def test_output_is_required(capfd):
    with pytest.raises(SystemExit) as raised:
        main(["observe", "coke_can"])
    assert raised.value.code == 2
