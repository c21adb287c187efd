"""Plates have labelled grasps: ``generate`` stages an object its centre gives no grasp at the
table's edge (``--staging auto``, the default), records where each object stood, and every later
step (``replay``, ``trial``, views) rebuilds the same world; a staging that cannot stand is one
``error:`` line and no file."""

from __future__ import annotations

import json

import h5py
import numpy as np
import pytest

import graspsim.dataset as gd
from graspsim.cli import main
from graspsim.scene.staging import NEAR_EDGE_X
from graspsim.views.render import SEGMENT_IDS

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def plates(tmp_path_factory, session_home):
    out = tmp_path_factory.mktemp("staging") / "plates.h5"
    with pytest.MonkeyPatch.context() as patch:
        patch.setenv("GRASPSIM_HOME", str(session_home))
        argv = [
            "generate", "--objects", "plate_side,coke_can", "--grasps-per-object", "16",
            "--actions", "clean,serve", "--seed", "0", "--workers", "2", "--views", "1",
            "--image-size", "160x120", "--out", str(out),
        ]  # fmt: skip
        assert main(argv) == 0
    return out


def test_each_object_records_where_it_stood(plates):
    with h5py.File(plates) as f:
        names = f["objects/name"].asstr()[:].tolist()
        stagings = [json.loads(text) for text in f["objects/staging"].asstr()[:]]
    by_name = dict(zip(names, stagings, strict=True))
    assert by_name["coke_can"] == {"spot": "centre", "overhang_m": None,
                                   "position_m": [0.0, 0.0, 0.75]}  # fmt: skip
    plate = by_name["plate_side"]
    assert plate["spot"] == "edge" and plate["overhang_m"] == pytest.approx(0.06)
    assert plate["position_m"][0] == pytest.approx(NEAR_EDGE_X - 0.06 + 0.1, abs=1e-6)
    dataset = gd.open(plates)
    assert dataset.object_config("plate_side").staging.spot == "edge"
    assert dataset.object_config("coke_can").staging.spot == "centre"


def test_plates_get_valid_clean_and_serve_grasps(plates):
    dataset = gd.open(plates)
    plate = dataset.object_index == dataset.object_names.index("plate_side")
    assert plate.sum() == 16  # the sampler found every grasp asked for at the edge
    # Measured: 12 of 16 clean, 5 of 16 serve (the rest dropped or dragged on release).
    assert dataset.labels["clean"][plate].sum() >= 4
    assert dataset.labels["serve"][plate].sum() >= 1


def test_the_view_shows_the_plate_where_its_labels_were_made(plates):
    dataset = gd.open(plates)
    view = dataset.view("plate_side", 0)
    assert view["T_world_object"][0, 3] == pytest.approx(NEAR_EDGE_X - 0.06 + 0.1, abs=2e-3)
    assert (view["segmentation"] == SEGMENT_IDS["object"]).sum() > 100  # the head camera sees it


def test_replay_and_trial_rebuild_the_edge(plates, capsys):
    dataset = gd.open(plates)
    plate = np.flatnonzero(dataset.object_index == dataset.object_names.index("plate_side"))
    valid = [i for i in plate if dataset.labels["clean"][i]]
    index = int(valid[0])
    capsys.readouterr()
    assert main(["replay", str(plates), "--index", str(index), "--action", "clean", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["match"] is True
    pose = [str(v) for v in dataset.poses[index]]
    assert main(["trial", "plate_side", "--pose", *pose, "--action", "clean", "--json"]) == 0
    result = json.loads(capsys.readouterr().out)
    assert result["staging"]["spot"] == "edge"
    assert result["results"]["clean"]["valid"] is True  # the same world: the same label
    assert main(["trial", "plate_side", "--pose", *pose, "--staging", "centre", "--json"]) == 0
    centre = json.loads(capsys.readouterr().out)  # at the centre that pose is in the table
    assert centre["results"]["lift"]["reason"] == "collision"


def test_an_overhang_that_tips_it_off_is_refused_and_writes_nothing(tmp_path, capsys):
    out = tmp_path / "bad.h5"
    argv = ["generate", "--objects", "plate_side", "--grasps-per-object", "2", "--actions",
            "clean", "--staging", "edge", "--overhang", "0.095", "--workers", "1",
            "--out", str(out)]  # fmt: skip
    capsys.readouterr()
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error: ") and "--overhang below" in err[0]
    assert not out.exists()
