"""``graspsim label MODEL --observation view.npz``: F from one depth view of an object it never
saw (issue 13's done-when), and the refusals of a bad view or a model that cannot read one.

A small dataset with noisy views (a can, a mug and a bowl, 16 grasps each, a quarter of them
uniform; lift and clean) trains an ``observed`` model; ``graspsim observe`` takes one noisy head
view of a fourth object (the slim can, never in the data); the vote's picks on it are labelled
by physics with the true can."""

from __future__ import annotations

import json

import numpy as np
import pytest

from graspsim.cli import main
from graspsim.frames import pose7_to_matrix
from graspsim.generate import RunOptions, job_from_settings, run

SETTINGS = {
    "objects": "coke_can,mug_classic,bowl_small", "grasps_per_object": 16,
    "sampler": "mixed", "actions": "lift,clean", "views": 3, "image_size": "320x240",
    "depth_noise": "default",
}  # fmt: skip


@pytest.fixture(scope="module")
def trained(tmp_path_factory):
    folder = tmp_path_factory.mktemp("observed")
    data = folder / "data.h5"
    run(job_from_settings(SETTINGS), RunOptions(out=data, workers=1), progress=False)
    model = folder / "model"
    assert main(["train", str(data), "--out", str(model), "--features", "observed"]) == 0
    view = folder / "can_slim.npz"
    assert main(["observe", "can_slim", "--depth-noise", "default", "-o", str(view)]) == 0
    return folder, data, model, view


def test_physics_confirms_most_picks_on_a_view_of_an_unseen_object(trained, capsys):
    folder, _, model, view = trained
    capsys.readouterr()
    code = main([
        "label", str(model), "--observation", str(view), "--action", "clean", "-n", "100",
        "--top", "6", "--verify", "--object", "can_slim", "--json",
        "--plot", str(folder / "picks.png"),
    ])  # fmt: skip
    assert code == 0
    result = json.loads(capsys.readouterr().out)
    assert (folder / "picks.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert result["object"] == "can_slim" and result["gripper"] == "tiago"
    assert result["verified"]["checked"] == 6
    assert result["verified"]["confirmed"] >= 4, result["grasps"]
    arrays = np.load(view)
    T_camera_world = np.linalg.inv(arrays["T_world_camera"])
    for grasp in result["grasps"]:
        assert set(grasp) >= {"pose_world", "pose_camera", "score", "votes", "physics"}
        in_camera = T_camera_world @ pose7_to_matrix(np.array(grasp["pose_world"]))
        assert np.allclose(in_camera, pose7_to_matrix(np.array(grasp["pose_camera"])), atol=1e-5)
    scores = [g["score"] for g in result["grasps"]]
    assert scores == sorted(scores, reverse=True)


def test_the_observed_rows_come_from_the_views_alone(trained):
    from graspsim import dataset
    from graspsim.learn.features import get_schema
    from graspsim.learn.table import LabelledTable

    _, data, _, _ = trained
    table = LabelledTable.from_dataset_views(dataset.open(data))
    columns = get_schema("observed").columns
    assert not {"x", "mass_kg", "opening_dist_m", "object"} & set(columns)
    rows = table.rows
    assert set(rows["view"]) == {0, 1, 2} and set(rows["camera"]) == {"head", "shell"}
    assert (rows["closing_points"] >= 3).all()
    assert rows.groupby(["grasp", "action"])["view"].nunique().max() > 1  # a grasp, many views


def error_line(capsys) -> str:
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error: "), err
    return err[0]


def test_a_view_with_an_empty_mask_is_refused(trained, capsys):
    folder, _, model, view = trained
    arrays = dict(np.load(view))
    arrays["segmentation"] = np.zeros_like(arrays["segmentation"])
    empty = folder / "empty.npz"
    np.savez(empty, **arrays)
    capsys.readouterr()
    assert main(["label", str(model), "--observation", str(empty), "--action", "lift"]) == 2
    assert "mask is empty" in error_line(capsys)


def test_a_model_without_observed_features_is_refused(trained, capsys):
    folder, data, _, view = trained
    geometric = folder / "geometric"
    assert main(["train", str(data), "--out", str(geometric), "--features", "paper"]) == 0
    capsys.readouterr()
    assert main(["label", str(geometric), "--observation", str(view), "--action", "lift"]) == 2
    assert "--features observed" in error_line(capsys)


def test_an_observed_model_needs_a_view_and_verify_needs_the_true_object(trained, capsys):
    _, _, model, view = trained
    capsys.readouterr()
    assert main(["label", str(model), "--object", "can_slim", "--action", "lift"]) == 2
    assert "--observation" in error_line(capsys)
    assert main(["label", str(model), "--observation", str(view), "--action", "lift",
                 "--verify"]) == 2  # fmt: skip
    assert "--object" in error_line(capsys)
    assert main(["label", str(model), "--observation", str(view), "--action", "lift", "--verify",
                 "--object", "coke_can"]) == 2  # fmt: skip
    assert "the view is of 'can_slim'" in error_line(capsys)


def test_another_hand_gets_its_own_candidates_on_the_view(trained, capsys):
    """The model saw TIAGo's hand only: the Franka hand is warned about, and its candidates
    fit its 80 mm stroke; poses are returned in both frames."""
    _, _, model, view = trained
    capsys.readouterr()
    code = main([
        "label", str(model), "--observation", str(view), "--action", "lift", "-n", "40",
        "--top", "3", "--gripper", "panda", "--json",
    ])  # fmt: skip
    captured = capsys.readouterr()
    assert code == 0
    assert "never saw the 'panda' gripper" in captured.err
    result = json.loads(captured.out)
    assert result["gripper"] == "panda" and result["verified"] is None
    assert 0 < len(result["grasps"]) <= 3 and result["sampled"] == 40
    assert main(["label", str(model), "--observation", str(view), "--action", "lift",
                 "--gripper", "panda", "--strict"]) == 2  # fmt: skip
