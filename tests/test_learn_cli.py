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
