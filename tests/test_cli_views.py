"""``generate --views K`` from the command line, ``inspect``'s views, and ``graspsim views``: the
contact sheet's size and where its gripper outlines land, and bad input refused."""

from __future__ import annotations

import json
import shutil

import h5py
import numpy as np
import pytest
from scipy import ndimage
from test_views_dataset import assert_object_pixels_on_the_stored_mesh

from graspsim.cli import main
from graspsim.dataset import open as open_dataset
from graspsim.dataset.sheet import (
    choose_grasps,
    gripper_outline,
    pad_inner_faces,
    sheet_size_px,
    to_pixels,
)

SIZE = (160, 120)
JOB = [
    "generate", "--objects", "coke_can", "--grasps-per-object", "4", "--actions", "lift,pour",
    "--views", "2", "--image-size", "160x120", "--workers", "1",
]  # fmt: skip


@pytest.fixture(scope="module")
def made(tmp_path_factory):
    out = tmp_path_factory.mktemp("cli_views") / "data.h5"
    assert main([*JOB, "--out", str(out)]) == 0
    return out


def _exit_code(argv):
    """main's exit code, argparse's usage errors (SystemExit) included."""
    try:
        return main(argv)
    except SystemExit as exc:
        return exc.code


def _one_error_line(capfd, message):
    err = capfd.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and err.startswith("error: ") and message in err, err


def test_generate_views_from_the_cli_lie_on_the_object_mesh(made):
    with h5py.File(made, "r") as f:
        assert f["views/0/depth"].shape == (2, SIZE[1], SIZE[0])
    assert_object_pixels_on_the_stored_mesh(made, 2)


def test_inspect_reports_the_views(made, capsys):
    assert main(["inspect", str(made), "--json"]) == 0
    views = json.loads(capsys.readouterr().out)["views"]
    assert views == {
        "count": {"coke_can": 2}, "image_size": [160, 120], "depth_noise": "none",
        "props": True, "randomize": False,
    }  # fmt: skip
    assert main(["inspect", str(made)]) == 0
    assert "views: 2 of each object, 160x120, depth noise none" in capsys.readouterr().out


def test_the_view_flags_reach_the_job(monkeypatch, tmp_path):
    import graspsim.generate

    seen = {}

    def fake_run(job, options):
        seen["views"] = job.views
        raise SystemExit(0)

    monkeypatch.setattr(graspsim.generate, "run", fake_run)
    argv = ["generate", "--objects", "coke_can", "--views", "3", "--image-size", "64x48",
            "--depth-noise", "default", "--no-view-props", "--view-randomize",
            "--out", str(tmp_path / "x.h5")]  # fmt: skip
    with pytest.raises(SystemExit):
        main(argv)
    views = seen["views"]
    assert (views.count, views.image_size, views.depth_noise) == (3, (64, 48), "default")
    assert views.props is False and views.randomize is True
    with pytest.raises(SystemExit):
        main(["generate", "--objects", "coke_can", "--out", str(tmp_path / "y.h5")])
    assert seen["views"].count == 0 and seen["views"].props is True


@pytest.mark.parametrize(
    "argv, message",
    [
        (["--views", "-1"], "views must be"),
        (["--views", "two"], "--views"),
        (["--views", "2", "--image-size", "0x10"], "image size"),
        (["--views", "2", "--image-size", "640"], "image size"),
        (["--views", "2", "--depth-noise", "kinect2"], "unknown depth noise"),
    ],
)
def test_bad_view_flags_are_one_line_exit_2_and_write_nothing(tmp_path, capfd, argv, message):
    out = tmp_path / "data.h5"
    assert _exit_code(["generate", "--objects", "coke_can", *argv, "--out", str(out)]) == 2
    _one_error_line(capfd, message)
    assert not list(tmp_path.iterdir())


def test_the_sheet_is_a_png_of_the_expected_size(made, tmp_path, capsys):
    from matplotlib.image import imread

    out = tmp_path / "sheet.png"
    argv = ["views", str(made), "--object", "coke_can", "--action", "lift", "--dpi", "60"]
    assert main([*argv, "-o", str(out)]) == 0
    assert "wrote" in capsys.readouterr().out
    assert sorted(p.name for p in tmp_path.iterdir()) == ["sheet.png"]  # no temporary left
    image = imread(out)
    width, height = sheet_size_px(2, SIZE, 60)
    assert image.shape[:2] == (height, width)
    # Three views make a taller sheet of the same width.
    assert sheet_size_px(3, SIZE, 60)[0] == width and sheet_size_px(3, SIZE, 60)[1] > height
    # The drawn outlines are green and red lines on the RGB: some strongly green pixels exist.
    rgb = image[..., :3]
    green = (rgb[..., 1] > 0.75) & (rgb[..., 0] < 0.35) & (rgb[..., 2] < 0.35)
    assert green.sum() > 10


def _nearest_px(frame, faces, view, distance_px):
    """Per pad, its inner face's closest approach to the object's mask in pixels (inf: off
    the image)."""
    found = []
    for pixels in to_pixels(list(faces), frame, view["intrinsics"]):
        u, v = np.round(pixels).astype(int).T
        inside = (u >= 0) & (u < SIZE[0]) & (v >= 0) & (v < SIZE[1])
        found.append(distance_px[v[inside], u[inside]].min() if inside.any() else np.inf)
    return np.array(found)


def test_the_pads_of_a_drawn_grasp_land_on_the_object_in_the_image(made):
    """The outline's pads close on the object: each pad's inner face, projected, crosses (or
    passes within a few pixels of) the object's segmentation mask; the same grasp moved 20 cm
    sideways does not."""
    dataset = open_dataset(made)
    rows = np.flatnonzero(dataset.object_index == 0)
    valid, _ = choose_grasps(dataset, rows, "lift", 3)
    assert valid
    spec = dataset.gripper(0)
    checked = 0
    for k in range(2):
        view = dataset.view(0, k)
        distance_px = ndimage.distance_transform_edt(view["segmentation"] != 1)
        all_rows, frames = dataset.grasps_in_camera(0, k)

        for row in valid:
            frame = frames[list(all_rows).index(row)]
            width = float(dataset.width_m[row])
            assert to_pixels(gripper_outline(spec, width), frame, view["intrinsics"]) is not None
            faces = pad_inner_faces(spec, width)
            assert np.all(_nearest_px(frame, faces, view, distance_px) <= 2), (
                k,
                row,
                _nearest_px(frame, faces, view, distance_px),
            )
            moved = frame.copy()
            moved[0, 3] += 0.2  # 20 cm along the camera's x
            assert np.all(_nearest_px(moved, faces, view, distance_px) > 2), (
                k,
                row,
                _nearest_px(moved, faces, view, distance_px),
            )
            checked += 1
    assert checked >= 2


def test_the_best_grasps_are_ranked_by_slip(made):
    dataset = open_dataset(made)
    rows = np.flatnonzero(dataset.object_index == 0)
    valid, invalid = choose_grasps(dataset, rows, "lift", 10)
    assert set(valid) | set(invalid) == set(rows.tolist())
    slip = dataset.metrics["lift"]["slip_m"]
    assert list(slip[valid]) == sorted(slip[valid])
    assert choose_grasps(dataset, rows, "lift", 1)[0] == valid[:1]


def test_bad_sheet_input_is_one_line_exit_2(made, tmp_path, capfd):
    out = tmp_path / "sheet.png"
    bare = tmp_path / "bare.h5"
    shutil.copy(made, bare)
    with h5py.File(bare, "a") as f:
        del f["views"]
    before = sorted(p.name for p in tmp_path.iterdir())
    cases = [
        (["views", str(bare), "--object", "coke_can"], "made without views (generate --views K)"),
        (["views", str(made), "--object", "mug_classic"], "'mug_classic' is not in"),
        (["views", str(made), "--object", "coke_can", "--action", "stack"], "action 'stack'"),
        (["views", str(made), "--object", "coke_can", "--top", "-1"], "--top"),
        (["views", str(tmp_path / "none.h5"), "--object", "coke_can"], "none.h5"),
    ]  # fmt: skip
    for argv, message in cases:
        assert _exit_code([*argv, "-o", str(out)]) == 2
        _one_error_line(capfd, message)
    assert main(["views", str(made), "--object", "coke_can", "-o", str(tmp_path / "no/s.png")]) == 2
    _one_error_line(capfd, "cannot write")
    assert main(["views", str(made), "--object", "coke_can", "-o", str(tmp_path)]) == 2
    _one_error_line(capfd, "is a folder")
    assert sorted(p.name for p in tmp_path.iterdir()) == before


def test_view_randomize_changes_the_rgb_alone(tmp_path):
    arrays = {}
    for flag in ([], ["--view-randomize"]):
        out = tmp_path / f"r{len(flag)}.h5"
        argv = ["generate", "--objects", "coke_can", "--grasps-per-object", "1", "--actions",
                "lift", "--views", "1", "--image-size", "48x36", "--workers", "1"]  # fmt: skip
        assert main([*argv, *flag, "--out", str(out)]) == 0
        with h5py.File(out, "r") as f:
            arrays[len(flag)] = {k: f[f"views/0/{k}"][:] for k in ("rgb", "depth", "segmentation")}
    np.testing.assert_array_equal(arrays[0]["depth"], arrays[1]["depth"])
    np.testing.assert_array_equal(arrays[0]["segmentation"], arrays[1]["segmentation"])
    assert np.abs(arrays[0]["rgb"].astype(int) - arrays[1]["rgb"].astype(int)).mean() > 1.0
