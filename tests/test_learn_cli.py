"""``graspsim train``, ``evaluate`` and ``label`` end to end, on a tiny physics-labelled dataset."""

from __future__ import annotations

import json

import pytest

from graspsim.cli import main

pytestmark = pytest.mark.slow


def _run(capsys, argv) -> dict:
    assert main(argv) == 0, capsys.readouterr().err
    return json.loads(capsys.readouterr().out)


def _refused(capfd, argv, match):
    capfd.readouterr()
    assert main(argv) == 2
    err = capfd.readouterr().err.strip().splitlines()
    assert err and err[-1].startswith("error: ") and match in err[-1], err


@pytest.fixture(scope="module")
def data(tmp_path_factory):
    """8 grasps (a quarter uniform) of each of three objects, labelled for lift and pour."""
    out = tmp_path_factory.mktemp("learn_cli") / "data.h5"
    argv = [
        "generate", "--objects", "coke_can,mug_classic,glass_tumbler", "--grasps-per-object",
        "8", "--sampler", "mixed", "--actions", "lift,pour", "--seed", "0", "--workers", "2",
        "--out", str(out),
    ]  # fmt: skip
    assert main(argv) == 0
    return out


@pytest.fixture(scope="module")
def models(data, tmp_path_factory):
    """A paper model and a geometric model of the dataset, each from `graspsim train`."""
    folder = tmp_path_factory.mktemp("learn_models")
    import contextlib
    import io

    results = {}
    for features in ("paper", "geometric"):
        stdout = io.StringIO()
        with contextlib.redirect_stdout(stdout):
            argv = ["train", str(data), "--out", str(folder / features), "--features", features]
            assert main([*argv, "--json"]) == 0
        results[features] = json.loads(stdout.getvalue())
    return folder, results


def test_train_json(models):
    folder, results = models
    for features, result in results.items():
        assert result["features"] == features and result["split"] == "random"
        assert len(result["models"]) == 9 and "GradientBoostingClassifier" in result["models"]
        assert len(result["selected"]) == 3
        assert isinstance(result["vote"]["accuracy"], float)
        assert set(result["vote"]["per_action"]) <= {"lift", "pour"}
        assert (folder / features / "model.skops").is_file()
        card = json.loads((folder / features / "card.json").read_text())
        assert card["features"]["id"] == features and card["selected"] == result["selected"]


def test_an_existing_model_dir_needs_overwrite(models, data, capfd):
    folder, _ = models
    before = (folder / "paper" / "card.json").read_text()
    _refused(capfd, ["train", str(data), "--out", str(folder / "paper")], "--overwrite")
    assert (folder / "paper" / "card.json").read_text() == before


def test_validation_folds_are_checked_before_training(data, capfd, tmp_path):
    out = tmp_path / "m"
    argv = ["train", str(data), "--out", str(out), "--split", "object"]
    with pytest.raises(SystemExit) as exit_:  # argparse refuses it, one line, exit 2
        main([*argv, "--validation-folds", "0"])
    assert exit_.value.code == 2 and "must be at least 1" in capfd.readouterr().err
    _refused(capfd, [*argv, "--validation-folds", "99"], "99 validation folds need 99 training")
    assert not out.exists()


def test_evaluate_json_and_plots(models, data, capsys, tmp_path):
    folder, _ = models
    result = _run(
        capsys, ["evaluate", str(folder / "paper"), str(data), "--plots", str(tmp_path), "--json"]
    )
    assert result["training_data"] is True and result["features"] == "paper"
    assert len(result["models"]) == 9 and "soft_vote" in result
    for name in ("accuracy.png", "confusion.png"):
        assert (tmp_path / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_label_an_unseen_object_and_verify_with_physics(models, capsys):
    folder, _ = models
    argv = ["label", str(folder / "geometric"), "--object", "cup_small", "--action", "lift",
            "-n", "30", "--top", "2", "--verify", "--json"]  # fmt: skip
    result = _run(capsys, argv)
    assert result["object"] == "cup_small" and result["action"] == "lift"
    # A small cup has lift grasps and the vote passes some of the 30: the best 2 come back.
    assert result["sampled"] > 0 and result["feasible"] >= 2, result
    assert len(result["grasps"]) == 2
    scores = [g["score"] for g in result["grasps"]]
    assert scores == sorted(scores, reverse=True) and all(0 <= s <= 1 for s in scores)
    assert all(len(g["pose"]) == 7 and g["votes"] >= 2 for g in result["grasps"])
    verified = result["verified"]
    assert verified["checked"] == len(result["grasps"]) > 0  # physics ran on each of them
    assert 0 <= verified["confirmed"] <= verified["checked"]
    assert verified["confirmed"] == sum(g["physics"]["valid"] for g in result["grasps"])


def test_label_offers_no_pour_of_an_object_without_a_mouth(models, capsys):
    folder, _ = models
    argv = ["label", str(folder / "geometric"), "--object", "plate_side", "--action", "pour",
            "-n", "10", "--verify"]  # fmt: skip
    assert main(argv) == 0
    out = capsys.readouterr().out
    assert "physics labels every grasp no_opening, none is offered" in out, out


def test_label_refusals(models, capfd):
    folder, _ = models
    paper, geometric = str(folder / "paper"), str(folder / "geometric")
    _refused(capfd, ["label", paper, "--object", "cup_small", "--action", "lift"],
             "--features geometric")  # fmt: skip
    _refused(capfd, ["label", geometric, "--object", "no_such_cup", "--action", "lift"],
             "unknown object")  # fmt: skip
    _refused(capfd, ["label", geometric, "--object", "cup_small", "--action", "juggle"],
             "unknown action")  # fmt: skip
    _refused(capfd, ["label", geometric, "--object", "cup_small", "--action", "serve"],
             "not trained for 'serve'")  # fmt: skip


def test_unreadable_models_and_data(models, data, capfd, tmp_path):
    folder, _ = models
    _refused(capfd, ["evaluate", str(tmp_path), str(data)], "not a model directory")
    (tmp_path / "data.h5").write_bytes(b"not hdf5 at all")
    _refused(capfd, ["evaluate", str(folder / "paper"), str(tmp_path / "data.h5")], "HDF5")
    _refused(capfd, ["train", str(tmp_path / "none.h5"), "--out", str(tmp_path / "m")], "no such")


def test_a_dataset_without_two_classes_is_reported(capfd, tmp_path):
    # Every grasp 25 cm beside the object closes on nothing: lift and pour are all invalid.
    far = {"coke_can": [[0.25, 0, 0.06, 0.5, 0.5, 0.5, 0.5], [-0.25, 0, 0.06, 0.5, 0.5, 0.5, 0.5]]}
    (tmp_path / "far.json").write_text(json.dumps(far))
    argv = ["generate", "--grasps", str(tmp_path / "far.json"), "--actions", "lift,pour",
            "--workers", "1", "--out", str(tmp_path / "far.h5")]  # fmt: skip
    assert main(argv) == 0
    _refused(capfd, ["train", str(tmp_path / "far.h5"), "--out", str(tmp_path / "m")],
             "lift: 0 of 2 valid; pour: 0 of 2 valid")  # fmt: skip
    assert not (tmp_path / "m").exists()


def test_bench_learning_section(capsys):
    figures = _run(capsys, ["bench", "--section", "learning", "--trials", "1", "--json"])
    assert figures["vote_rows"] == 100_000
    for key in ("vote_seconds", "vote_rows_per_s", "vote_soft_seconds", "vote_models_seconds",
                "vote_overhead_ratio", "vote_feature_grasps_per_s"):  # fmt: skip
        assert figures[key] > 0, key


# ------------------------------------------------------------------------------------ hands


@pytest.fixture(scope="module")
def two_hand_data(tmp_path_factory):
    """6 grasps (a quarter uniform) of two objects by TIAGo's hand and by the panda, labelled
    with physics for lift and pour: the smallest file both classes reach in every part of."""
    out = tmp_path_factory.mktemp("learn_hands") / "hands.h5"
    argv = [
        "generate", "--objects", "coke_can,mug_classic", "--grasps-per-object", "6",
        "--sampler", "mixed", "--actions", "lift,pour", "--gripper", "tiago,panda", "--seed",
        "0", "--workers", "2", "--out", str(out),
    ]  # fmt: skip
    assert main(argv) == 0
    return out


@pytest.fixture(scope="module")
def held_out_panda(two_hand_data, tmp_path_factory):
    """`train --split gripper --hold-out panda`: the model and its JSON report."""
    import contextlib
    import io

    folder = tmp_path_factory.mktemp("hand_model") / "model"
    stdout = io.StringIO()
    argv = ["train", str(two_hand_data), "--out", str(folder), "--features", "geometric",
            "--split", "gripper", "--hold-out", "panda", "--json"]  # fmt: skip
    with contextlib.redirect_stdout(stdout):
        assert main(argv) == 0
    return folder, json.loads(stdout.getvalue())


def test_train_holds_the_panda_out_and_the_card_lists_the_hands(held_out_panda, two_hand_data):
    import graspsim.dataset as gd
    from graspsim.assets.grippers import TIAGO

    folder, result = held_out_panda
    ds = gd.open(two_hand_data)
    panda_grasps = int((ds.gripper_index == ds.gripper_names.index("panda")).sum())
    card = json.loads((folder / "card.json").read_text())
    assert card["split"]["kind"] == "gripper" and card["split"]["test_grippers"] == ["panda"]
    assert card["split"]["fit_grippers"] == card["split"]["validation_grippers"] == ["tiago"]
    # The test part is every row of the panda's grasps, and nothing else.
    actions = len(card["actions"])
    assert card["split"]["rows"]["test"] == result["vote"]["rows"] == panda_grasps * actions
    assert result["grippers"] == {"trained": ["tiago"], "test": ["panda"]}
    assert card["dataset"]["grippers"] == ["tiago", "panda"]
    (hand,) = card["grippers"]  # what the model learnt from: TIAGo's, with its figures
    assert hand["name"] == "tiago" and hand["max_opening_m"] == TIAGO.max_opening_m
    assert hand["finger_force_n"] == TIAGO.finger_force_n
    assert hand["pad_size_m"] == list(TIAGO.pad_size_m) and hand["finger_length_m"] > 0.05
    assert hand["grasps"] == len(ds) - panda_grasps


def test_label_warns_of_a_hand_the_model_never_saw_and_strict_refuses(held_out_panda, capfd):
    folder, _ = held_out_panda
    argv = ["label", str(folder), "--object", "coke_can", "--action", "lift", "-n", "8",
            "--top", "1", "--json"]  # fmt: skip
    capfd.readouterr()
    assert main([*argv, "--gripper", "panda"]) == 0
    out, err = capfd.readouterr()
    assert json.loads(out)["gripper"] == "panda"
    lines = [line for line in err.splitlines() if line.startswith(("warning", "error"))]
    assert len(lines) == 1 and lines[0].startswith("warning: ") and "'panda'" in lines[0], err
    assert "trained on tiago" in lines[0]
    _refused(capfd, [*argv, "--gripper", "panda", "--strict"], "never saw the 'panda'")
    assert main([*argv, "--gripper", "tiago", "--strict"]) == 0  # the hand it learnt
    out, err = capfd.readouterr()
    assert "warning" not in err and json.loads(out)["gripper"] == "tiago"


def test_strict_writes_nothing(held_out_panda, capfd):
    folder, _ = held_out_panda
    capfd.readouterr()
    argv = ["label", str(folder), "--object", "coke_can", "--action", "lift", "-n", "8",
            "--gripper", "robotiq_2f85", "--strict"]  # fmt: skip
    assert main(argv) == 2
    out, err = capfd.readouterr()
    assert out == "" and err.strip().startswith("error: ") and len(err.strip().splitlines()) == 1


def test_a_card_saved_before_hands_counts_as_tiagos(models, capfd, tmp_path):
    import shutil

    folder, _ = models
    old = tmp_path / "old"
    shutil.copytree(folder / "paper", old)
    card = json.loads((old / "card.json").read_text())
    del card["grippers"], card["dataset"]["grippers"]  # as saved before hands
    (old / "card.json").write_text(json.dumps(card))
    argv = ["label", str(old), "--object", "coke_can", "--action", "lift", "-n", "8", "--top",
            "1", "--json", "--strict"]  # fmt: skip
    capfd.readouterr()
    assert main(argv) == 0  # TIAGo's, the default hand
    _refused(capfd, [*argv, "--gripper", "panda"], "trained on tiago")


def test_the_gripper_split_of_one_hand_and_bad_hold_outs_exit_2(data, two_hand_data, capfd,
                                                               tmp_path):  # fmt: skip
    out = str(tmp_path / "m")
    _refused(capfd, ["train", str(data), "--out", out, "--split", "gripper"],
             "at least 2 hands; the data has 1 (tiago)")  # fmt: skip
    _refused(capfd, ["train", str(two_hand_data), "--out", out, "--hold-out", "panda"],
             "--split object, family or gripper")  # fmt: skip
    argv = ["train", str(two_hand_data), "--out", out, "--split", "gripper", "--hold-out",
            "robotiq_2f85"]  # fmt: skip
    _refused(capfd, argv, "not in the data (its grippers: tiago, panda)")
    assert not (tmp_path / "m").exists()
